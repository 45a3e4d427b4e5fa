#include "domain_lock.h"

#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

namespace foresight {

DomainLock::~DomainLock() { release(); }

void DomainLock::release() {
  if (fd_ >= 0) close(fd_);
  fd_ = -1;
}

bool DomainLock::take(uint32_t id) {
  if (fd_ >= 0 && id_ == id) return true;
  const int fd = open(path(id).c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd < 0) return false;
  if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
    close(fd);
    return false;
  }
  release();
  fd_ = fd;
  id_ = id;
  return true;
}

uint32_t DomainLock::take_free(uint32_t lo, uint32_t hi) {
  const uint32_t n = hi - lo + 1;
  const uint32_t start = static_cast<uint32_t>(getpid()) % n;
  for (uint32_t k = 0; k < n; ++k) {
    const uint32_t id = lo + (start + k) % n;
    if (take(id)) return id;
  }
  throw std::runtime_error("no free DDS domain: every id in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                           "] is held by another run (lock files " + path(lo) + " ...); pass --domain N");
}

bool DomainLock::busy(uint32_t id) {
  const int fd = open(path(id).c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd < 0) return false;
  const bool held = flock(fd, LOCK_EX | LOCK_NB) != 0;
  close(fd);  // closing drops a lock this call took
  return held;
}

std::string DomainLock::path(uint32_t id) {
  const char* x = std::getenv("XDG_RUNTIME_DIR");
  const std::string dir = (x && *x && std::filesystem::is_directory(x)) ? std::string(x) : std::string("/tmp");
  return dir + "/foresight-dds-domain-" + std::to_string(id) + ".lock";
}

}  // namespace foresight
