// One DDS domain per run on a machine: an exclusive lock file per domain id, held for the life of
// the process that runs on it (`run`, `compare`, `launch`), so that runs never share a domain. The
// kernel drops the lock when the process dies, however it dies.
#pragma once

#include <cstdint>
#include <string>

namespace foresight {

// Holds the lock of at most one domain id; move/copy deleted (it owns a file descriptor).
class DomainLock {
 public:
  DomainLock() = default;
  DomainLock(const DomainLock&) = delete;
  DomainLock& operator=(const DomainLock&) = delete;
  ~DomainLock();
  // Takes id if free (releasing the one held before); false if another process holds it.
  bool take(uint32_t id);
  // The first free id of [lo, hi], from a point that depends on the pid (fewer collisions between
  // runs started together); throws std::runtime_error when every one is taken.
  uint32_t take_free(uint32_t lo, uint32_t hi);
  // Lets the held id go (a no-op when none is held).
  void release();
  // Whether id is held now (by another process, or by another DomainLock of this one).
  static bool busy(uint32_t id);
  // The lock file of id: under $XDG_RUNTIME_DIR, else /tmp.
  static std::string path(uint32_t id);

 private:
  int fd_ = -1;
  uint32_t id_ = 0;
};

}  // namespace foresight
