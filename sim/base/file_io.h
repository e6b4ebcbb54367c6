// Files are written whole or not at all: into a temporary beside the target,
// then renamed over it; and durably: synced to disk, with the folder entry,
// before the call returns (a crash right after leaves the new file, not an
// empty one). Files filled into a StagedDir leave that to its commit(), which
// syncs them all at once (or a caller's one sync_filesystem for many).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace relnav {

enum class Sync {
  kNow,       // the file and its folder synced before returning
  kByCaller,  // inside a StagedDir, whose commit() syncs
};

// Throws std::runtime_error naming the path and the system's reason.
void write_file_atomic(const std::filesystem::path& path, const void* data, size_t size, Sync sync = Sync::kNow);
void write_file_atomic(const std::filesystem::path& path, const std::string& text, Sync sync = Sync::kNow);
void write_file_atomic(const std::filesystem::path& path, const std::vector<uint8_t>& bytes, Sync sync = Sync::kNow);
std::string read_file(const std::filesystem::path& path);  // throws std::runtime_error

// For files a library wrote under a temporary name (a video encoder, gnuplot):
// syncs `tmp`, renames it over `path` and syncs the folder. Throws
// std::runtime_error naming `path`; `tmp` is removed on failure.
void commit_file(const std::filesystem::path& tmp, const std::filesystem::path& path);

// Flushes everything written to the filesystem holding `path` (syncfs): one
// call for a batch of files written with Sync::kByCaller.
void sync_filesystem(const std::filesystem::path& path);

// Throws std::runtime_error unless `dir` is a folder or could be made one
// (no file in the way, no name past NAME_MAX); creates nothing.
void check_dir_creatable(const std::filesystem::path& dir);

// Creates `dir` if needed and proves it writable. Throws std::runtime_error.
void ensure_writable_dir(const std::filesystem::path& dir);

// A folder filled under a temporary name and moved into place by commit().
// Destroyed uncommitted (an error on the way), it is removed with its contents.
class StagedDir {
 public:
  explicit StagedDir(std::filesystem::path final_path);
  ~StagedDir();
  StagedDir(const StagedDir&) = delete;
  StagedDir& operator=(const StagedDir&) = delete;
  const std::filesystem::path& path() const { return staging_; }
  // Replaces any existing folder at the final path. Sync::kNow first syncs
  // what was written into it (one syncfs for all its files) and after the
  // rename the parent folder; Sync::kByCaller leaves both to a later
  // sync_filesystem (a command writing many folders).
  void commit(Sync sync = Sync::kNow);

 private:
  std::filesystem::path final_, staging_;
  bool committed_ = false;
};

}  // namespace relnav
