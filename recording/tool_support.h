// What the recording tools share (internal to recording/): decoders of a recording's messages by
// channel, and writing a whole text file.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include "recording.h"

namespace foresight::rec {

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

 private:
  const Recording& r_;
  std::map<uint16_t, const TopicInfo*> topics_;
  std::map<uint16_t, std::unique_ptr<Sample>> samples_;
};

// Writes text to p (replacing it); throws naming p if it cannot.
void write_text(const std::filesystem::path& p, const std::string& text);

}  // namespace foresight::rec
