#include "rt.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sched.h>
#include <sys/mman.h>

namespace foresight::gateway {

void try_realtime(const char* who, int priority) {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    std::fprintf(stderr, "%s: mlockall refused (%s); memory may page\n", who, std::strerror(errno));
  sched_param sp{};
  sp.sched_priority = priority;
  if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0)
    std::fprintf(stderr, "%s: SCHED_FIFO %d refused (%s); running under the normal scheduler\n", who, priority,
                 std::strerror(errno));
}

}  // namespace foresight::gateway
