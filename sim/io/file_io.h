// Files are written whole or not at all: into a temporary beside the target,
// then renamed over it.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace relnav {

// Throws std::runtime_error naming the path and the system's reason.
void write_file_atomic(const std::filesystem::path& path, const void* data, size_t size);
void write_file_atomic(const std::filesystem::path& path, const std::string& text);
void write_file_atomic(const std::filesystem::path& path, const std::vector<uint8_t>& bytes);
std::string read_file(const std::filesystem::path& path);  // throws std::runtime_error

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
  // Replaces any existing folder at the final path.
  void commit();

 private:
  std::filesystem::path final_, staging_;
  bool committed_ = false;
};

}  // namespace relnav
