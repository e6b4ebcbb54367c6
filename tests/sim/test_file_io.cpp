#include "sim/file_io.h"
#include "tests/temp_dir_test.h"

#include <gtest/gtest.h>

#include <unistd.h>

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

TEST_F(FileIo, UncommittedStagedDirVanishes) {
  {
    StagedDir s(dir_ / "ep");
    write_file_atomic(s.path() / "f", std::string("x"));
  }
  EXPECT_EQ(entries(), 0u);
}

TEST_F(FileIo, CommitReplacesAnExistingFolder) {
  fs::create_directories(dir_ / "ep");
  write_file_atomic(dir_ / "ep" / "old", std::string("old"));
  {
    StagedDir s(dir_ / "ep");
    write_file_atomic(s.path() / "new", std::string("new"));
    s.commit();
  }
  EXPECT_TRUE(fs::exists(dir_ / "ep" / "new"));
  EXPECT_FALSE(fs::exists(dir_ / "ep" / "old"));
  EXPECT_EQ(entries(), 1u);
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
