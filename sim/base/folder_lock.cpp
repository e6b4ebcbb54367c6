#include "sim/base/folder_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace relnav {

long flock_holder(const std::filesystem::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return -1;
  char id[64];
  std::snprintf(id, sizeof id, "%02x:%02x:%llu", major(st.st_dev), minor(st.st_dev),
                static_cast<unsigned long long>(st.st_ino));
  // "1: FLOCK  ADVISORY  WRITE 4242 08:01:1234 0 EOF"
  std::ifstream in("/proc/locks");
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string n, kind, mode, access, where;
    long pid = -1;
    if (words >> n >> kind >> mode >> access >> pid >> where && kind == "FLOCK" && where == id) return pid;
  }
  return -1;
}

namespace {

// Takes an exclusive flock on `fd` (opened on `locked`) or throws: one line,
// "<what> <busy> (pid N)<advice>" when another process holds it.
int lock_or_throw(int fd, const std::filesystem::path& locked, const std::string& what, const std::string& busy,
                  const std::string& advice) {
  if (fd < 0) throw std::runtime_error("cannot lock " + what + ": " + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return fd;
  const int err = errno;
  ::close(fd);
  if (err != EWOULDBLOCK) throw std::runtime_error("cannot lock " + what + ": " + std::strerror(err));
  const long pid = flock_holder(locked);
  throw std::runtime_error(what + " " + busy + (pid > 0 ? " (pid " + std::to_string(pid) + ")" : std::string()) +
                           advice);
}

}  // namespace

FolderLock::FolderLock(const std::filesystem::path& dir)
    : fd_(lock_or_throw(::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC), dir, dir.string(),
                        "is in use by another relnav process",
                        ", which writes its run there; wait for it to end or choose another folder")) {}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);
}

FileClaim::FileClaim(const std::filesystem::path& output)
    : lock_file_(output.parent_path() / ("." + output.filename().string() + ".lock")),
      fd_(lock_or_throw(::open(lock_file_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644), lock_file_, output.string(),
                        "is being written by another relnav process", "; wait for it to end or choose another name")) {}

FileClaim::~FileClaim() {
  if (fd_ < 0) return;
  ::unlink(lock_file_.c_str());  // before the lock goes: a later claim makes a new one
  ::close(fd_);
}

}  // namespace relnav
