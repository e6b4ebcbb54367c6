// The --nproc launcher's wait on its workers, with shell commands as workers.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <unistd.h>

#include <chrono>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "cli/workers.h"

extern char** environ;

namespace relnav::cli {
namespace {

pid_t spawn_shell(const char* script) {
  const char* argv[] = {"/bin/sh", "-c", script, nullptr};
  pid_t pid = 0;
  EXPECT_EQ(::posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ), 0);
  return pid;
}

WorkerWait with_grace(std::chrono::milliseconds grace) {
  WorkerWait how;
  how.grace = grace;
  return how;
}

TEST(Workers, AllSucceed) {
  const WorkersEnded e = wait_for_workers({spawn_shell("exit 0"), spawn_shell("exit 0")}, with_grace(std::chrono::seconds(60)));
  EXPECT_EQ(e.result, 0);
  EXPECT_EQ(e.codes, (std::vector<int>{0, 0}));
  EXPECT_FALSE(e.killed_after_grace);
}

TEST(Workers, AWorkerStillRunningAfterTheGraceIsKilled) {
  const WorkersEnded e = wait_for_workers({spawn_shell("exit 3"), spawn_shell("exec sleep 30")},
                                          with_grace(std::chrono::milliseconds(100)));
  EXPECT_EQ(e.result, 3);
  EXPECT_EQ(e.codes, (std::vector<int>{3, 128 + SIGKILL}));
  EXPECT_TRUE(e.killed_after_grace);
}

TEST(Workers, TheOthersGetTheGraceToEndOnTheirOwn) {
  const WorkersEnded e = wait_for_workers({spawn_shell("sleep 0.3; exit 1"), spawn_shell("exit 3")},
                                          with_grace(std::chrono::seconds(60)));
  EXPECT_EQ(e.codes, (std::vector<int>{1, 3}));
  EXPECT_FALSE(e.killed_after_grace);
  EXPECT_EQ(e.result, 3) << "the first failure to end is the result";
}

TEST(Workers, AStopIsForwardedAsSigterm) {
  WorkerWait how = with_grace(std::chrono::seconds(60));
  int polls = 0;
  how.stop_requested = [&polls] { return ++polls > 2; };
  const WorkersEnded e = wait_for_workers({spawn_shell("exec sleep 30"), spawn_shell("exec sleep 30")}, how);
  EXPECT_EQ(e.codes, (std::vector<int>{128 + SIGTERM, 128 + SIGTERM}));
  EXPECT_EQ(e.result, 130);  // stopped, whatever each worker made of the signal
  EXPECT_FALSE(e.killed_after_grace);
  EXPECT_EQ(e.error_line, "");
}

TEST(Workers, AWorkerKilledFromOutsideIsOneLineNamingItsRankAndSignal) {
  const auto t0 = std::chrono::steady_clock::now();
  const WorkersEnded e = wait_for_workers({spawn_shell("exec sleep 30"), spawn_shell("kill -9 $$")},
                                          with_grace(std::chrono::seconds(60)));
  EXPECT_EQ(e.codes, (std::vector<int>{128 + SIGKILL, 128 + SIGKILL}));
  EXPECT_EQ(e.result, 128 + SIGKILL);
  EXPECT_EQ(e.error_line, "relnav: error: worker 1 of 2 ended by signal 9 (Killed); the run stopped");
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10)) << "the other is stopped at once";
}

// A pipe whose write end a worker gets as its stderr.
std::pair<pid_t, int> spawn_shell_piped(const char* script) {
  int fds[2];
  EXPECT_EQ(::pipe(fds), 0);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[1], STDERR_FILENO);
  posix_spawn_file_actions_addclose(&fa, fds[0]);
  const char* argv[] = {"/bin/sh", "-c", script, nullptr};
  pid_t pid = 0;
  EXPECT_EQ(::posix_spawn(&pid, "/bin/sh", &fa, nullptr, const_cast<char**>(argv), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  ::close(fds[1]);
  return {pid, fds[0]};
}

TEST(Workers, TheFirstFailingWorkersErrorLineIsTheRunsOnlyOne) {
  const auto [a, fa] = spawn_shell_piped("sleep 0.3; echo 'relnav: error: worker 0: all-reduce failed' >&2; exit 2");
  const auto [b, fb] = spawn_shell_piped("echo progress >&2; echo 'relnav: error: worker 1: cannot write x' >&2; exit 2");
  WorkerWait how = with_grace(std::chrono::seconds(60));
  how.stderr_fds = {fa, fb};
  const WorkersEnded e = wait_for_workers({a, b}, how);
  EXPECT_EQ(e.codes, (std::vector<int>{2, 2}));
  EXPECT_EQ(e.error_line, "relnav: error: worker 1: cannot write x");
  const WorkersEnded quiet = wait_for_workers({spawn_shell("exit 3")}, with_grace(std::chrono::seconds(60)));
  EXPECT_EQ(quiet.error_line, "relnav: error: worker 0 of 1 failed with exit code 3");
  ::close(fa);
  ::close(fb);
}

TEST(Workers, OnlyTheWorkersAreReaped) {
  const pid_t other = spawn_shell("exit 7");
  const WorkersEnded e = wait_for_workers({spawn_shell("sleep 0.2; exit 0")}, with_grace(std::chrono::seconds(60)));
  EXPECT_EQ(e.result, 0);
  int status = 0;
  ASSERT_EQ(::waitpid(other, &status, 0), other);
  EXPECT_EQ(WEXITSTATUS(status), 7);
}

}  // namespace
}  // namespace relnav::cli
