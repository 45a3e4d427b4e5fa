// What the recorder and the recording tools share: the table of Foresight topics (name, type,
// descriptor, QoS profile, field lists for CSV), decoding of the CDR bytes a recording stores into
// the generated C structs (Cyclone's own CDR stream reader), and opening a recording by topic.
#pragma once

#include <dds/dds.h>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "dds.h"
#include "mcap.h"

namespace foresight::rec {

// Receives a sample's fields in declaration order (arrays flattened as name_0, name_1, ...).
class FieldSink {
 public:
  virtual ~FieldSink() = default;
  virtual void number(const char* name, double v) = 0;
  virtual void integer(const char* name, int64_t v) = 0;
  virtual void unsigned_integer(const char* name, uint64_t v) = 0;
  virtual void text(const char* name, const char* v) = 0;
};

// One Foresight topic and how to handle its samples generically.
struct TopicInfo {
  const char* topic;      // DDS topic name, "foresight/joint_state"
  const char* short_name; // "joint_state"
  const char* type_name;  // "foresight::msg::JointState"
  const dds_topic_descriptor_t* desc;
  dds::Profile profile;
  bool step_stream;  // one sample per control step, seq = step (lost samples counted, lockstep end)
  uint64_t (*seq)(const void* sample);
  int64_t (*stamp_ns)(const void* sample);
  uint32_t (*robot_id)(const void* sample);  // the arm it belongs to
  void (*fields)(const void* sample, FieldSink& sink);  // every field, for CSV export
};

// Every Foresight topic, in a fixed order.
const std::vector<TopicInfo>& topics();
// The topic named `name` ("foresight/joint_state" or "joint_state"), or nullptr.
const TopicInfo* find_topic(const std::string& name);

// A keep-all reliable reader of one topic, attached to a waitset, for raw CDR takes.
class AnyReader {
 public:
  virtual ~AnyReader() = default;
  virtual dds_entity_t reader() const = 0;
};
// Creates the topic and a reader for it (Profile::kStream: reliable, keep-all) attached to ws.
std::unique_ptr<AnyReader> make_reader(const TopicInfo& t, const dds::Participant& p, dds::WaitSet& ws);

// A writer of one topic (the topic's own QoS profile) that publishes decoded samples.
class AnyWriter {
 public:
  virtual ~AnyWriter() = default;
  virtual void write(const void* sample) const = 0;
  virtual uint32_t matched() const = 0;
};
// Creates topic `name` (the topic's own name if empty) and a writer for it.
std::unique_ptr<AnyWriter> make_writer(const TopicInfo& t, const dds::Participant& p, const std::string& name = "");

// A decoded sample of a topic's type; frees what the decoder allocated (sequences).
class Sample {
 public:
  explicit Sample(const TopicInfo& t);
  Sample(const Sample&) = delete;
  Sample& operator=(const Sample&) = delete;
  ~Sample();
  const void* get() const { return buf_.data(); }
  void* get() { return buf_.data(); }
  template <typename T>
  const T& as() const {
    return *static_cast<const T*>(get());
  }
  // Decodes CDR bytes (with their 4-byte encapsulation header) into this sample; false if the
  // bytes are not a valid sample of the type.
  bool decode(const uint8_t* data, size_t size);

 private:
  void clear();
  const TopicInfo& t_;
  std::vector<unsigned char> buf_;
  std::vector<unsigned char> work_;
};

// Schema name, encoding and text for a topic's channel (OMG IDL of idl/foresight.idl).
mcap::Schema schema_for(const TopicInfo& t);

// The configuration metadata record names a recording carries.
inline constexpr const char* kConfigMetadata = "foresight.config";     // KEY -> file text
inline constexpr const char* kVersionMetadata = "foresight.version";   // version, git, ...
inline constexpr const char* kLostMetadata = "foresight.lost_samples"; // topic -> count, "total"

// A recording read into memory: channels by topic and every message, ordered by log time (file
// order among equal times).
struct Recording {
  mcap::ScanResult scan;
  struct Message {
    uint16_t channel_id;
    uint32_t sequence;
    uint64_t log_time_ns;
    std::vector<uint8_t> data;
  };
  std::vector<Message> messages;
  // Topic name of a channel ("" if unknown).
  std::string topic_of(uint16_t channel_id) const;
  // A metadata record's entries by name (empty if absent).
  std::map<std::string, std::string> metadata(const std::string& name) const;
};

// Reads a whole recording (tolerating a truncated tail and skipping damaged chunks); keeps only
// `topics` if non-empty.
Recording read_recording(const std::string& path, const std::vector<std::string>& topics = {});
// read_recording() for a tool: if the file is not whole (truncated, damaged, or rewritten by
// recover() from such a file), says on stderr what was lost, as
// "<who>: PATH is not whole (...); <doing> what is readable".
Recording read_recording_for(const std::string& who, const std::string& doing, const std::string& path,
                             const std::vector<std::string>& topics = {});

// Splits "a,b,c" into its non-empty parts.
std::vector<std::string> split_list(const std::string& s, char sep = ',');

}  // namespace foresight::rec
