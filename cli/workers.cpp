#include "cli/workers.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>

namespace relnav::cli {

namespace {

constexpr const char* kErrorPrefix = "relnav: error: ";

// A worker's stderr, line by line: passed on, but for its error lines.
struct StderrRelay {
  int fd = -1;
  std::string partial, first_error;

  // Reads what is there now (all of it when `to_end`).
  void drain(bool to_end) {
    if (fd < 0) return;
    char buf[4096];
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    while (std::chrono::steady_clock::now() < give_up) {
      const ssize_t n = ::read(fd, buf, sizeof buf);
      if (n > 0) {
        partial.append(buf, static_cast<size_t>(n));
        split_lines();
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && errno == EAGAIN && to_end) {
        ::usleep(1000);
        continue;
      }
      if (n == 0) {  // the worker and its children closed it
        if (!partial.empty()) line(partial);
        partial.clear();
        fd = -1;  // its owner closes it
      }
      return;
    }
  }
  void split_lines() {
    for (size_t nl; (nl = partial.find('\n')) != std::string::npos;) {
      line(partial.substr(0, nl));
      partial.erase(0, nl + 1);
    }
  }
  void line(const std::string& l) {
    if (l.rfind(kErrorPrefix, 0) == 0) {
      if (first_error.empty()) first_error = l;
      return;
    }
    std::fprintf(stderr, "%s\n", l.c_str());
  }
};

}  // namespace

WorkersEnded wait_for_workers(const std::vector<pid_t>& pids, const WorkerWait& how) {
  using clock = std::chrono::steady_clock;
  const int n = static_cast<int>(pids.size());
  WorkersEnded out;
  out.codes.assign(pids.size(), 0);
  std::vector<bool> ended(pids.size(), false);
  std::vector<StderrRelay> relays(pids.size());
  for (size_t r = 0; r < how.stderr_fds.size() && r < relays.size(); ++r) {
    relays[r].fd = how.stderr_fds[r];
    if (relays[r].fd >= 0) ::fcntl(relays[r].fd, F_SETFL, ::fcntl(relays[r].fd, F_GETFL) | O_NONBLOCK);
  }
  int live = n, first_failed = -1;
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
    if (failed && !forwarded && !out.killed_after_grace && clock::now() - failed_at >= how.grace) {
      signal_live(SIGKILL);
      out.killed_after_grace = true;
    }
    for (StderrRelay& relay : relays) relay.drain(false);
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
        // Killed from outside: the others can only fail their next collective.
        if (!forwarded && !out.killed_after_grace && out.error_line.empty()) {
          out.error_line = std::string(kErrorPrefix) + "worker " + std::to_string(r) + " of " + std::to_string(n) +
                           " ended by signal " + std::to_string(WTERMSIG(status)) + " (" +
                           ::strsignal(WTERMSIG(status)) + "); the run stopped";
          signal_live(SIGKILL);
          out.killed_after_grace = true;
        }
      }
      out.codes[static_cast<size_t>(r)] = code;
      if (code != 0 && (out.result == 0 || out.result == 130)) out.result = code;
      if (code != 0 && code != 130 && !failed) {
        failed = true;
        failed_at = clock::now();
        first_failed = r;
      }
    }
    if (!reaped && live > 0) ::usleep(20000);
  }
  for (StderrRelay& relay : relays) relay.drain(true);
  if (forwarded) {
    out.result = 130;  // stopped: each worker saved or was interrupted joining
    out.error_line.clear();
  } else if (out.error_line.empty() && first_failed >= 0) {
    out.error_line = relays[static_cast<size_t>(first_failed)].first_error;
    for (const StderrRelay& relay : relays)
      if (out.error_line.empty()) out.error_line = relay.first_error;
    if (out.error_line.empty())
      out.error_line = std::string(kErrorPrefix) + "worker " + std::to_string(first_failed) + " of " +
                       std::to_string(n) + " failed with exit code " +
                       std::to_string(out.codes[static_cast<size_t>(first_failed)]);
  }
  return out;
}

}  // namespace relnav::cli
