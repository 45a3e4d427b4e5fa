// Proves that a controller's step() does not allocate: the global operator new/delete are replaced
// by counting versions (this file is its own test executable), and the count must stay 0 across
// many steps after a warm-up, through free motion, the impact and the contact phases.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "fixtures/closed_loop.h"
#include "mpc/controller.h"
#include "mpc/controller_config.h"
#include "planner/planner_config.h"
#include "planner/trajectory.h"
#include "plant/arm.h"

namespace {
std::atomic<long> g_allocs{0};
std::atomic<bool> g_counting{false};
}  // namespace

// GCC sees malloc behind new and free behind delete once both are replaced here; they do match.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocs.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace foresight {
namespace {

// Steps a controller along the thesis reference with a synthetic state that runs through free
// motion, the wall and the slide (the tip follows the reference, pressed 0.1 mm into the wall where
// the reference is past it), and counts allocations inside step().
long allocations_in_steps(const std::string& kind) {
  const config::Scenario sc = thesis_scenario();
  const planner::Trajectory traj(sc);
  config::ControllerConfig c = default_controller(kind);
  *c.mutable_model_environment() = sc.environment();
  auto ctrl = mpc::make_controller(c);
  const plant::ArmParams arm = mpc::model_params(c);
  std::vector<planner::RefSample> ref(161);
  mpc::ControllerOutput out;
  long counted = 0;
  Eigen::Vector2d q_prev = Eigen::Vector2d::Zero();
  for (int k = 0; k < 8000; k += 3) {
    const double t = k * 0.001;
    traj.sample(t, 0.0005, 161, ref.data());
    Eigen::Vector2d tip = ref[0].pos_m;
    tip[0] = std::min(tip[0], 0.3901);
    Eigen::Vector2d q;
    if (!plant::inverse_kinematics(arm, tip, &q)) continue;
    mpc::ControllerInput in;
    in.t_s = t;
    in.q_rad = q;
    in.qd_rad_s = k > 0 ? Eigen::Vector2d((q - q_prev) / 0.003) : Eigen::Vector2d::Zero();
    q_prev = q;
    in.force_valid = true;
    in.in_contact = tip[0] > 0.39;
    in.force_n = {in.in_contact ? 5.0 : 0.0, 0.0};
    in.contact_event = in.in_contact && k % 300 == 0;
    in.onset_tip_m = tip;
    in.ref = ref.data();
    in.ref_count = 161;
    in.ref_period_s = 0.0005;
    if (k > 30) g_counting = true;  // warm-up done
    ctrl->step(in, &out);
    g_counting = false;
    counted = g_allocs.load();
  }
  return counted;
}

class NoAllocation : public ::testing::TestWithParam<const char*> {};

TEST_P(NoAllocation, StepDoesNotAllocate) {
  g_allocs = 0;
  EXPECT_EQ(allocations_in_steps(GetParam()), 0) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Controllers, NoAllocation,
                         ::testing::Values("stiffness", "impedance", "hybrid", "reduced", "empi-thesis", "empi",
                                           "pi", "joint-sd", "bfgs"));

// The counter itself works (otherwise the test above proves nothing).
TEST(NoAllocationCounter, CountsAnAllocation) {
  g_allocs = 0;
  g_counting = true;
  auto* v = new std::vector<double>(10);
  g_counting = false;
  delete v;
  EXPECT_GE(g_allocs.load(), 1);
}

}  // namespace
}  // namespace foresight

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
