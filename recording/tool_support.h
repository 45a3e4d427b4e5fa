// What the recording tools share (internal to recording/): decoders of a recording's messages by
// channel, and writing a whole text file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "recording.h"

namespace foresight::rec {

// Every Foresight type is @final with robot_id its first field, so plain CDR (XCDR1 or 2, either
// byte order) holds it right after the 4-byte encapsulation header: read there without decoding
// the sample (a reference preview is ~40 kB). False if the bytes are not such CDR.
inline bool cdr_robot_id(const std::vector<uint8_t>& d, uint32_t* id) {
  if (d.size() < 8 || d[0] != 0 || !(d[1] == 0 || d[1] == 1 || d[1] == 6 || d[1] == 7)) return false;
  const bool little = d[1] & 1;
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(d[4 + (little ? i : 3 - i)]) << (8 * i);
  *id = v;
  return true;
}

// Decoders, one per channel, made on first use.
class Decoders {
 public:
  explicit Decoders(const Recording& r) : r_(r) {}
  // The topic of a channel (nullptr if not a Foresight topic).
  const TopicInfo* topic(uint16_t ch) {
    auto it = topics_.find(ch);
    if (it != topics_.end()) return it->second;
    const TopicInfo* t = find_topic(r_.topic_of(ch));
    topics_[ch] = t;
    return t;
  }
  // The decoded message, or nullptr if its channel is unknown or its bytes are not a sample.
  Sample* decode(const Recording::Message& m) {
    const TopicInfo* t = topic(m.channel_id);
    if (!t) return nullptr;
    auto& s = samples_[m.channel_id];
    if (!s) s = std::make_unique<Sample>(*t);
    return s->decode(m.data.data(), m.data.size()) ? s.get() : nullptr;
  }
  // The arm a message belongs to (0 if it is no Foresight sample), read without decoding where
  // the bytes are plain CDR (cdr_robot_id).
  uint32_t robot(const Recording::Message& m) {
    if (!topic(m.channel_id)) return 0;
    if (uint32_t id; cdr_robot_id(m.data, &id)) return id;
    const Sample* s = decode(m);
    return s ? topic(m.channel_id)->robot_id(s->get()) : 0;
  }

 private:
  const Recording& r_;
  std::map<uint16_t, const TopicInfo*> topics_;
  std::map<uint16_t, std::unique_ptr<Sample>> samples_;
};

// Writes text to p (replacing it); throws naming p if it cannot.
void write_text(const std::filesystem::path& p, const std::string& text);

}  // namespace foresight::rec
