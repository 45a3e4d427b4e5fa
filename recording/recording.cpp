#include "recording.h"

#include <dds/ddsi/ddsi_cdrstream.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

#include "foresight_idl_text.h"

namespace foresight::rec {

namespace {

void arr(FieldSink& s, const char* name, const double* v, int n) {
  for (int i = 0; i < n; ++i) s.number((std::string(name) + "_" + std::to_string(i)).c_str(), v[i]);
}
void barr(FieldSink& s, const char* name, const bool* v, int n) {
  for (int i = 0; i < n; ++i) s.unsigned_integer((std::string(name) + "_" + std::to_string(i)).c_str(), v[i] ? 1 : 0);
}

template <typename T>
void head(FieldSink& s, const T& m) {
  s.unsigned_integer("robot_id", m.robot_id);
  s.unsigned_integer("seq", m.seq);
  s.integer("stamp_ns", m.stamp_ns);
}

void fields_joint_state(const void* p, FieldSink& s) {
  const auto& m = *static_cast<const foresight_msg_JointState*>(p);
  head(s, m);
  arr(s, "q_rad", m.q_rad, 2);
  arr(s, "qd_rad_s", m.qd_rad_s, 2);
}
void fields_command(const void* p, FieldSink& s) {
  const auto& m = *static_cast<const foresight_msg_JointTorqueCommand*>(p);
  head(s, m);
  arr(s, "tau_nm", m.tau_nm, 2);
}
void fields_raw_wrench(const void* p, FieldSink& s) {
  const auto& m = *static_cast<const foresight_msg_RawWrench*>(p);
  head(s, m);
  arr(s, "force_n", m.force_n, 2);
  s.unsigned_integer("fresh", m.fresh);
}
void fields_filtered_wrench(const void* p, FieldSink& s) {
  const auto& m = *static_cast<const foresight_msg_FilteredWrench*>(p);
  head(s, m);
  arr(s, "force_n", m.force_n, 2);
  arr(s, "bias_n", m.bias_n, 2);
  s.unsigned_integer("in_contact", m.in_contact);
  s.unsigned_integer("contact_event", m.contact_event);
  arr(s, "onset_tip_m", m.onset_tip_m, 2);
}
void fields_reference(const void* p, FieldSink& s) {
  const auto& m = *static_cast<const foresight_msg_Reference*>(p);
  head(s, m);
  s.number("sample_period_s", m.sample_period_s);
  s.unsigned_integer("contact_expected", m.contact_expected);
  s.unsigned_integer("horizon_length", m.horizon._length);
  // The reference now (horizon[0]); the future samples stay in the recording.
  foresight_msg_ReferenceSample h{};
  if (m.horizon._length > 0) h = m.horizon._buffer[0];
  arr(s, "pos_m", h.pos_m, 2);
  arr(s, "vel_m_s", h.vel_m_s, 2);
  s.number("force_n", h.force_n);
}
void fields_status(const void* p, FieldSink& s) {
  const auto& m = *static_cast<const foresight_msg_ControllerStatus*>(p);
  head(s, m);
  s.text("controller", m.controller);
  s.number("cost", m.cost);
  s.unsigned_integer("iterations", m.iterations);
  s.number("compute_s", m.compute_s);
  arr(s, "tau_nm", m.tau_nm, 2);
  s.number("lambda", m.lambda);
  s.number("wall_x_m", m.wall_x_m);
}
void fields_truth(const void* p, FieldSink& s) {
  const auto& m = *static_cast<const foresight_msg_PlantTruth*>(p);
  head(s, m);
  arr(s, "q_rad", m.q_rad, 2);
  arr(s, "qd_rad_s", m.qd_rad_s, 2);
  arr(s, "tip_m", m.tip_m, 2);
  arr(s, "tip_vel_m_s", m.tip_vel_m_s, 2);
  arr(s, "contact_force_n", m.contact_force_n, 2);
  s.number("penetration_m", m.penetration_m);
  arr(s, "tau_applied_nm", m.tau_applied_nm, 2);
  barr(s, "joint_stuck", m.joint_stuck, 2);
  s.unsigned_integer("surface_stuck", m.surface_stuck);
}
void fields_estimate(const void* p, FieldSink& s) {
  const auto& m = *static_cast<const foresight_msg_ParameterEstimate*>(p);
  head(s, m);
  arr(s, "theta", m.theta, 5);
  arr(s, "covariance", m.covariance, 25);
  s.unsigned_integer("updates", m.updates);
}
void fields_nlp(const void* p, FieldSink& s) {
  const auto& m = *static_cast<const foresight_msg_NlpSolution*>(p);
  head(s, m);
  s.unsigned_integer("state_seq", m.state_seq);
  s.number("step_s", m.step_s);
  s.unsigned_integer("steps", m.tau1_nm._length);
  // The first torque of the sequence (the one a receding horizon would apply); the rest stays in
  // the recording.
  s.number("tau1_nm", m.tau1_nm._length > 0 ? m.tau1_nm._buffer[0] : 0.0);
  s.number("tau2_nm", m.tau2_nm._length > 0 ? m.tau2_nm._buffer[0] : 0.0);
  s.number("cost", m.cost);
  s.unsigned_integer("iterations", m.iterations);
  s.unsigned_integer("status", m.status);
  s.integer("ipopt_code", m.ipopt_code);
  s.number("solve_us", m.solve_us);
}
void fields_health(const void* p, FieldSink& s) {
  const auto& m = *static_cast<const foresight_msg_Health*>(p);
  s.unsigned_integer("robot_id", m.robot_id);
  s.text("component", m.component);
  s.unsigned_integer("seq", m.seq);
  s.integer("stamp_ns", m.stamp_ns);
  s.unsigned_integer("state", m.state);
  s.unsigned_integer("rejected", m.rejected);
  s.unsigned_integer("clamped", m.clamped);
  s.unsigned_integer("deadline_misses", m.deadline_misses);
  s.unsigned_integer("last_seq", m.last_seq);
  s.text("message", m.message);
}

template <typename T>
TopicInfo info(const char* short_name, bool step_stream, void (*fields)(const void*, FieldSink&)) {
  using Tr = dds::TopicTraits<T>;
  return TopicInfo{Tr::name,
                   short_name,
                   Tr::type_name,
                   Tr::desc(),
                   Tr::profile,
                   step_stream,
                   [](const void* p) -> uint64_t { return static_cast<const T*>(p)->seq; },
                   [](const void* p) -> int64_t { return static_cast<const T*>(p)->stamp_ns; },
                   fields};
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
      info<foresight_msg_JointState>("joint_state", true, fields_joint_state),
      info<foresight_msg_JointTorqueCommand>("joint_torque_command", true, fields_command),
      info<foresight_msg_RawWrench>("raw_wrench", true, fields_raw_wrench),
      info<foresight_msg_FilteredWrench>("filtered_wrench", true, fields_filtered_wrench),
      info<foresight_msg_Reference>("reference", true, fields_reference),
      info<foresight_msg_ControllerStatus>("controller_status", true, fields_status),
      info<foresight_msg_PlantTruth>("plant_truth", true, fields_truth),
      info<foresight_msg_ParameterEstimate>("parameter_estimate", false, fields_estimate),
      info<foresight_msg_Health>("health", false, fields_health),
      info<foresight_msg_NlpSolution>("nlp_solution", false, fields_nlp),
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
