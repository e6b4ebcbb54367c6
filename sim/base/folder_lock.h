// One writer per folder: an advisory flock(2) on the folder itself, held
// while a process writes a run there. A second writer is refused in one line
// naming the holder's pid; the lock goes with the holder (even when killed).
#pragma once

#include <filesystem>
#include <string>

namespace relnav {

class FolderLock {
 public:
  // Locks `dir` (which must exist). Throws std::runtime_error "<dir> is in
  // use by another relnav process (pid N, ...)" when another holds it.
  explicit FolderLock(const std::filesystem::path& dir);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

// One writer per output file (a video, say): an advisory flock on a hidden
// lock file beside it, created for the claim and removed when it ends. A
// second writer of the same output is refused in one line naming the
// holder's pid.
class FileClaim {
 public:
  // Claims `output` (its folder must exist) through "<folder>/.<name>.lock".
  // Throws std::runtime_error "<output> is being written by another relnav
  // process (pid N) ..." when another holds it.
  explicit FileClaim(const std::filesystem::path& output);
  ~FileClaim();
  FileClaim(const FileClaim&) = delete;
  FileClaim& operator=(const FileClaim&) = delete;

 private:
  std::filesystem::path lock_file_;
  int fd_ = -1;
};

// The pid holding a flock on `path` (from /proc/locks), or -1 if none is seen.
long flock_holder(const std::filesystem::path& path);

}  // namespace relnav
