// The one driver of every component process: binds a component's ports to DDS topics, publishes its
// Health (READY, FINISHED with its last step and summary), joins step k's inputs through the step
// engine, refuses bad inputs (counted, reported), and ends the run when the plant has finished and
// every step it published is answered (docs/design.md §1-2).
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <utility>

#include "component.h"
#include "config.pb.h"
#include "runtime.h"

namespace foresight {

// A component process's parts, made from its configuration file (each kind's make_* function):
// what its process runs with run_component, or `foresight group` composes with a plant.
struct ComponentParts {
  std::unique_ptr<Component> component;
  config::RuntimeConfig runtime;
  config::DdsConfig dds;
  std::function<void()> after;  // what the process does once its run is over (a summary line); may be empty
};

// Runs `c` over DDS until the run ends or a stop is requested. Returns the process exit code: 0 at
// the end of a run, 130 after SIGINT/SIGTERM.
int run_component(Component& c, const config::RuntimeConfig& rt, const config::DdsConfig& dds);

// Connects ports to DDS readers and writers on one participant; readers are attached to `ws`.
class DdsBinder final : public Binder {
 public:
  // `robot_id`: the robot whose writers count for the one-writer check (writer_conflict). `live`:
  // stream inputs take only samples written from now on (dds::Profile::kStreamLive; a restarted
  // real-time component), not the writers' history.
  DdsBinder(const dds::Participant& p, dds::WaitSet& ws, std::string component, uint32_t robot_id, bool live = false);
  ~DdsBinder() override;
#define FORESIGHT_DDS_BIND(Type, Short, Prof)                   \
  void bind(In<foresight_msg_##Type>* in) override;             \
  void bind(Out<foresight_msg_##Type>* out) override;
  FORESIGHT_TOPICS(FORESIGHT_DDS_BIND)
#undef FORESIGHT_DDS_BIND
  // Takes samples of every input into its port (at most `chunk` each, only for ports `may_take`
  // allows); returns how many were taken.
  template <typename MayTake>
  int poll(MayTake&& may_take, int chunk) {
    int n = 0;
    for (auto& f : feeds_)
      if (may_take(f->port())) n += f->poll(chunk);
    return n;
  }

  // Every input's topic has one writer per robot (the one producer of docs/design.md §1.3): if an
  // input's reader has matched a second writer for this robot since the last call, a message naming
  // the topic and both writers' components; "" otherwise. Cheap when nothing changed (one atomic
  // load per input), so drivers call it every step.
  std::string writer_conflict();
  // Says on stderr which writers of the inputs lost their liveliness: at once when the writer's
  // process is gone (found within dds::kLivelinessLeaseMs), else once it has stayed silent for
  // kLivelinessGraceMs more (a hung process); a lapse that ends sooner (a busy host) is only counted
  // (liveliness_note). Cheap when nothing changed.
  void report_liveliness();
  // "writers of its inputs were silent past their liveliness lease N times and came back within
  // ... ms (a busy host)", or "" when none was.
  std::string liveliness_note() const;
  static constexpr int kLivelinessGraceMs = 2000;

  // Samples of another robot that reached an input (each reader filters them on arrival, so 0 unless
  // the filter failed); they are ignored, never counted as refused or lost.
  uint64_t foreign_samples() const;
  // "N samples of other robots reached its inputs (ignored)", or "" when none did.
  std::string foreign_note() const;

  // One input's reader.
  class Feed {
   public:
    virtual ~Feed() = default;
    virtual int poll(int chunk) = 0;
    virtual const InputBase& port() const = 0;
    virtual dds_entity_t reader() const = 0;
    dds::WriterWatch watch;  // the reader's writers: matched set and liveliness (outlives the reader)
    uint64_t foreign = 0;    // samples of another robot taken (and ignored)
  };
  // One output's writer.
  class Writer {
   public:
    virtual ~Writer() = default;
  };

 private:
  const dds::Participant& p_;
  dds::WaitSet& ws_;
  std::string component_;
  uint32_t robot_id_;
  bool live_;
  std::vector<std::unique_ptr<Feed>> feeds_;
  std::vector<std::unique_ptr<Writer>> writers_;
  // A writer whose liveliness lapsed and that has not come back yet.
  struct Lapse {
    std::string who, topic;
    int64_t since_ns = 0;  // steady clock
    bool said = false;     // its loss has been printed
  };
  std::map<std::pair<const Feed*, dds_instance_handle_t>, Lapse> lapses_;
  uint64_t short_lapses_ = 0;
};

}  // namespace foresight
