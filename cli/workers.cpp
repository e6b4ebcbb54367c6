#include "cli/workers.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>

namespace relnav::cli {

WorkersEnded wait_for_workers(const std::vector<pid_t>& pids, const WorkerWait& how) {
  using clock = std::chrono::steady_clock;
  const int n = static_cast<int>(pids.size());
  WorkersEnded out;
  out.codes.assign(pids.size(), 0);
  std::vector<bool> ended(pids.size(), false);
  int live = n;
  bool forwarded = false, failed = false;
  clock::time_point failed_at{};
  const auto signal_live = [&](int sig) {
    for (int r = 0; r < n; ++r)
      if (!ended[static_cast<size_t>(r)]) ::kill(pids[static_cast<size_t>(r)], sig);
  };
  while (live > 0) {
    if (!forwarded && how.stop_requested()) {
      signal_live(SIGTERM);
      forwarded = true;
    }
    if (failed && !out.killed_after_grace && clock::now() - failed_at >= how.grace) {
      std::fprintf(stderr, "relnav: error: a worker failed; stopping the %d still running after %.1f s\n", live,
                   std::chrono::duration<double>(how.grace).count());
      signal_live(SIGKILL);
      out.killed_after_grace = true;
    }
    bool reaped = false;
    for (int r = 0; r < n; ++r) {
      if (ended[static_cast<size_t>(r)]) continue;
      int status = 0;
      const pid_t pid = ::waitpid(pids[static_cast<size_t>(r)], &status, WNOHANG);
      if (pid == 0 || (pid < 0 && errno == EINTR)) continue;
      ended[static_cast<size_t>(r)] = true;
      --live;
      reaped = true;
      int code = 0;
      if (pid < 0) {
        code = 1;  // not our child any more: nothing to wait for
      } else if (WIFEXITED(status)) {
        code = WEXITSTATUS(status);
      } else if (WIFSIGNALED(status)) {
        code = 128 + WTERMSIG(status);
        std::fprintf(stderr, "relnav: error: worker %d of %d ended by signal %d\n", r, n, WTERMSIG(status));
      }
      out.codes[static_cast<size_t>(r)] = code;
      if (code != 0 && (out.result == 0 || out.result == 130)) out.result = code;
      if (code != 0 && code != 130 && !failed) {
        failed = true;
        failed_at = clock::now();
      }
    }
    if (!reaped && live > 0) ::usleep(20000);
  }
  return out;
}

}  // namespace relnav::cli
