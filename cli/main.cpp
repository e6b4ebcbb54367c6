#include <unistd.h>

#include <csignal>
#include <cstdlib>

#include "cli/commands.h"
#include "sim/base/stop_signals.h"

int main(int argc, char** argv) {
  relnav::set_stop_signals_blocked(true);  // until the command knows what to do with a stop
  // libgomp reads OMP_WAIT_POLICY as it loads, before main, and its default
  // spins (docs/training.md, "CPU runtime settings"): run once more with passive waiting unless the
  // user chose.
  if (std::getenv("OMP_WAIT_POLICY") == nullptr) {
    ::setenv("OMP_WAIT_POLICY", "PASSIVE", 1);
    ::execv("/proc/self/exe", argv);  // returns only on failure: carry on as we are
  }
  // Past a file-size limit the kernel would kill us with SIGXFSZ; ignored, the
  // write fails with EFBIG and gets the same one-line error as a full disk.
  std::signal(SIGXFSZ, SIG_IGN);
  return relnav::cli::run_cli(argc, argv);
}
