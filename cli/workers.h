// Waiting on the worker processes of one run (relnav train --nproc).
#pragma once

#include <sys/types.h>

#include <chrono>
#include <functional>
#include <string>
#include <vector>

namespace relnav::cli {

struct WorkerWait {
  // After a worker fails the others normally fail their next collective at
  // once; one stuck (in the rendezvous, say) is killed after this long.
  std::chrono::milliseconds grace{30000};
  // Polled; when it first returns true the live workers get SIGTERM.
  std::function<bool()> stop_requested = [] { return false; };
  // Per worker, the read end of a pipe holding its stderr (or empty: not
  // captured). Their lines are passed on to this stderr as they come, but
  // for their "relnav: error: " lines, which become WorkersEnded::error_line.
  std::vector<int> stderr_fds;
};

struct WorkersEnded {
  // 0 when all succeeded; 130 when a stop was forwarded; else the first
  // failure's code (128 + the signal for a worker ended by one).
  int result = 0;
  std::vector<int> codes;     // per worker: its exit status, or 128 + the signal that ended it
  bool killed_after_grace = false;
  // The run's one error line: a worker ended by a signal (named, with its
  // rank), else the first worker error line; empty when stopped or all succeeded.
  std::string error_line;
};

// Waits for every worker (pids[r] is rank r) and reaps only those pids. A
// worker ended by a signal it was not sent stops the others at once.
WorkersEnded wait_for_workers(const std::vector<pid_t>& pids, const WorkerWait& how);

}  // namespace relnav::cli
