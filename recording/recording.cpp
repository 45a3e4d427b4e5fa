#include "recording.h"

#include <dds/ddsi/ddsi_cdrstream.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

#include "foresight_idl_text.h"
#include "topic_fields.h"

namespace foresight::rec {

namespace {

// The table entry of topic type T: names and profile from its TopicTraits (components/framework/topic_list.h),
// its fields from the fields() overload above.
template <typename T>
TopicInfo info() {
  using Tr = dds::TopicTraits<T>;
  return TopicInfo{Tr::name,
                   Tr::short_name,
                   Tr::type_name,
                   Tr::desc(),
                   Tr::profile,
                   Tr::profile == dds::Profile::kStream,
                   [](const void* p) -> uint64_t { return static_cast<const T*>(p)->seq; },
                   [](const void* p) -> int64_t { return static_cast<const T*>(p)->stamp_ns; },
                   [](const void* p) -> uint32_t { return static_cast<const T*>(p)->robot_id; },
                   [](const void* p, FieldSink& s) { fields(*static_cast<const T*>(p), s); }};
}

template <typename T>
class TypedReader : public AnyReader {
 public:
  TypedReader(const dds::Participant& p, dds::WaitSet& ws) : t_(p), r_(p, t_, dds::Profile::kStream) { ws.attach(r_); }
  dds_entity_t reader() const override { return r_.get(); }

 private:
  dds::Topic<T> t_;
  dds::Reader<T> r_;
};

template <typename T>
class TypedWriter : public AnyWriter {
 public:
  TypedWriter(const dds::Participant& p, const char* name) : t_(p, name), w_(p, t_) {}
  void write(const void* sample) const override { w_.write(*static_cast<const T*>(sample)); }
  uint32_t matched() const override { return w_.matched(); }

 private:
  dds::Topic<T> t_;
  dds::Writer<T> w_;
};

// Calls f(T{}) with the generated type whose descriptor is desc.
template <typename F>
auto with_type(const dds_topic_descriptor_t* desc, F&& f) {
#define FORESIGHT_TRY(Type, Short, Prof) \
  if (desc == &foresight_msg_##Type##_desc) return f(foresight_msg_##Type{});
  FORESIGHT_TOPICS(FORESIGHT_TRY)
#undef FORESIGHT_TRY
  throw std::runtime_error(std::string("no Foresight topic type for descriptor ") + desc->m_typename);
}

}  // namespace

std::unique_ptr<AnyReader> make_reader(const TopicInfo& t, const dds::Participant& p, dds::WaitSet& ws) {
  return with_type(t.desc, [&](auto tag) -> std::unique_ptr<AnyReader> {
    return std::make_unique<TypedReader<decltype(tag)>>(p, ws);
  });
}

std::unique_ptr<AnyWriter> make_writer(const TopicInfo& t, const dds::Participant& p, const std::string& name) {
  const std::string n = name.empty() ? t.topic : name;
  return with_type(t.desc, [&](auto tag) -> std::unique_ptr<AnyWriter> {
    return std::make_unique<TypedWriter<decltype(tag)>>(p, n.c_str());
  });
}

const std::vector<TopicInfo>& topics() {
  static const std::vector<TopicInfo> all = {
#define FORESIGHT_INFO(Type, Short, Prof) info<foresight_msg_##Type>(),
      FORESIGHT_TOPICS(FORESIGHT_INFO)
#undef FORESIGHT_INFO
  };
  return all;
}

const TopicInfo* find_topic(const std::string& name) {
  for (const auto& t : topics())
    if (name == t.topic || name == t.short_name) return &t;
  return nullptr;
}

Sample::Sample(const TopicInfo& t) : t_(t), buf_(t.desc->m_size, 0) {}

Sample::~Sample() { clear(); }

void Sample::clear() {
  // Frees what a previous decode allocated (sequence buffers) and zeroes the sample.
  dds_sample_free(buf_.data(), t_.desc, DDS_FREE_CONTENTS);
  std::fill(buf_.begin(), buf_.end(), 0);
}

bool Sample::decode(const uint8_t* data, size_t size) {
  clear();
  if (size < 4 || size > UINT32_MAX) return false;
  // Encapsulation header: 2-byte identifier (big-endian) and 2 option bytes.
  const unsigned id = static_cast<unsigned>(data[0]) << 8 | data[1];
  uint32_t xcdr;
  bool little;
  switch (id) {
    case 0x0000: xcdr = 1; little = false; break;  // CDR_BE
    case 0x0001: xcdr = 1; little = true; break;   // CDR_LE
    case 0x0006: case 0x0008: xcdr = 2; little = false; break;  // CDR2_BE, D_CDR2_BE
    case 0x0007: case 0x0009: xcdr = 2; little = true; break;   // CDR2_LE, D_CDR2_LE
    default: return false;
  }
  // Padding bytes announced in the options (low 2 bits) are not part of the payload.
  const uint32_t pad = data[3] & 0x3u;
  const uint32_t n = static_cast<uint32_t>(size - 4);
  if (pad > n) return false;
  work_.assign(data + 4, data + size);
  const bool host_little = DDSRT_ENDIAN == DDSRT_LITTLE_ENDIAN;
  uint32_t off = 0;
  if (!dds_stream_normalize_data(reinterpret_cast<char*>(work_.data()), &off, n - pad, little != host_little, xcdr,
                                 t_.desc->m_ops))
    return false;
  dds_istream_t is;
  dds_istream_init(&is, n - pad, work_.data(), xcdr);
  dds_stream_read(&is, reinterpret_cast<char*>(buf_.data()), t_.desc->m_ops);
  dds_istream_fini(&is);
  return true;
}

mcap::Schema schema_for(const TopicInfo& t) { return mcap::Schema{0, t.type_name, "omgidl", kIdlText}; }

std::string Recording::topic_of(uint16_t channel_id) const {
  auto it = scan.channels.find(channel_id);
  return it == scan.channels.end() ? std::string() : it->second.topic;
}

std::map<std::string, std::string> Recording::metadata(const std::string& name) const {
  std::map<std::string, std::string> out;
  for (const auto& m : scan.metadata)
    if (m.name == name)
      for (const auto& [k, v] : m.entries) out[k] = v;
  return out;
}

Recording read_recording(const std::string& path, const std::vector<std::string>& only) {
  Recording r;
  std::vector<std::string> want;
  for (const auto& t : only) {
    const TopicInfo* ti = find_topic(t);
    want.push_back(ti ? ti->topic : t);
  }
  // Channels are announced before their messages, so the filter can be applied while scanning;
  // the channel table is fetched after the scan for messages outside the filter's knowledge.
  std::vector<Recording::Message> all;
  r.scan = mcap::scan(path, [&](const mcap::MessageView& m) {
    all.push_back({m.channel_id, m.sequence, m.log_time_ns, std::vector<uint8_t>(m.data, m.data + m.size)});
  });
  for (auto& m : all) {
    if (!want.empty()) {
      const std::string topic = r.topic_of(m.channel_id);
      if (std::find(want.begin(), want.end(), topic) == want.end()) continue;
    }
    r.messages.push_back(std::move(m));
  }
  std::stable_sort(r.messages.begin(), r.messages.end(),
                   [](const Recording::Message& a, const Recording::Message& b) { return a.log_time_ns < b.log_time_ns; });
  return r;
}

Recording read_recording_for(const std::string& who, const std::string& doing, const std::string& path,
                             const std::vector<std::string>& topics) {
  Recording r = read_recording(path, topics);
  std::string loss = mcap::describe_loss(r.scan);
  const auto recovery = r.metadata(mcap::kRecoveryMetadata);
  if (!recovery.empty()) {
    // A file rewritten by `foresight recover` is whole as a file but not as a recording.
    const auto reason = recovery.find("reason");
    loss += (loss.empty() ? "" : "; ") + std::string("recovered from a damaged recording: ") +
            (reason == recovery.end() ? std::string("?") : reason->second);
  }
  if (!loss.empty())
    std::fprintf(stderr, "%s: %s is not whole (%s); %s what is readable\n", who.c_str(), path.c_str(), loss.c_str(),
                 doing.c_str());
  return r;
}

std::vector<std::string> split_list(const std::string& s, char sep) {
  std::vector<std::string> out;
  size_t i = 0;
  while (i <= s.size()) {
    const size_t j = std::min(s.find(sep, i), s.size());
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j + 1;
  }
  return out;
}

}  // namespace foresight::rec
