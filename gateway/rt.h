// Optional real-time settings of the gateway and emulator processes.
#pragma once

namespace foresight::gateway {

// Locks memory (mlockall) and asks for SCHED_FIFO at `priority`; each refusal is reported on stderr
// with its reason and the process goes on without it.
void try_realtime(const char* who, int priority);

}  // namespace foresight::gateway
