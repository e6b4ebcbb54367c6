// SIGINT and SIGTERM while relnav starts: main() blocks them (the mask and a
// pending signal survive its re-exec), and each command unblocks them once
// it has installed what it does with them (train, sweep) or straight away
// (the rest, which keep the default). A stop that comes one second in is then
// a clean stop, not a kill halfway through loading.
#pragma once

#include <signal.h>

namespace relnav {

inline void set_stop_signals_blocked(bool blocked) {
  sigset_t s;
  sigemptyset(&s);
  sigaddset(&s, SIGINT);
  sigaddset(&s, SIGTERM);
  sigprocmask(blocked ? SIG_BLOCK : SIG_UNBLOCK, &s, nullptr);
}

}  // namespace relnav
