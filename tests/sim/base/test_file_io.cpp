#include "sim/base/file_io.h"
#include "tests/temp_dir_test.h"

#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>

namespace relnav {
namespace {

namespace fs = std::filesystem;

class FileIo : public TempDirTest {
 protected:
  size_t entries() const {
    return static_cast<size_t>(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()));
  }
};

TEST_F(FileIo, AtomicWriteReplacesAndLeavesNoTemporary) {
  write_file_atomic(dir_ / "a.txt", std::string("first"));
  write_file_atomic(dir_ / "a.txt", std::string("second"));
  EXPECT_EQ(read_file(dir_ / "a.txt"), "second");
  EXPECT_EQ(entries(), 1u);
}

TEST_F(FileIo, AtomicWriteIntoMissingFolderFailsCleanly) {
  EXPECT_THROW(write_file_atomic(dir_ / "nope" / "a.txt", std::string("x")), std::runtime_error);
  EXPECT_EQ(entries(), 0u);
}

// A write that runs out of space (a file-size limit fails it the same way as
// a full disk) throws and leaves the old file whole, with no temporary.
TEST_F(FileIo, AtomicWriteOutOfSpaceKeepsTheOldFile) {
  write_file_atomic(dir_ / "a.bin", std::string("old"));
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {  // the limit is per process: set it in a child only
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit lim{4096, 4096};
    ::setrlimit(RLIMIT_FSIZE, &lim);
    try {
      write_file_atomic(dir_ / "a.bin", std::string(1 << 20, 'x'));
    } catch (const std::runtime_error& e) {
      ::_exit(std::string(e.what()).find("a.bin") != std::string::npos ? 0 : 2);
    }
    ::_exit(1);  // the write went through
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "1: no error, 2: error without the file name";
  EXPECT_EQ(read_file(dir_ / "a.bin"), "old");
  EXPECT_EQ(entries(), 1u);
}

TEST_F(FileIo, UncommittedStagedDirVanishes) {
  {
    StagedDir s(dir_ / "ep");
    write_file_atomic(s.path() / "f", std::string("x"));
  }
  EXPECT_EQ(entries(), 0u);
}

TEST_F(FileIo, CommitReplacesAFolderItWroteAndNothingElse) {
  for (const char* content : {"old", "new"}) {
    StagedDir s(dir_ / "ep");
    write_file_atomic(s.path() / content, std::string(content));
    s.commit();
  }
  EXPECT_TRUE(fs::exists(dir_ / "ep" / "new"));
  EXPECT_FALSE(fs::exists(dir_ / "ep" / "old"));
  EXPECT_TRUE(fs::exists(dir_ / "ep" / kWrittenByRelnav));
  EXPECT_EQ(entries(), 1u);
  // A user's folder or file at the final path: refused, before and at commit, and kept.
  fs::create_directories(dir_ / "mine");
  write_file_atomic(dir_ / "mine" / "data.txt", std::string("mine"));
  write_file_atomic(dir_ / "file", std::string("my file"));
  for (const char* name : {"mine", "file"}) {
    try {
      StagedDir s(dir_ / name);
      FAIL() << name;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("relnav did not write it"), std::string::npos) << e.what();
    }
  }
  {
    StagedDir late(dir_ / "late");
    fs::create_directories(dir_ / "late");  // appears while the staged one is filled
    EXPECT_THROW(late.commit(), std::runtime_error);
  }
  EXPECT_EQ(read_file(dir_ / "mine" / "data.txt"), "mine");
  EXPECT_EQ(read_file(dir_ / "file"), "my file");
  EXPECT_TRUE(fs::is_empty(dir_ / "late"));
  EXPECT_EQ(entries(), 4u);  // ep, mine, file, late: no staging folder left
}

TEST_F(FileIo, WritableDirChecks) {
  EXPECT_NO_THROW(ensure_writable_dir(dir_ / "x" / "y"));
  write_file_atomic(dir_ / "file", std::string("x"));
  EXPECT_THROW(ensure_writable_dir(dir_ / "file"), std::runtime_error);
  EXPECT_THROW(ensure_writable_dir(dir_ / "file" / "sub"), std::runtime_error);
  EXPECT_THROW(read_file(dir_ / "missing"), std::runtime_error);
}

}  // namespace
}  // namespace relnav
