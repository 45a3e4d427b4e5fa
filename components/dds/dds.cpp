#include "dds.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <atomic>
#include <map>
#include <mutex>
#include <string_view>
#include <string>

namespace foresight::dds {

Error::Error(std::string_view call, dds_return_t rc)
    : std::runtime_error(std::string(call) + " failed: " + dds_strretcode(rc)), rc_(rc) {}

void Entity::reset() {
  if (e_ > 0) dds_delete(e_);
  e_ = 0;
}

void apply_profile(Profile p, dds_qos_t* qos, bool is_writer, bool flow_control) {
  // Readers request no liveliness (infinite), so they match any writer; writers offer their lease.
  if (is_writer) dds_qset_liveliness(qos, DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(kLivelinessLeaseMs));
  switch (p) {
    case Profile::kStream:
      // Streams: reliable, and a reader keeps all. The writer retains the last 4096 samples for
      // readers matched late (discovery is not instantaneous). A KEEP_LAST writer overwrites
      // samples a slow reader has not acknowledged yet (Cyclone applies its flow control, the
      // WHC watermarks, to KEEP_ALL writers only): a starved recorder lost thousands of steps on a
      // loaded machine. So with flow control the history is KEEP_ALL, and the 4096 kept for late
      // joiners is the durability service's.
      dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
      dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
      if (is_writer && flow_control) {
        dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
        dds_qset_durability_service(qos, 0, DDS_HISTORY_KEEP_LAST, 4096, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED,
                                    DDS_LENGTH_UNLIMITED);
      } else if (is_writer) {
        dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 4096);
      } else {
        dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
      }
      break;
    case Profile::kLatest:
      dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
      dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
      break;
    case Profile::kStreamLive:
      dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
      dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
      dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
      break;
    case Profile::kBestEffort:
      dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
      dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
      break;
  }
}

void apply_partitions(const Participant& p, dds_qos_t* qos) {
  const auto& names = p.partitions();
  if (names.empty() || (names.size() == 1 && names[0].empty())) return;  // the default partition
  std::vector<const char*> ptrs;
  for (const auto& n : names) ptrs.push_back(n.c_str());
  dds_qset_partition(qos, static_cast<uint32_t>(ptrs.size()), ptrs.data());
}

namespace {
// The domains this process created, by id: shared by its participants.
std::mutex domains_mu;
std::map<uint32_t, std::weak_ptr<Entity>> domains;

// Cyclone's log, passed through to stderr but for one line: with DDS Security, a process whose
// domain is up but whose own participant is not yet created refuses the other processes' secure
// participants it hears of meanwhile ("Remote secure participant ... not allowed": no local
// participant to match them with; they are matched again once it exists). Before this process's
// first participant exists that refusal is the start-up race, not news, and is dropped; after, it
// is printed as Cyclone says it (a participant this domain's permissions do not allow).
std::atomic<bool> own_participant_ready{false};
void log_sink(void*, const dds_log_data_t* d) {
  const std::string_view m(d->message, d->size);
  if (!own_participant_ready.load() && m.find("Remote secure participant") != std::string_view::npos &&
      m.find("not allowed") != std::string_view::npos)
    return;
  std::fwrite(d->message, 1, d->size, stderr);
  if (d->size == 0 || d->message[d->size - 1] != '\n') std::fputc('\n', stderr);
}
std::once_flag log_sink_once;
}  // namespace

Participant::Participant(uint32_t domain_id, const std::string& cyclone_xml, std::string identity)
    : identity_(std::move(identity)) {
  std::call_once(log_sink_once, [] { dds_set_log_sink(log_sink, nullptr); });
  if (!cyclone_xml.empty()) {
    std::lock_guard<std::mutex> lock(domains_mu);
    domain_ = domains[domain_id].lock();
    if (!domain_) {
      domain_ = std::make_shared<Entity>(check(dds_create_domain(domain_id, cyclone_xml.c_str()), "dds_create_domain"));
      domains[domain_id] = domain_;
    }
  }
  participant_ = Entity(check(dds_create_participant(domain_id, nullptr, nullptr), "dds_create_participant"));
  own_participant_ready.store(true);
}

WaitSet::WaitSet(const Participant& p)
    : ws_(check(dds_create_waitset(p.get()), "dds_create_waitset")),
      guard_(check(dds_create_guardcondition(p.get()), "dds_create_guardcondition")) {
  check(dds_waitset_attach(ws_.get(), guard_.get(), 0), "dds_waitset_attach");
}

std::string encode_identity(const WriterIdentity& w) {
  return "component=" + w.component + ";robot=" + std::to_string(w.robot_id) + ";pid=" + std::to_string(w.pid) +
         ";host=" + w.host;
}

WriterIdentity decode_identity(std::string_view text) {
  WriterIdentity w;
  while (!text.empty()) {
    const size_t semi = text.find(';');
    const std::string_view field = text.substr(0, semi);
    text = semi == std::string_view::npos ? std::string_view() : text.substr(semi + 1);
    const size_t eq = field.find('=');
    if (eq == std::string_view::npos) continue;
    const std::string_view key = field.substr(0, eq), value = field.substr(eq + 1);
    const std::string v(value);
    if (key == "component") w.component = v;
    if (key == "host") w.host = v;
    if (key == "robot") w.robot_id = static_cast<uint32_t>(std::strtoul(v.c_str(), nullptr, 10));
    if (key == "pid") w.pid = std::strtol(v.c_str(), nullptr, 10);
  }
  return w;
}

std::string describe(const WriterIdentity& w) {
  if (w.component.empty()) return "a writer without a Foresight identity (participant " + w.participant + ")";
  return "'" + w.component + "' (pid " + std::to_string(w.pid) + " on host " + w.host + ")";
}

std::optional<WriterIdentity> matched_writer(dds_entity_t reader, dds_instance_handle_t h) {
  dds_builtintopic_endpoint_t* e = dds_get_matched_publication_data(reader, h);
  if (!e) return std::nullopt;  // unmatched meanwhile
  void* data = nullptr;
  size_t size = 0;
  WriterIdentity w;
  if (e->qos && dds_qget_userdata(e->qos, &data, &size) && data) {
    w = decode_identity(std::string_view(static_cast<const char*>(data), size));
    dds_free(data);
  }
  char id[40];
  const unsigned char* v = e->participant_key.v;
  std::snprintf(id, sizeof id, "%02x%02x%02x%02x:%02x%02x%02x%02x:%02x%02x%02x%02x", v[0], v[1], v[2], v[3], v[4],
                v[5], v[6], v[7], v[8], v[9], v[10], v[11]);
  w.participant = id;
  w.handle = h;
  dds_builtintopic_free_endpoint(e);
  return w;
}

std::vector<WriterIdentity> matched_writers(dds_entity_t reader) {
  std::vector<WriterIdentity> out;
  dds_instance_handle_t hs[64];
  const int32_t n = dds_get_matched_publications(reader, hs, 64);
  for (int32_t i = 0; i < std::min<int32_t>(n, 64); ++i)
    if (auto w = matched_writer(reader, hs[i])) out.push_back(std::move(*w));
  return out;
}

namespace {
// This machine's host name, as node identities carry it.
const std::string& this_host() {
  static const std::string h = [] {
    char buf[256] = {0};
    return gethostname(buf, sizeof buf - 1) == 0 ? std::string(buf) : std::string();
  }();
  return h;
}

}  // namespace

bool writer_process_gone(const WriterIdentity& w) {
  return w.pid > 0 && !w.host.empty() && w.host == this_host() && kill(static_cast<pid_t>(w.pid), 0) != 0 &&
         errno == ESRCH;
}

void WriterWatch::attach(dds_entity_t reader) {
  dds_listener_t* l = dds_create_listener(this);
  dds_lset_subscription_matched(l, on_matched);
  dds_lset_liveliness_changed(l, on_liveliness);
  const dds_return_t rc = dds_set_listener(reader, l);
  dds_delete_listener(l);
  check(rc, "dds_set_listener");
  changed_.store(true, std::memory_order_release);
}

void WriterWatch::on_matched(dds_entity_t, dds_subscription_matched_status_t, void* arg) {
  static_cast<WriterWatch*>(arg)->changed_.store(true, std::memory_order_release);
}

void WriterWatch::on_liveliness(dds_entity_t, dds_liveliness_changed_status_t st, void* arg) {
  auto* self = static_cast<WriterWatch*>(arg);
  std::lock_guard<std::mutex> lock(self->mu_);
  const dds_instance_handle_t h = st.last_publication_handle;
  if (st.alive_count_change < 0 && st.not_alive_count_change > 0) {
    // Alive to not alive: its lease ran out (a writer that left with a goodbye only leaves the count).
    if (self->not_alive_.insert(h).second) self->events_.push_back({h, false});
  } else if (st.alive_count_change > 0 && self->not_alive_.erase(h) > 0) {
    self->events_.push_back({h, true});
  } else if (st.not_alive_count_change < 0 && st.alive_count_change == 0) {
    self->not_alive_.erase(h);  // a not-alive writer unmatched (its participant's lease ran out)
  }
  if (!self->events_.empty()) self->has_events_.store(true, std::memory_order_release);
  self->changed_.store(true, std::memory_order_release);
}

std::set<dds_instance_handle_t> WriterWatch::not_alive() const {
  std::lock_guard<std::mutex> lock(mu_);
  return not_alive_;
}

std::vector<WriterWatch::Event> WriterWatch::take_events() {
  // Every step asks; the lock is taken only when the listener left something.
  if (!has_events_.exchange(false, std::memory_order_acq_rel)) return {};
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<Event> out;
  out.swap(events_);
  return out;
}

std::string second_writer(dds_entity_t reader, const std::string& topic, uint32_t robot_id, const WriterWatch* watch) {
  const std::set<dds_instance_handle_t> dead = watch ? watch->not_alive() : std::set<dds_instance_handle_t>();
  std::vector<WriterIdentity> same;
  for (auto& w : matched_writers(reader))
    if ((w.component.empty() || w.robot_id == robot_id) && !dead.count(w.handle) && !writer_process_gone(w))
      same.push_back(std::move(w));
  if (same.size() <= 1) return "";
  std::string who;
  for (size_t i = 0; i < same.size(); ++i)
    who += (i == 0 ? "" : i + 1 == same.size() ? " and " : ", ") + describe(same[i]);
  return topic + " has " + std::to_string(same.size()) + " writers for robot " + std::to_string(robot_id) +
         " on this domain, where one is expected: " + who;
}

namespace {
void on_matched(dds_entity_t, dds_subscription_matched_status_t, void* arg) {
  static_cast<std::atomic<bool>*>(arg)->store(true, std::memory_order_release);
}
}  // namespace

void watch_matched_writers(dds_entity_t reader, std::atomic<bool>* changed) {
  dds_listener_t* l = dds_create_listener(changed);
  dds_lset_subscription_matched(l, on_matched);
  const dds_return_t rc = dds_set_listener(reader, l);
  dds_delete_listener(l);
  check(rc, "dds_set_listener");
  changed->store(true, std::memory_order_release);
}

int WaitSet::wait(int64_t timeout_ns) const {
  dds_attach_t xs[16];
  return check(dds_waitset_wait(ws_.get(), xs, 16, timeout_ns), "dds_waitset_wait");
}

void WaitSet::stop() const { dds_set_guardcondition(guard_.get(), true); }

bool WaitSet::stopped() const {
  bool triggered = false;
  check(dds_read_guardcondition(guard_.get(), &triggered), "dds_read_guardcondition");
  return triggered;
}

}  // namespace foresight::dds
