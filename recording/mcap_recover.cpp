// recover(): the readable part of a file rewritten as a complete indexed one, with a record of
// what was lost.
#include <cstdio>

#include "mcap.h"

namespace foresight::mcap {

namespace {

// The kRecoveryMetadata entries for a scan that lost something.
std::map<std::string, std::string> recovery_entries(const std::string& in_path, const ScanResult& in, uint64_t kept) {
  std::map<std::string, std::string> e;
  const bool known = in.has_summary;
  std::string numbers, spans;
  for (const Damage& d : in.damage) {
    for (const uint64_t c : d.chunks) numbers += (numbers.empty() ? "" : ",") + std::to_string(c);
    char b[64];
    std::snprintf(b, sizeof b, "%.6f-%.6f", static_cast<double>(d.start_time_ns) * 1e-9,
                  static_cast<double>(d.end_time_ns) * 1e-9);
    spans += (spans.empty() ? "" : ",") + std::string(b);
  }
  e["source"] = in_path;
  e["damaged_stretches"] = std::to_string(in.damage.size());
  e["lost_chunks"] = known ? std::to_string(in.lost_chunks()) : "unknown";
  e["lost_chunk_numbers"] = numbers;
  e["lost_messages"] = known ? std::to_string(in.lost_messages()) : "unknown";
  e["lost_log_time_s"] = spans;
  e["truncated"] = in.has_footer ? "false" : "true";
  e["reason"] = describe_loss(in);
  e["recovered_messages"] = std::to_string(kept);
  e["complete"] = "false";
  return e;
}

}  // namespace

RecoverResult recover(const std::string& in_path, const std::string& out_path, WriterOptions options,
                      const RecoverFilter& filter) {
  if (in_path == out_path) throw Error(in_path + ": recover needs a different output file");
  RecoverResult res;
  // Messages are copied in file order; schemas and channels keep their ids (the writer assigns
  // them densely, so gaps are filled with placeholders to preserve ids).
  struct Held {
    uint16_t channel;
    uint32_t seq;
    uint64_t log, pub;
    std::vector<uint8_t> data;
  };
  std::vector<Held> held;
  res.input = scan(in_path, [&](const MessageView& m) {
    held.push_back({m.channel_id, m.sequence, m.log_time_ns, m.publish_time_ns,
                    std::vector<uint8_t>(m.data, m.data + m.size)});
  });
  options.profile = res.input.profile;
  if (!res.input.library.empty()) options.library = res.input.library;
  Writer w(out_path, options);
  uint16_t next_schema = 1;
  for (const auto& [id, s] : res.input.schemas) {
    while (next_schema < id) next_schema = static_cast<uint16_t>(w.add_schema("", "", "") + 1);
    w.add_schema(s.name, s.encoding, s.data);
    next_schema = static_cast<uint16_t>(id + 1);
  }
  uint16_t next_channel = 0;
  for (const auto& [id, c] : res.input.channels) {
    while (next_channel < id) next_channel = static_cast<uint16_t>(w.add_channel(0, "", "") + 1);
    w.add_channel(c.schema_id, c.topic, c.message_encoding, c.metadata);
    next_channel = static_cast<uint16_t>(id + 1);
  }
  for (const Metadata& md : res.input.metadata) w.add_metadata(md.name, md.entries);
  for (const Held& h : held) {
    auto ch = res.input.channels.find(h.channel);
    if (ch == res.input.channels.end() || h.log > filter.until_log_time_ns) continue;
    if (filter.keep_channel && !filter.keep_channel(ch->second)) continue;
    w.write(h.channel, h.seq, h.log, h.pub, h.data.data(), h.data.size());
    ++res.messages;
  }
  // A file rewritten from a damaged one says so: it is indexed, but not the whole recording.
  if (!res.input.intact()) w.add_metadata(kRecoveryMetadata, recovery_entries(in_path, res.input, res.messages));
  w.close();
  return res;
}

}  // namespace foresight::mcap
