// The in-memory transport: the same components that run as processes, connected by a bus in one
// thread, in lockstep. Tests, tuning and benchmarks use it; a run over it gives bit-for-bit the
// commands of the process pipeline (tests/e2e/inprocess_identity_test.cpp).
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "component.h"
#include "plant_interface.h"

namespace foresight {

// Delivers every sample written on an output to every input of its topic, at once (deep copies
// into the inputs' rings), and to taps.
class MemBus final : public Binder {
 public:
  MemBus();
  ~MemBus() override;
  MemBus(const MemBus&) = delete;
  MemBus& operator=(const MemBus&) = delete;
#define FORESIGHT_MEM_BIND(Type, Short, Prof)                   \
  void bind(In<foresight_msg_##Type>* in) override;             \
  void bind(Out<foresight_msg_##Type>* out) override;           \
  void tap(std::function<void(const foresight_msg_##Type&)> f);
  FORESIGHT_TOPICS(FORESIGHT_MEM_BIND)
#undef FORESIGHT_MEM_BIND
  // Connects every port of a component.
  void attach(Component& c);

 private:
  struct Channels;
  std::unique_ptr<Channels> ch_;
};

// A lockstep loop in one thread: a plant, the components, a bus.
class MemLoop {
 public:
  // The plant's reading is published with truth when the plant has one.
  MemLoop(PlantInterface& plant, uint32_t robot_id, double period_s);
  // Adds a component (not owned); its ports join the bus.
  void add(Component& c, int64_t (*now_ns)() = nullptr);
  MemBus& bus() { return bus_; }
  // Activates the plant, then runs steps 0..steps (the plant's final state is published, not
  // integrated). Returns false if the plant could not activate, a command did not come for a step
  // (its inputs never completed) or the plant failed; `why` says.
  bool run(uint64_t steps, std::string* why = nullptr);
  // Steps published.
  uint64_t steps_done() const { return done_; }

 private:
  void pump();
  PlantInterface& plant_;
  double period_s_;
  MemBus bus_;
  PlantPorts ports_;
  std::vector<std::unique_ptr<StepEngine>> engines_;
  uint64_t done_ = 0;
};

}  // namespace foresight
