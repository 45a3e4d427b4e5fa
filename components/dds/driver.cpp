#include "driver.h"

#include <cstdio>

#include "realtime.h"

namespace foresight {

namespace {

// Refusals printed per input before they are only counted.
constexpr uint64_t kReportedRefusals = 10;
// Real time: a first answered step at least this far into the run is a join of a run in progress
// (a restart); an ordinary start answers one of the first few steps.
constexpr uint64_t kJoinedLateSteps = 100;

template <typename T>
class TypedFeed final : public DdsBinder::Feed {
 public:
  TypedFeed(const dds::Participant& p, dds::WaitSet& ws, In<T>* in, const std::string& component, uint32_t robot_id,
            bool live)
      : r_(p, profile(in, live), robot_id),
        in_(in),
        component_(component),
        robot_id_(robot_id) {
    ws.attach(r_);
    watch.attach(r_.get());
  }
  int poll(int chunk) override {
    return r_.take_each(
        [&](const T& s) {
          // Another arm's sample: the reader's filter drops them, so this counts what got past it.
          if (s.robot_id != robot_id_) {
            ++foreign;
            return;
          }
          const char* why = nullptr;
          if (!in_->offer(s, &why) && why && in_->rejected() <= kReportedRefusals) {
            std::fprintf(stderr, "%s: %s seq %llu: field '%s' is not finite; refused%s\n", component_.c_str(),
                         in_->topic().c_str(), static_cast<unsigned long long>(s.seq), why,
                         in_->rejected() == kReportedRefusals ? " (further refusals are only counted)" : "");
          }
        },
        chunk);
  }
  const InputBase& port() const override { return *in_; }
  dds_entity_t reader() const override { return r_.get(); }

 private:
  static dds::Profile profile(const In<T>* in, bool live) {
    if (in->best_effort()) return dds::Profile::kBestEffort;
    const dds::Profile p = dds::TopicTraits<T>::profile;
    return live && p == dds::Profile::kStream ? dds::Profile::kStreamLive : p;
  }
  dds::Reader<T> r_;
  In<T>* in_;
  std::string component_;
  uint32_t robot_id_;
};

template <typename T>
class TypedWriter final : public DdsBinder::Writer, public Sink<T> {
 public:
  explicit TypedWriter(const dds::Participant& p) : w_(p) {}
  void write(const T& s) override { w_.write(s); }

 private:
  dds::Writer<T> w_;
};

}  // namespace

DdsBinder::DdsBinder(const dds::Participant& p, dds::WaitSet& ws, std::string component, uint32_t robot_id, bool live)
    : p_(p), ws_(ws), component_(std::move(component)), robot_id_(robot_id), live_(live) {}

std::string DdsBinder::writer_conflict() {
  for (auto& f : feeds_) {
    if (!f->watch.take_changed()) continue;
    std::string why = dds::second_writer(f->reader(), "foresight/" + f->port().topic(), robot_id_, &f->watch);
    if (!why.empty()) return why;
  }
  return "";
}

uint64_t DdsBinder::foreign_samples() const {
  uint64_t n = 0;
  for (const auto& f : feeds_) n += f->foreign;
  return n;
}

std::string DdsBinder::foreign_note() const {
  const uint64_t n = foreign_samples();
  return n == 0 ? "" : std::to_string(n) + " samples of other robots reached its inputs (ignored)";
}

void DdsBinder::report_liveliness() {
  const int64_t now = steady_now_ns();
  auto say_lost = [&](Lapse& l, const char* why) {
    std::fprintf(stderr, "%s: %s, writer of foresight/%s, lost its liveliness: %s; it no longer counts as a writer\n",
                 component_.c_str(), l.who.c_str(), l.topic.c_str(), why);
    l.said = true;
  };
  for (auto& f : feeds_) {
    for (const auto& e : f->watch.take_events()) {
      const auto key = std::make_pair(static_cast<const Feed*>(f.get()), e.handle);
      const auto w = dds::matched_writer(f->reader(), e.handle);
      if (e.alive) {
        const auto it = lapses_.find(key);
        if (it != lapses_.end() && it->second.said)
          std::fprintf(stderr, "%s: %s, writer of foresight/%s, is alive again\n", component_.c_str(), it->second.who.c_str(),
                       f->port().topic().c_str());
        else if (it != lapses_.end())
          ++short_lapses_;  // back before anyone was told: a busy host, not a failure
        if (it != lapses_.end()) lapses_.erase(it);
        continue;
      }
      Lapse& l = lapses_[key];
      l = {w ? dds::describe(*w) : "a writer (unmatched since)", f->port().topic(), now, false};
      if (w && dds::writer_process_gone(*w)) say_lost(l, "its process is gone");
    }
  }
  for (auto& [key, l] : lapses_)
    if (!l.said && now - l.since_ns > static_cast<int64_t>(kLivelinessGraceMs) * 1000000)
      say_lost(l, ("no sign of life for " + std::to_string(dds::kLivelinessLeaseMs + kLivelinessGraceMs) +
                   " ms (its process hangs or its host is unreachable)").c_str());
}

std::string DdsBinder::liveliness_note() const {
  if (short_lapses_ == 0) return "";
  return "writers of its inputs were silent past their " + std::to_string(dds::kLivelinessLeaseMs) + " ms liveliness lease " +
         std::to_string(short_lapses_) + " times and came back within " + std::to_string(kLivelinessGraceMs) + " ms (a busy host)";
}

DdsBinder::~DdsBinder() = default;

#define FORESIGHT_DDS_BIND_IMPL(Type, Short, Prof)                                                 \
  void DdsBinder::bind(In<foresight_msg_##Type>* in) {                                             \
    feeds_.push_back(std::make_unique<TypedFeed<foresight_msg_##Type>>(p_, ws_, in, component_, robot_id_, live_)); \
  }                                                                                                \
  void DdsBinder::bind(Out<foresight_msg_##Type>* out) {                                           \
    auto w = std::make_unique<TypedWriter<foresight_msg_##Type>>(p_);                              \
    out->set_sink(w.get());                                                                        \
    writers_.push_back(std::move(w));                                                              \
  }
FORESIGHT_TOPICS(FORESIGHT_DDS_BIND_IMPL)
#undef FORESIGHT_DDS_BIND_IMPL

int run_component(Component& c, const config::RuntimeConfig& rt, const config::DdsConfig& dds) {
  apply_realtime_from_env(c.name());  // before the participant: its threads inherit the settings
  Node node(c.name(), rt, dds);
  dds::WaitSet ws(node.participant());
  // A restarted real-time component answers the current step: its stream readers skip the writers'
  // history (thousands of samples it would take first), its parameters still come from theirs.
  const bool rejoin = rt.clock() == config::REALTIME && !c.out_of_loop() && restarted_by_launcher();
  DdsBinder binder(node.participant(), ws, c.name(), c.robot_id(), rejoin);
  for (OutputBase* o : c.outputs()) o->bind_to(binder);
  for (InputBase* i : c.inputs()) i->bind_to(binder);
  ws.attach(node.health_reader());
  StopWake wake(&ws);

  const bool lockstep = rt.clock() == config::LOCKSTEP && !c.out_of_loop();
  StepEngine engine(c, lockstep, &steady_now_ns);
  c.start();
  node.publish_health(LifeState::kReady);

  // In lockstep a stream runs at most half its ring ahead; takes are bounded so that a late start
  // (thousands of historical samples at once) is processed chunk by chunk.
  const int chunk = 32;
  const int64_t stall_ns = static_cast<int64_t>(rt.step_timeout_s() * 1e9);
  int64_t finished_seen_ns = 0;
  uint64_t done_at_finish = 0;
  std::string end_note;
  bool joined = false;  // the first step was answered
  bool late = false;    // ... far into a run in progress (real time)
  bool latest_done = false;       // every kLatest input's sample was reported after a late join
  std::vector<bool> latest_said;  // per input: its latest sample was reported
  while (!stop_requested()) {
    ws.wait(DDS_MSECS(500));
    binder.report_liveliness();
    if (const std::string why = binder.writer_conflict(); !why.empty()) {
      // Obeying either writer would corrupt the run: fail it at once, naming both.
      std::fprintf(stderr, "%s: %s\n", c.name().c_str(), why.c_str());
      node.publish_health(LifeState::kFailed, why, engine.last_done());
      return 1;
    }
    int taken = 0;
    // Real time answers only the newest step: everything waiting is taken first (a restarted
    // component gets thousands of historical samples; step by step it would answer stale steps).
    do {
      taken = binder.poll([&](const InputBase& in) { return engine.may_take(in); }, chunk);
      if (lockstep) engine.run_ready();
    } while (taken > 0 && !stop_requested());
    if (!lockstep) engine.run_ready();
    if (!joined && engine.any()) {
      joined = true;
      // Real time, a run already going (a restarted or late component): it answers the newest step.
      late = !lockstep && engine.last_done() >= kJoinedLateSteps;
      if (late)
        std::fprintf(stderr, "%s: joined the run in progress at step %llu\n", c.name().c_str(),
                     static_cast<unsigned long long>(engine.last_done()));
    }
    if (late && !latest_done) {
      // Its kLatest inputs (parameters) come from the writers' transient-local history, each once
      // matched: said as they arrive.
      latest_said.resize(c.inputs().size(), false);
      latest_done = true;
      for (size_t i = 0; i < c.inputs().size(); ++i) {
        const InputBase* in = c.inputs()[i];
        if (in->join() != Join::kLatest || latest_said[i]) continue;
        if (!in->have_any()) {
          latest_done = false;
          continue;
        }
        latest_said[i] = true;
        std::fprintf(stderr, "%s: rejoined with the latest %s (of step %llu)\n", c.name().c_str(), in->topic().c_str(),
                     static_cast<unsigned long long>(in->newest_seq()));
      }
    }
    // The end of the run (run_end.h): every step the plant published answered, or the plant failed.
    const LifeState plant = node.state_of("plant");
    const uint64_t plant_last = node.last_seq_of("plant");
    const RunEnd end = run_end(plant, engine.done_through(plant_last));
    if (end == RunEnd::kPlantFailed) {
      end_note = "plant failed";
      break;
    }
    if (end == RunEnd::kOver) break;
    if (plant != LifeState::kFinished) continue;
    if (!lockstep && taken == 0) break;  // real time: nothing more is coming
    // Lockstep: an input that never comes (its producer died) must not hold the run forever.
    const int64_t now = steady_now_ns();
    if (finished_seen_ns == 0 || engine.last_done() != done_at_finish) {
      finished_seen_ns = now;
      done_at_finish = engine.last_done();
    } else if (now - finished_seen_ns > stall_ns) {
      end_note = "inputs of step " + std::to_string(engine.next()) + " never came";
      std::fprintf(stderr, "%s: the plant finished at step %llu, but the %s\n", c.name().c_str(),
                   static_cast<unsigned long long>(plant_last), end_note.c_str());
      break;
    }
  }
  c.finish();
  Counters& counters = node.counters();
  counters = c.counters();
  counters.rejected += engine.rejected();
  std::string msg = c.summary();
  if (!end_note.empty()) msg += (msg.empty() ? "" : "; ") + end_note;
  if (const std::string f = binder.foreign_note(); !f.empty()) {
    std::fprintf(stderr, "%s: %s\n", c.name().c_str(), f.c_str());
    msg += (msg.empty() ? "" : "; ") + f;
  }
  if (const std::string l = binder.liveliness_note(); !l.empty()) msg += (msg.empty() ? "" : "; ") + l;  // Health only
  node.publish_health(LifeState::kFinished, msg, engine.last_done());
  return stop_requested() ? 130 : 0;
}

}  // namespace foresight
