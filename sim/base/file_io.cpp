#include "sim/base/file_io.h"

#include <algorithm>

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace relnav {

namespace fs = std::filesystem;

namespace {
std::string unique_suffix() {
  static std::atomic<unsigned> counter{0};
  return ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
}
[[noreturn]] void fail(const std::string& what, const fs::path& p, int err) {
  throw std::runtime_error("cannot " + what + " " + p.string() + ": " + std::strerror(err));
}
// Makes a rename or a new entry in `dir` durable. Filesystems that cannot sync
// a folder (EINVAL) are left as they are.
void sync_dir(const fs::path& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) fail("sync directory", dir, errno);
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0 && err != EINVAL) fail("sync directory", dir, err);
}
}  // namespace

void write_file_atomic(const fs::path& path, const void* data, size_t size, Sync sync) {
  const fs::path tmp = path.string() + unique_suffix();
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail("write", path, errno);
  const char* p = static_cast<const char*>(data);
  size_t left = size;
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      fail("write", path, err);
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  if (sync == Sync::kNow && ::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    fail("write", path, err);
  }
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail("write", path, err);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail("write", path, err);
  }
  if (sync == Sync::kNow) sync_dir(path.parent_path());
}

void write_file_atomic(const fs::path& path, const std::string& text, Sync sync) {
  write_file_atomic(path, text.data(), text.size(), sync);
}

void write_file_atomic(const fs::path& path, const std::vector<uint8_t>& bytes, Sync sync) {
  write_file_atomic(path, bytes.data(), bytes.size(), sync);
}

void commit_file(const fs::path& tmp, const fs::path& path) {
  const int fd = ::open(tmp.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail("write", path, errno);
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0 || ::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = rc != 0 ? err : errno;
    ::unlink(tmp.c_str());
    fail("write", path, e);
  }
  sync_dir(path.parent_path());
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("read", path, errno ? errno : ENOENT);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string read_file_capped(const fs::path& path, uintmax_t max_bytes) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec) fail("read", path, ec.value());
  if (!fs::is_regular_file(st)) throw std::runtime_error("cannot read " + path.string() + ": not a regular file");
  const uintmax_t size = fs::file_size(path, ec);
  if (!ec && size > max_bytes)
    throw std::runtime_error("cannot read " + path.string() + ": " + std::to_string(size) + " bytes, over the " +
                             std::to_string(max_bytes) + "-byte limit for such files");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("read", path, errno ? errno : ENOENT);
  std::string text(static_cast<size_t>(std::min<uintmax_t>(size, max_bytes)) + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (static_cast<uintmax_t>(in.gcount()) > max_bytes)  // it grew since
    throw std::runtime_error("cannot read " + path.string() + ": over the " + std::to_string(max_bytes) +
                             "-byte limit for such files");
  text.resize(static_cast<size_t>(in.gcount()));
  return text;
}

void check_dir_creatable(const fs::path& dir) {
  for (const fs::path& part : dir)
    if (part.string().size() > 255) fail("create directory", dir, ENAMETOOLONG);
  std::error_code ec;
  for (fs::path p = dir.empty() ? fs::path(".") : dir; !p.empty(); p = p.parent_path()) {
    if (fs::exists(p, ec)) {
      if (!fs::is_directory(p, ec)) fail("create directory", dir, ENOTDIR);
      return;
    }
    if (p == p.parent_path()) return;
  }
}

void ensure_writable_dir(const fs::path& dir) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw std::runtime_error("cannot write to " + dir.string() + ": not a directory");
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create directory " + dir.string() + ": " + ec.message());
  const fs::path probe = dir / (".relnav-probe" + unique_suffix());
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) fail("write to directory", dir, errno);
  ::close(fd);
  ::unlink(probe.c_str());
}

namespace {

// What StagedDir may replace: nothing, or a folder it wrote (its marker inside).
void check_replaceable(const fs::path& final_path) {
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(final_path, ec))) return;
  if (fs::is_directory(fs::symlink_status(final_path, ec)) && fs::exists(final_path / kWrittenByRelnav, ec)) return;
  throw std::runtime_error("will not replace " + final_path.string() + ": relnav did not write it (no " +
                           kWrittenByRelnav + " inside); move it away or write elsewhere");
}

}  // namespace

StagedDir::StagedDir(fs::path final_path) : final_(std::move(final_path)) {
  check_replaceable(final_);
  staging_ = final_.parent_path() / ("." + final_.filename().string() + unique_suffix());
  std::error_code ec;
  fs::create_directories(staging_, ec);
  if (ec) throw std::runtime_error("cannot create directory " + staging_.string() + ": " + ec.message());
  write_file_atomic(staging_ / kWrittenByRelnav, std::string("written by relnav; a later run may replace this folder\n"),
                    Sync::kByCaller);
}

StagedDir::~StagedDir() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void sync_filesystem(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail("sync", path, errno);
  const int rc = ::syncfs(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) fail("sync", path, err);
}

void StagedDir::commit(Sync sync) {
  check_replaceable(final_);  // again: something may have appeared there since
  if (sync == Sync::kNow) sync_filesystem(staging_);
  std::error_code ec;
  fs::path old;
  if (fs::exists(final_, ec)) {
    old = final_.parent_path() / ("." + final_.filename().string() + ".old" + unique_suffix());
    fs::rename(final_, old, ec);
    if (ec) throw std::runtime_error("cannot replace " + final_.string() + ": " + ec.message());
  }
  fs::rename(staging_, final_, ec);
  if (ec) {
    std::error_code ignore;
    if (!old.empty()) fs::rename(old, final_, ignore);
    throw std::runtime_error("cannot move " + staging_.string() + " to " + final_.string() + ": " +
                             ec.message());
  }
  committed_ = true;
  if (sync == Sync::kNow) sync_dir(final_.parent_path());
  if (!old.empty()) fs::remove_all(old, ec);
}

}  // namespace relnav
