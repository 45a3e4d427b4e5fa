#include "dds.h"

#include <string>

namespace foresight::dds {

Error::Error(std::string_view call, dds_return_t rc)
    : std::runtime_error(std::string(call) + " failed: " + dds_strretcode(rc)), rc_(rc) {}

void Entity::reset() {
  if (e_ > 0) dds_delete(e_);
  e_ = 0;
}

void apply_profile(Profile p, dds_qos_t* qos, bool is_writer, bool flow_control) {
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
    case Profile::kBestEffort:
      dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
      dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
      break;
  }
}

Participant::Participant(uint32_t domain_id, const std::string& cyclone_xml) {
  if (!cyclone_xml.empty()) {
    domain_ = Entity(check(dds_create_domain(domain_id, cyclone_xml.c_str()), "dds_create_domain"));
  }
  participant_ = Entity(check(dds_create_participant(domain_id, nullptr, nullptr), "dds_create_participant"));
}

WaitSet::WaitSet(const Participant& p)
    : ws_(check(dds_create_waitset(p.get()), "dds_create_waitset")),
      guard_(check(dds_create_guardcondition(p.get()), "dds_create_guardcondition")) {
  check(dds_waitset_attach(ws_.get(), guard_.get(), 0), "dds_waitset_attach");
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
