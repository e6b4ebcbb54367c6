// Files are written whole or not at all: into a temporary beside the target,
// then renamed over it; and durably: synced to disk, with the folder entry,
// before the call returns (a crash right after leaves the new file, not an
// empty one). Files filled into a StagedDir leave that to its commit(), which
// syncs them all at once (or a caller's one sync_filesystem for many).
#pragma once

#include <cstdint>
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

// A file read whole, only if it is a regular file of at most `max_bytes`:
// a device (/dev/zero), a FIFO or a bigger file is refused before it is read,
// so a hostile path cannot exhaust memory. Throws std::runtime_error naming
// the path and what is wrong.
std::string read_file_capped(const std::filesystem::path& path, uintmax_t max_bytes);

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

// The marker file a StagedDir leaves in its folder.
inline constexpr const char* kWrittenByRelnav = ".relnav";

// A folder filled under a temporary name and moved into place by commit().
// Destroyed uncommitted (an error on the way), it is removed with its contents.
// It replaces only a folder relnav wrote (one holding kWrittenByRelnav): any
// other file or folder at the final path is refused, at construction and at
// commit (std::runtime_error), and left as it was.
class StagedDir {
 public:
  explicit StagedDir(std::filesystem::path final_path);
  ~StagedDir();
  StagedDir(const StagedDir&) = delete;
  StagedDir& operator=(const StagedDir&) = delete;
  const std::filesystem::path& path() const { return staging_; }
  // Replaces the relnav folder at the final path, if any. Sync::kNow first syncs
  // what was written into it (one syncfs for all its files) and after the
  // rename the parent folder; Sync::kByCaller leaves both to a later
  // sync_filesystem (a command writing many folders).
  void commit(Sync sync = Sync::kNow);

 private:
  std::filesystem::path final_, staging_;
  bool committed_ = false;
};

}  // namespace relnav
