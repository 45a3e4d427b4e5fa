// Replay tests: every golden recording under tests/golden/ is replayed into a fresh controller of
// the recorded configuration, used as a library, step by step in lockstep order; each command it
// computes must be bit-identical to the command recorded in the run. This guards every controller
// with a golden file against regressions (tests/golden/README.md says how to regenerate them after
// an intended change).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "controller.h"
#include "mpc/controller_config.h"
#include "recording.h"

namespace fs = std::filesystem;
using namespace foresight;

namespace {

std::vector<std::string> goldens() {
  std::vector<std::string> out;
  if (fs::exists(FORESIGHT_GOLDEN_DIR))
    for (const auto& e : fs::directory_iterator(FORESIGHT_GOLDEN_DIR))
      if (e.path().extension() == ".mcap") out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

// The inputs and the recorded answer of one step, decoded.
struct Step {
  bool has_js = false, has_ref = false, has_raw = false, has_filt = false, has_cmd = false;
  foresight_msg_JointState js{};
  std::vector<mpc::RefSample> ref;
  double ref_period_s = 0.0;
  double raw_f[2] = {0, 0};
  foresight_msg_FilteredWrench filt{};
  double cmd_tau[2] = {0, 0};
};

}  // namespace

class Golden : public ::testing::TestWithParam<std::string> {};

TEST_P(Golden, TheControllerAnswersEveryRecordedStepBitForBit) {
  const std::string path = (fs::path(FORESIGHT_GOLDEN_DIR) / GetParam()).string();
  const rec::Recording r = rec::read_recording(path);
  ASSERT_TRUE(r.scan.has_footer) << path << ": " << r.scan.stop_reason;
  const auto cfg_text = r.metadata(rec::kConfigMetadata);
  ASSERT_TRUE(cfg_text.count("controller")) << path << " stores no controller configuration";
  config::ControllerConfig probe = default_controller();
  merge_text(GetParam() + ":controller", cfg_text.at("controller"), &probe);
  config::ControllerConfig cfg = default_controller(probe.kind());
  merge_text(GetParam() + ":controller", cfg_text.at("controller"), &cfg);
  if (!cfg.model().parameter_file().empty() || cfg.model().use_live_estimate())
    GTEST_SKIP() << "the controller's parameters come from outside the recording";
  auto ctrl = mpc::make_controller(cfg);

  std::map<uint64_t, Step> steps;
  std::map<uint16_t, std::unique_ptr<rec::Sample>> dec;
  for (const auto& m : r.messages) {
    const rec::TopicInfo* t = rec::find_topic(r.topic_of(m.channel_id));
    if (!t) continue;
    auto& s = dec[m.channel_id];
    if (!s) s = std::make_unique<rec::Sample>(*t);
    ASSERT_TRUE(s->decode(m.data.data(), m.data.size())) << t->topic << " seq " << m.sequence;
    const std::string n = t->short_name;
    Step& st = steps[t->seq(s->get())];
    if (n == "joint_state") {
      st.js = s->as<foresight_msg_JointState>();
      st.has_js = true;
    } else if (n == "reference") {
      const auto& v = s->as<foresight_msg_Reference>();
      st.ref.resize(v.horizon._length);
      for (uint32_t i = 0; i < v.horizon._length; ++i) {
        const auto& h = v.horizon._buffer[i];
        st.ref[i].pos_m = {h.pos_m[0], h.pos_m[1]};
        st.ref[i].vel_m_s = {h.vel_m_s[0], h.vel_m_s[1]};
        st.ref[i].force_n = h.force_n;
      }
      st.ref_period_s = v.sample_period_s;
      st.has_ref = true;
    } else if (n == "raw_wrench") {
      const auto& v = s->as<foresight_msg_RawWrench>();
      st.raw_f[0] = v.force_n[0];
      st.raw_f[1] = v.force_n[1];
      st.has_raw = true;
    } else if (n == "filtered_wrench") {
      st.filt = s->as<foresight_msg_FilteredWrench>();
      st.has_filt = true;
    } else if (n == "joint_torque_command") {
      const auto& v = s->as<foresight_msg_JointTorqueCommand>();
      st.cmd_tau[0] = v.tau_nm[0];
      st.cmd_tau[1] = v.tau_nm[1];
      st.has_cmd = true;
    }
  }

  // The inputs as the controller process assembles them (mpc/controller_node.cpp), step by step.
  uint64_t compared = 0, differ = 0;
  mpc::ControllerOutput out;
  for (const auto& [k, st] : steps) {
    if (!st.has_cmd) continue;
    ASSERT_TRUE(st.has_js && st.has_ref) << "step " << k << " lacks its inputs";
    mpc::ControllerInput in;
    in.t_s = static_cast<double>(st.js.stamp_ns) * 1e-9;
    in.q_rad = {st.js.q_rad[0], st.js.q_rad[1]};
    in.qd_rad_s = {st.js.qd_rad_s[0], st.js.qd_rad_s[1]};
    if (cfg.use_filtered_force()) {
      ASSERT_TRUE(st.has_filt) << "step " << k << " lacks its filtered wrench";
      in.force_n = {st.filt.force_n[0], st.filt.force_n[1]};
      in.in_contact = st.filt.in_contact;
      in.contact_event = st.filt.contact_event;
      in.onset_tip_m = {st.filt.onset_tip_m[0], st.filt.onset_tip_m[1]};
    } else {
      ASSERT_TRUE(st.has_raw) << "step " << k << " lacks its raw wrench";
      in.force_n = {st.raw_f[0], st.raw_f[1]};
    }
    in.force_valid = true;
    in.ref = st.ref.data();
    in.ref_count = static_cast<int>(st.ref.size());
    in.ref_period_s = st.ref_period_s;
    ctrl->step(in, &out);
    if (!std::isfinite(out.tau_nm[0]) || !std::isfinite(out.tau_nm[1])) out.tau_nm.setZero();
    const double got[2] = {out.tau_nm[0], out.tau_nm[1]};
    ++compared;
    if (std::memcmp(got, st.cmd_tau, sizeof got) != 0) {
      if (differ < 3)
        ADD_FAILURE() << GetParam() << ": step " << k << ": tau (" << got[0] << ", " << got[1] << ") but recorded ("
                      << st.cmd_tau[0] << ", " << st.cmd_tau[1] << ")";
      ++differ;
    }
  }
  EXPECT_EQ(differ, 0u) << "of " << compared << " steps";
  EXPECT_GE(compared, 1000u) << "the golden recording is too short";
}

INSTANTIATE_TEST_SUITE_P(GoldenRecordings, Golden, ::testing::ValuesIn(goldens()),
                         [](const ::testing::TestParamInfo<std::string>& i) {
                           std::string n = fs::path(i.param).stem().string();
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(Golden);
