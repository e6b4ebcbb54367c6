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

// The pid holding a flock on `path` (from /proc/locks), or -1 if none is seen.
long flock_holder(const std::filesystem::path& path);

}  // namespace relnav
