#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "cli/commands.h"
#include "policy/torch_runtime.h"
#include "sim/task/config_values.h"

int main(int argc, char** argv) {
  // libgomp reads OMP_WAIT_POLICY as it loads, before main, and its default
  // spins (README, "Training"): run once more with passive waiting unless the
  // user chose.
  if (std::getenv("OMP_WAIT_POLICY") == nullptr) {
    ::setenv("OMP_WAIT_POLICY", "PASSIVE", 1);
    ::execv("/proc/self/exe", argv);  // returns only on failure: carry on as we are
  }
  // Past a file-size limit the kernel would kill us with SIGXFSZ; ignored, the
  // write fails with EFBIG and gets the same one-line error as a full disk.
  std::signal(SIGXFSZ, SIG_IGN);
  relnav::quiet_known_warnings();
  CLI::App app{"relnav: relational object search simulator and learning stack"};
  app.require_subcommand(1);
  relnav::cli::add_env2d_command(app);
  relnav::cli::add_scene3d_command(app);
  relnav::cli::add_env3d_command(app);
  relnav::cli::add_train_command(app);
  relnav::cli::add_eval_command(app);
  relnav::cli::add_sweep_command(app);
  relnav::cli::add_report_command(app);
  relnav::cli::add_attention_command(app);
  relnav::cli::add_record_command(app);
  std::string known;
  bool is_command = false;
  for (const CLI::App* c : app.get_subcommands({})) {
    known += (known.empty() ? "" : ", ") + c->get_name();
    is_command |= argc > 1 && c->get_name() == argv[1];
  }
  if (argc > 1 && argv[1][0] != '-' && !is_command) {
    std::fprintf(stderr, "relnav: error: unknown command '%s' (commands: %s)\n", relnav::printable(argv[1]).c_str(),
                 known.c_str());
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // a command that reported its own outcome
  } catch (const CLI::ParseError& e) {
    std::string msg = e.what();
    for (char& c : msg)
      if (c == '\n') c = ' ';
    std::fprintf(stderr, "relnav: error: %s (see relnav --help)\n", relnav::printable(msg).c_str());
    return 2;
  } catch (const std::exception& e) {
    // Paths and values inside the message may hold control characters: one line whatever they are.
    std::fprintf(stderr, "relnav: error: %s\n", relnav::printable(e.what()).c_str());
    return 2;
  }
  return 0;
}
