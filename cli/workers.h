// Waiting on the worker processes of one run (relnav train --nproc).
#pragma once

#include <sys/types.h>

#include <chrono>
#include <functional>
#include <vector>

namespace relnav::cli {

struct WorkerWait {
  // After a worker fails the others normally fail their next collective at
  // once; one stuck (in the rendezvous, say) is killed after this long.
  std::chrono::milliseconds grace{30000};
  // Polled; when it first returns true the live workers get SIGTERM.
  std::function<bool()> stop_requested = [] { return false; };
};

struct WorkersEnded {
  int result = 0;             // 0 when all succeeded, else the first failure's code (130: stopped)
  std::vector<int> codes;     // per worker: its exit status, or 128 + the signal that ended it
  bool killed_after_grace = false;
};

// Waits for every worker (pids[r] is rank r) and reaps only those pids.
WorkersEnded wait_for_workers(const std::vector<pid_t>& pids, const WorkerWait& how);

}  // namespace relnav::cli
