// The step engine (components/framework/component.h StepEngine) with fake inputs, no transport: the
// step-k join of every join kind (kStep required and not, kLatest), the order of steps, lockstep
// back-pressure, a late start, real time's skip-ahead to the newest step, the refusal of a
// non-finite sample and of another robot's, and a component's last step.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "component.h"

namespace foresight {
namespace {

// A component that records what each step saw: JointState drives (kStep), the Reference joins as
// kStep (required or not), the ParameterEstimate as kLatest; it writes one command per step.
class Probe final : public Component {
 public:
  explicit Probe(bool ref_required = true, int ring = 8, uint64_t last = 0)
      : Component("probe", 1), js_(Join::kStep, true, ring), ref_(Join::kStep, ref_required, ring), last_(last) {
    declare(js_);
    declare(ref_);
    declare(est_);
    declare(cmd_w_);
  }
  struct Seen {
    uint64_t seq;
    int64_t stamp_ns;
    bool lockstep;
    uint64_t js_seq;           // the JointState selected
    int64_t ref_seq;           // the Reference selected (-1: none)
    int64_t est_seq;           // the ParameterEstimate selected (-1: none)
    bool est_updated;
  };
  bool step(const StepInfo& s) override {
    const auto* js = js_.get();
    const auto* ref = ref_.get();
    const auto* est = est_.get();
    seen.push_back({s.seq, s.stamp_ns, s.lockstep, js ? js->seq : UINT64_MAX, ref ? static_cast<int64_t>(ref->seq) : -1,
                    est ? static_cast<int64_t>(est->seq) : -1, est_.updated()});
    if (refuse_step == static_cast<int64_t>(s.seq)) return false;  // "could not": nothing written
    foresight_msg_JointTorqueCommand c{};
    c.seq = s.seq;
    cmd_w_.write(c);
    return true;
  }
  uint64_t last_step() const override { return last_; }
  In<foresight_msg_JointState> js_;
  In<foresight_msg_Reference> ref_;
  In<foresight_msg_ParameterEstimate> est_{Join::kLatest};
  Out<foresight_msg_JointTorqueCommand> cmd_w_;
  std::vector<Seen> seen;
  int64_t refuse_step = -1;

 private:
  uint64_t last_;
};

foresight_msg_JointState js(uint64_t k, uint32_t robot = 1) {
  foresight_msg_JointState s{};
  s.robot_id = robot;
  s.seq = k;
  s.stamp_ns = static_cast<int64_t>(k) * 1000000;
  s.q_rad[0] = 0.1 * static_cast<double>(k);
  return s;
}
foresight_msg_Reference ref(uint64_t k) {
  foresight_msg_Reference s{};
  s.robot_id = 1;
  s.seq = k;
  s.stamp_ns = static_cast<int64_t>(k) * 1000000;
  return s;
}
foresight_msg_ParameterEstimate est(uint64_t k) {
  foresight_msg_ParameterEstimate s{};
  s.robot_id = 1;
  s.seq = k;
  return s;
}

TEST(StepEngine, LockstepComputesStepKOnlyOnceEveryRequiredInputOfStepKIsIn) {
  Probe c;
  StepEngine e(c, true);
  EXPECT_EQ(e.run_ready(), 0);  // nothing offered
  ASSERT_TRUE(c.js_.offer(js(0)));
  EXPECT_EQ(e.run_ready(), 0);  // the reference of step 0 is missing: lockstep waits
  ASSERT_TRUE(c.ref_.offer(ref(1)));
  EXPECT_EQ(e.run_ready(), 0);  // step 1's reference is not step 0's
  ASSERT_TRUE(c.ref_.offer(ref(0)));
  EXPECT_EQ(e.run_ready(), 1);
  ASSERT_TRUE(c.js_.offer(js(1)));
  EXPECT_EQ(e.run_ready(), 1);
  ASSERT_EQ(c.seen.size(), 2u);
  for (uint64_t k = 0; k < 2; ++k) {
    EXPECT_EQ(c.seen[k].seq, k);
    EXPECT_EQ(c.seen[k].js_seq, k);
    EXPECT_EQ(c.seen[k].ref_seq, static_cast<int64_t>(k));
    EXPECT_EQ(c.seen[k].stamp_ns, static_cast<int64_t>(k) * 1000000);  // from the driving input
    EXPECT_TRUE(c.seen[k].lockstep);
    EXPECT_EQ(c.seen[k].est_seq, -1);  // a kLatest input never awaited: none has come
  }
  EXPECT_TRUE(e.any());
  EXPECT_EQ(e.last_done(), 1u);
  EXPECT_EQ(e.next(), 2u);
  EXPECT_TRUE(e.done_through(1));
  EXPECT_FALSE(e.done_through(2));
}

TEST(StepEngine, StepsRunInOrderWhateverTheOrderAnotherInputsSamplesCameIn) {
  Probe c(true, 16);
  StepEngine e(c, true);
  for (uint64_t k = 0; k < 4; ++k) c.js_.offer(js(k));
  for (uint64_t k : {3u, 2u, 1u}) {
    c.ref_.offer(ref(k));
    EXPECT_EQ(e.run_ready(), 0) << k;  // step 0 comes first: nothing after it may run before it
  }
  c.ref_.offer(ref(0));
  EXPECT_EQ(e.run_ready(), 4);
  ASSERT_EQ(c.seen.size(), 4u);
  for (uint64_t k = 0; k < 4; ++k) {
    EXPECT_EQ(c.seen[k].seq, k);
    EXPECT_EQ(c.seen[k].ref_seq, static_cast<int64_t>(k));
  }
}

TEST(StepEngine, AnInputThatIsNotRequiredIsTakenWhenThereAndNeverAwaited) {
  Probe c(/*ref_required=*/false);
  StepEngine e(c, true);
  c.js_.offer(js(0));
  EXPECT_EQ(e.run_ready(), 1);  // no reference of step 0, not awaited
  c.ref_.offer(ref(1));
  c.js_.offer(js(1));
  EXPECT_EQ(e.run_ready(), 1);
  ASSERT_EQ(c.seen.size(), 2u);
  EXPECT_EQ(c.seen[0].ref_seq, -1);
  EXPECT_EQ(c.seen[1].ref_seq, 1);  // step k's when it has come
}

TEST(StepEngine, TheLatestJoinTakesTheNewestSampleWhenItCameAndSaysWhetherItIsNew) {
  Probe c;
  StepEngine e(c, true);
  c.est_.offer(est(7));
  c.js_.offer(js(0));
  c.ref_.offer(ref(0));
  e.run_ready();
  c.js_.offer(js(1));
  c.ref_.offer(ref(1));
  e.run_ready();
  c.est_.offer(est(8));
  c.est_.offer(est(9));  // two came between steps: the step sees the last
  c.js_.offer(js(2));
  c.ref_.offer(ref(2));
  e.run_ready();
  ASSERT_EQ(c.seen.size(), 3u);
  EXPECT_EQ(c.seen[0].est_seq, 7);
  EXPECT_TRUE(c.seen[0].est_updated);
  EXPECT_EQ(c.seen[1].est_seq, 7);
  EXPECT_FALSE(c.seen[1].est_updated);  // nothing new since step 0
  EXPECT_EQ(c.seen[2].est_seq, 9);
  EXPECT_TRUE(c.seen[2].est_updated);
}

TEST(StepEngine, LockstepBackPressureHoldsAStreamHalfItsRingAheadOfTheNextStep) {
  Probe c(true, /*ring=*/8);
  StepEngine e(c, true);
  // The reference of step 0 does not come: the joint states may run at most ring/2 = 4 steps ahead.
  uint64_t k = 0;
  while (e.may_take(c.js_) && k < 100) c.js_.offer(js(k++));
  EXPECT_EQ(k, 5u);  // 0..4 taken; 4 < 0 + 4 is false after the fifth
  EXPECT_EQ(c.js_.newest_seq(), 4u);
  EXPECT_FALSE(e.may_take(c.js_));
  EXPECT_TRUE(e.may_take(c.ref_));  // the input behind is never held back
  EXPECT_TRUE(e.may_take(c.est_));  // nor a kLatest one
  c.ref_.offer(ref(0));
  c.ref_.offer(ref(1));
  EXPECT_EQ(e.run_ready(), 2);
  EXPECT_TRUE(e.may_take(c.js_));  // the window moved with the steps computed
  // Real time never holds a stream back.
  Probe rt(true, 8);
  StepEngine ert(rt, false);
  for (uint64_t j = 0; j < 50; ++j) {
    ASSERT_TRUE(ert.may_take(rt.js_));
    rt.js_.offer(js(j));
  }
}

TEST(StepEngine, ALateStartBeginsAtTheFirstStepOffered) {
  Probe c(true, 64);
  StepEngine e(c, true);
  for (uint64_t k = 500; k < 503; ++k) {
    c.js_.offer(js(k));
    c.ref_.offer(ref(k));
  }
  EXPECT_EQ(e.run_ready(), 3);
  ASSERT_EQ(c.seen.size(), 3u);
  EXPECT_EQ(c.seen.front().seq, 500u);
  EXPECT_EQ(c.seen.back().seq, 502u);
  // Once started, a gap is waited for in lockstep, not skipped.
  c.js_.offer(js(504));
  c.ref_.offer(ref(504));
  EXPECT_EQ(e.run_ready(), 0);
  EXPECT_EQ(e.next(), 503u);
}

TEST(StepEngine, RealTimeSkipsAheadToTheNewestStepAndTakesTheNewestOfAnInputBehind) {
  Probe c(true, 8);
  StepEngine e(c, false);
  c.js_.offer(js(0));
  c.ref_.offer(ref(0));
  EXPECT_EQ(e.run_ready(), 1);
  // The component fell behind: steps 1..20 came at once, more than its ring holds.
  for (uint64_t k = 1; k <= 20; ++k) c.js_.offer(js(k));
  for (uint64_t k = 1; k <= 17; ++k) c.ref_.offer(ref(k));  // the reference lags behind the state
  EXPECT_EQ(e.run_ready(), 1);
  ASSERT_EQ(c.seen.size(), 2u);
  EXPECT_EQ(c.seen[1].seq, 20u);  // the newest step, not 1
  EXPECT_EQ(c.seen[1].js_seq, 20u);
  EXPECT_EQ(c.seen[1].ref_seq, 17);  // not awaited: the newest before step 20
  EXPECT_FALSE(c.seen[1].lockstep);
  EXPECT_EQ(e.next(), 21u);
}

TEST(StepEngine, ANonFiniteSampleIsRefusedAndCountedAndAnotherRobotsIgnored) {
  Probe c;
  StepEngine e(c, true);
  foresight_msg_JointState bad = js(0);
  bad.qd_rad_s[1] = std::numeric_limits<double>::quiet_NaN();
  const char* why = nullptr;
  EXPECT_FALSE(c.js_.offer(bad, &why));
  ASSERT_NE(why, nullptr);
  EXPECT_STREQ(why, "qd_rad_s");
  EXPECT_TRUE(c.js_.refused(0));
  EXPECT_FALSE(c.js_.offer(js(0, /*robot=*/2)));  // another arm's: not taken, not counted
  EXPECT_EQ(c.js_.rejected(), 1u);
  EXPECT_EQ(e.rejected(), 1u);
  c.ref_.offer(ref(0));
  EXPECT_EQ(e.run_ready(), 0);  // step 0 has no usable state
  c.js_.offer(js(0));
  EXPECT_EQ(e.run_ready(), 1);
}

TEST(StepEngine, AStepTheComponentCouldNotComputeIsNotDoneAndTheLastStepEndsTheRun) {
  Probe c(true, 8, /*last=*/3);
  c.refuse_step = 2;
  StepEngine e(c, true);
  for (uint64_t k = 0; k < 6; ++k) {
    c.js_.offer(js(k));
    c.ref_.offer(ref(k));
  }
  EXPECT_EQ(e.run_ready(), 3);  // steps 0, 1, 2; none at or past last_step()
  EXPECT_EQ(c.seen.size(), 3u);
  EXPECT_EQ(e.last_done(), 1u);  // step 2 wrote nothing
  EXPECT_EQ(e.next(), 3u);
  EXPECT_EQ(e.run_ready(), 0);
  // Done through the plant's last step means through last_step() - 1 when that comes first.
  EXPECT_FALSE(e.done_through(5));
  Probe d(true, 8, 3);
  StepEngine ed(d, true);
  for (uint64_t k = 0; k < 6; ++k) {
    d.js_.offer(js(k));
    d.ref_.offer(ref(k));
  }
  ed.run_ready();
  EXPECT_TRUE(ed.done_through(5));
  EXPECT_TRUE(ed.done_through(2));
}

}  // namespace
}  // namespace foresight
