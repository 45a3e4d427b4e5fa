#include "memory.h"

#include <cmath>
#include <exception>

namespace foresight {

namespace {

template <typename T>
struct Channel;

template <typename T>
class MemSink final : public Sink<T> {
 public:
  explicit MemSink(Channel<T>* ch) : ch_(ch) {}
  void write(const T& s) override;

 private:
  Channel<T>* ch_;
};

template <typename T>
struct Channel {
  std::vector<In<T>*> inputs;
  std::vector<std::function<void(const T&)>> taps;
  MemSink<T> sink{this};
};

template <typename T>
void MemSink<T>::write(const T& s) {
  for (In<T>* in : ch_->inputs) in->offer(s);
  for (auto& f : ch_->taps) f(s);
}

}  // namespace

struct MemBus::Channels {
#define FORESIGHT_MEM_CH(Type, Short, Prof) Channel<foresight_msg_##Type> Type;
  FORESIGHT_TOPICS(FORESIGHT_MEM_CH)
#undef FORESIGHT_MEM_CH
};

MemBus::MemBus() : ch_(std::make_unique<Channels>()) {}
MemBus::~MemBus() = default;

#define FORESIGHT_MEM_BIND_IMPL(Type, Short, Prof)                                                   \
  void MemBus::bind(In<foresight_msg_##Type>* in) { ch_->Type.inputs.push_back(in); }               \
  void MemBus::bind(Out<foresight_msg_##Type>* out) { out->set_sink(&ch_->Type.sink); }             \
  void MemBus::tap(std::function<void(const foresight_msg_##Type&)> f) { ch_->Type.taps.push_back(std::move(f)); }
FORESIGHT_TOPICS(FORESIGHT_MEM_BIND_IMPL)
#undef FORESIGHT_MEM_BIND_IMPL

void MemBus::attach(Component& c) {
  for (OutputBase* o : c.outputs()) o->bind_to(*this);
  for (InputBase* i : c.inputs()) i->bind_to(*this);
}

MemLoop::MemLoop(PlantInterface& plant, uint32_t robot_id, double period_s)
    : plant_(plant), period_s_(period_s), ports_("plant", robot_id, plant.has_truth()) {
  bus_.attach(ports_);
}

void MemLoop::add(Component& c, int64_t (*now_ns)()) {
  bus_.attach(c);
  engines_.push_back(std::make_unique<StepEngine>(c, true, now_ns));
}

void MemLoop::pump() {
  // Every component computes what its inputs allow, until nothing more moves.
  for (int moved = 1; moved > 0;) {
    moved = 0;
    for (auto& e : engines_) moved += e->run_ready();
  }
}

bool MemLoop::run(uint64_t steps, std::string* why) {
  for (auto& e : engines_) e->component().start();
  try {
    plant_.activate();  // the seam's activate step, as the plant driver's
  } catch (const std::exception& e) {
    if (why) *why = e.what();
    return false;
  }
  PlantReading reading;
  double tau[2] = {0.0, 0.0};
  const int64_t period_ns = static_cast<int64_t>(period_s_ * 1e9 + 0.5);
  for (uint64_t k = 0; k <= steps; ++k) {
    plant_.read(&reading);
    ports_.publish(reading, k, static_cast<int64_t>(k) * period_ns);
    done_ = k + 1;
    pump();
    if (k == steps) break;
    if (!ports_.command_for(k, tau)) {
      if (why) *why = "no command for step " + std::to_string(k) + " (a component's inputs never completed)";
      return false;
    }
    plant_.write(tau);
    if (plant_.failed()) {
      if (why) *why = plant_.health().message;
      return false;
    }
  }
  for (auto& e : engines_) e->component().finish();
  return true;
}

}  // namespace foresight
