// The component framework: a component is a pure step object with declared typed inputs and
// outputs (topic samples), a configuration given at construction, and a health. One driver runs any
// component: over DDS in a process (components/dds/driver.h), or in memory in a test
// (components/framework/memory.h). Nothing here knows DDS, files or clocks (docs/design.md §1).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "foresight.h"  // the topic types generated from idl/foresight.idl (plain C structs)
#include "foresight_bounds.h"  // their sequences' bounds, read from the IDL
#include "topic_list.h"

namespace foresight {

// How an input joins the steps of a component.
enum class Join : uint8_t {
  kStep,    // the sample of step k: lockstep waits for it; real time takes step k's or the newest
  kLatest,  // the newest sample whenever it came (parameters): never awaited
};

// Counters a component reports on its Health topic.
struct Counters {
  uint64_t rejected = 0;         // inputs refused (NaN, out of range, stale)
  uint64_t clamped = 0;          // outputs limited
  uint64_t deadline_misses = 0;  // real-time periods missed
};

// An owned deep copy of a topic sample: sequences are copied into storage allocated once, so a ring
// of them takes samples without allocating.
template <typename T>
class SampleStore {
 public:
  SampleStore() { std::memset(&v_, 0, sizeof v_); }
  SampleStore(const SampleStore&) = delete;
  SampleStore& operator=(const SampleStore&) = delete;
  void assign(const T& s) { v_ = s; }
  const T& get() const { return v_; }

 private:
  T v_;
};

// Reference: its horizon of future samples (at most kReferenceHorizonMax) is copied.
template <>
class SampleStore<foresight_msg_Reference> {
 public:
  SampleStore();
  SampleStore(const SampleStore&) = delete;
  SampleStore& operator=(const SampleStore&) = delete;
  void assign(const foresight_msg_Reference& s);
  const foresight_msg_Reference& get() const { return v_; }

 private:
  foresight_msg_Reference v_;
  std::unique_ptr<foresight_msg_ReferenceSample[]> buf_;
};

// NlpSolution: its five sequences (at most kNlpSolutionMax each) are copied.
template <>
class SampleStore<foresight_msg_NlpSolution> {
 public:
  SampleStore();
  SampleStore(const SampleStore&) = delete;
  SampleStore& operator=(const SampleStore&) = delete;
  void assign(const foresight_msg_NlpSolution& s);
  const foresight_msg_NlpSolution& get() const { return v_; }

 private:
  foresight_msg_NlpSolution v_;
  std::unique_ptr<double[]> buf_;
};

// Why a sample is unusable, or nullptr if every number in it is finite (one overload per topic type).
#define FORESIGHT_NONFINITE_DECL(Type, Short, Prof) const char* non_finite_field(const foresight_msg_##Type& s);
FORESIGHT_TOPICS(FORESIGHT_NONFINITE_DECL)
#undef FORESIGHT_NONFINITE_DECL

// The short topic name of a topic type ("joint_state"; the DDS topic is "foresight/joint_state").
template <typename T>
struct TopicName;
#define FORESIGHT_TOPIC_NAME(Type, Short, Prof) \
  template <>                                   \
  struct TopicName<foresight_msg_##Type> {      \
    static constexpr const char* value = Short; \
  };
FORESIGHT_TOPICS(FORESIGHT_TOPIC_NAME)
#undef FORESIGHT_TOPIC_NAME

template <typename T>
class In;
template <typename T>
class Out;

// What a transport implements: it connects each declared port to its topic (one overload per type).
class Binder {
 public:
  virtual ~Binder() = default;
#define FORESIGHT_BIND_DECL(Type, Short, Prof)                \
  virtual void bind(In<foresight_msg_##Type>* in) = 0;        \
  virtual void bind(Out<foresight_msg_##Type>* out) = 0;
  FORESIGHT_TOPICS(FORESIGHT_BIND_DECL)
#undef FORESIGHT_BIND_DECL
};

// What an input port offers the step engine, whatever its type.
class InputBase {
 public:
  InputBase(const char* topic, Join join, bool required, int ring);
  virtual ~InputBase() = default;
  InputBase(const InputBase&) = delete;
  InputBase& operator=(const InputBase&) = delete;
  const std::string& topic() const { return topic_; }  // short topic name ("joint_state")
  Join join() const { return join_; }
  bool required() const { return required_; }          // lockstep waits for it (kStep only)
  int ring() const { return ring_; }                   // step slots held
  // A reader beside the loop: best effort, keep last, so that it never holds reliable writers back.
  void set_best_effort(bool on) { best_effort_ = on; }
  bool best_effort() const { return best_effort_; }
  bool have_any() const { return have_any_; }
  uint64_t newest_seq() const { return newest_; }      // newest step offered (when have_any)
  uint64_t oldest_seq() const { return oldest_; }      // first step offered
  uint64_t rejected() const { return rejected_; }      // samples refused: non-finite
  // True if the latest refused sample was the one of step k.
  bool refused(uint64_t k) const { return rejected_ > 0 && refused_seq_ == k; }
  // True if the sample of step k is held (kStep) or any sample is (kLatest).
  virtual bool has(uint64_t k) const = 0;
  // Makes get() the sample of step k (lockstep), or step k's / else the newest (real time).
  virtual void select(uint64_t k, bool lockstep) = 0;
  // Frees step k's slot once it has been used.
  virtual void release(uint64_t k) = 0;
  // Connects the port through a transport.
  virtual void bind_to(Binder& b) = 0;
  // seq and stamp_ns of the selected sample (0 when none).
  virtual uint64_t selected_seq() const = 0;
  virtual int64_t selected_stamp_ns() const = 0;

 protected:
  std::string topic_;
  Join join_;
  bool required_;
  int ring_;
  bool have_any_ = false, best_effort_ = false;
  uint64_t newest_ = 0, oldest_ = 0, rejected_ = 0, refused_seq_ = 0;
};

// What an output port offers the transport, whatever its type.
class OutputBase {
 public:
  explicit OutputBase(const char* topic) : topic_(topic) {}
  virtual ~OutputBase() = default;
  OutputBase(const OutputBase&) = delete;
  OutputBase& operator=(const OutputBase&) = delete;
  const std::string& topic() const { return topic_; }
  virtual void bind_to(Binder& b) = 0;

 private:
  std::string topic_;
};

// Where an output's samples go (a DDS writer, an in-memory bus).
template <typename T>
class Sink {
 public:
  virtual ~Sink() = default;
  virtual void write(const T& s) = 0;
};

// A typed input: the transport offers samples, the step engine selects the one of the step.
template <typename T>
class In final : public InputBase {
 public:
  explicit In(Join join = Join::kStep, bool required = true, int ring = 128)
      : InputBase(TopicName<T>::value, join, required, join == Join::kLatest ? 1 : ring),
        slots_(new SampleStore<T>[static_cast<size_t>(ring_)]),
        seqs_(new uint64_t[static_cast<size_t>(ring_)]),
        full_(new bool[static_cast<size_t>(ring_)]()) {}
  // Sets the robot whose samples are taken (others are ignored).
  void set_robot(uint32_t robot_id) { robot_ = robot_id; }
  // Takes one sample from the transport: another robot's is ignored, a non-finite one refused
  // (counted; `why_refused` says which field). Returns false if it was not taken.
  bool offer(const T& s, const char** why_refused = nullptr) {
    if (s.robot_id != robot_) return false;
    if (const char* bad = non_finite_field(s)) {
      ++rejected_;
      refused_seq_ = s.seq;
      if (why_refused) *why_refused = bad;
      return false;
    }
    const size_t i = join_ == Join::kLatest ? 0 : static_cast<size_t>(s.seq % static_cast<uint64_t>(ring_));
    slots_[i].assign(s);
    seqs_[i] = s.seq;
    full_[i] = true;
    if (!have_any_) oldest_ = s.seq;
    if (!have_any_ || s.seq >= newest_) {
      newest_ = s.seq;
      newest_slot_ = i;
    }
    have_any_ = true;
    ++updates_;
    return true;
  }
  // The selected sample, or nullptr if there is none.
  const T* get() const { return cur_; }
  // kLatest: a sample came since the previous step.
  bool updated() const { return updated_; }

  bool has(uint64_t k) const override {
    if (join_ == Join::kLatest) return have_any_;
    const size_t i = static_cast<size_t>(k % static_cast<uint64_t>(ring_));
    return full_[i] && seqs_[i] == k;
  }
  void select(uint64_t k, bool lockstep) override {
    if (join_ == Join::kLatest) {
      cur_ = have_any_ ? &slots_[0].get() : nullptr;
      updated_ = updates_ != seen_updates_;
      seen_updates_ = updates_;
      return;
    }
    if (has(k)) {
      cur_ = &slots_[k % static_cast<uint64_t>(ring_)].get();
    } else if (!lockstep && have_any_ && newest_ <= k) {
      cur_ = &slots_[newest_slot_].get();  // real time: the newest came before step k's
    } else {
      cur_ = nullptr;
    }
  }
  void release(uint64_t k) override {
    if (join_ == Join::kLatest) return;
    const size_t i = static_cast<size_t>(k % static_cast<uint64_t>(ring_));
    if (full_[i] && seqs_[i] == k && i != newest_slot_) full_[i] = false;
    cur_ = nullptr;
  }
  void bind_to(Binder& b) override { b.bind(this); }
  uint64_t selected_seq() const override { return cur_ ? cur_->seq : 0; }
  int64_t selected_stamp_ns() const override { return cur_ ? cur_->stamp_ns : 0; }

 private:
  std::unique_ptr<SampleStore<T>[]> slots_;
  std::unique_ptr<uint64_t[]> seqs_;
  std::unique_ptr<bool[]> full_;
  size_t newest_slot_ = 0;
  uint32_t robot_ = 0;
  const T* cur_ = nullptr;
  bool updated_ = false;
  uint64_t updates_ = 0, seen_updates_ = 0;
};

// A typed output: write() stamps the robot id and hands the sample to the transport.
template <typename T>
class Out final : public OutputBase {
 public:
  Out() : OutputBase(TopicName<T>::value) {}
  void set_robot(uint32_t robot_id) { robot_ = robot_id; }
  void set_sink(Sink<T>* s) { sink_ = s; }
  Sink<T>* sink() const { return sink_; }
  bool bound() const { return sink_ != nullptr; }
  // Publishes s (robot_id set here); a port left unbound drops it.
  void write(T& s) {
    s.robot_id = robot_;
    if (sink_) sink_->write(s);
  }
  void bind_to(Binder& b) override { b.bind(this); }

 private:
  Sink<T>* sink_ = nullptr;
  uint32_t robot_ = 0;
};

// What the engine tells a component about the step it computes.
struct StepInfo {
  uint64_t seq = 0;         // step k
  int64_t stamp_ns = 0;     // the run's time of step k (from the driving input)
  bool lockstep = true;
  int64_t (*now_ns)() = nullptr;  // steady clock for compute-time reports only (null: none)
};

// A component: declares its ports in its constructor, computes one step from them. Deterministic:
// in lockstep, the outputs of step k depend only on the inputs of steps ≤ k.
class Component {
 public:
  Component(std::string name, uint32_t robot_id) : name_(std::move(name)), robot_(robot_id) {}
  virtual ~Component() = default;
  Component(const Component&) = delete;
  Component& operator=(const Component&) = delete;
  const std::string& name() const { return name_; }  // Health key and log prefix
  uint32_t robot_id() const { return robot_; }
  // Computes step k from the selected inputs and writes its outputs. Returns false if it could not
  // (e.g. no reference yet in real time): nothing was written.
  virtual bool step(const StepInfo& s) = 0;
  // Called once its ports are bound, before READY (e.g. to publish an initial estimate).
  virtual void start() {}
  // Called at the end of the run, before FINISHED (e.g. to publish a final estimate).
  virtual void finish() {}
  // Out-of-loop components (the NLP beside the loop) always take the newest inputs and are never
  // awaited, even in lockstep.
  virtual bool out_of_loop() const { return false; }
  // One line for the FINISHED health message (what it estimated, counted).
  virtual std::string summary() const { return {}; }
  // Steps it will answer (0: every step the plant publishes); a step at or past it is not computed.
  virtual uint64_t last_step() const { return 0; }
  // Counters for Health; inputs refused by the ports are added by the engine.
  Counters& counters() { return counters_; }
  const std::vector<InputBase*>& inputs() const { return inputs_; }
  const std::vector<OutputBase*>& outputs() const { return outputs_; }

 protected:
  // Declares an input port; the first kStep input declared drives the steps.
  template <typename T>
  void declare(In<T>& in) {
    in.set_robot(robot_);
    inputs_.push_back(&in);
  }
  template <typename T>
  void declare(Out<T>& out) {
    out.set_robot(robot_);
    outputs_.push_back(&out);
  }

 private:
  std::string name_;
  uint32_t robot_;
  Counters counters_;
  std::vector<InputBase*> inputs_;
  std::vector<OutputBase*> outputs_;
};

// Runs a component's steps as their inputs complete, in order (the step-k join). Transport-free:
// the transport offers samples to the ports, then calls run_ready().
class StepEngine {
 public:
  StepEngine(Component& c, bool lockstep, int64_t (*now_ns)() = nullptr);
  // Computes every step whose inputs are complete, in order; returns how many were computed.
  int run_ready();
  // Next step to compute.
  uint64_t next() const { return next_; }
  // Whether any step was computed, and the last one.
  bool any() const { return any_; }
  uint64_t last_done() const { return last_done_; }
  // True if input `in` may take more samples without overrunning its ring (lockstep back-pressure).
  bool may_take(const InputBase& in) const;
  Component& component() { return c_; }
  // Sum of the ports' refusals.
  uint64_t rejected() const;
  // True once every step up to `plant_last` has been computed (or is past last_step()).
  bool done_through(uint64_t plant_last) const;

 private:
  Component& c_;
  bool lockstep_;
  int64_t (*now_ns_)();
  InputBase* trigger_ = nullptr;
  uint64_t next_ = 0, last_done_ = 0;
  bool any_ = false;
};

}  // namespace foresight
