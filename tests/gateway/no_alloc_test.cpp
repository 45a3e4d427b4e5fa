// The gateway's step allocates nothing (a real-time step must not call malloc): every operator new
// of the test's thread is counted while the gateway runs against the emulator (on its own thread,
// not counted), after a warm-up.
#include <gtest/gtest.h>

#include <cstdlib>
#include <new>
#include <thread>

#include "emulator.h"
#include "gateway.h"
#include "gateway_config.h"
#include "realtime.h"

namespace {
thread_local bool g_counting = false;
thread_local uint64_t g_allocations = 0;
}  // namespace

// Counted on this thread only (the emulator's thread allocates as it likes). GCC sees malloc behind
// new and free behind delete once both are replaced here; they do match.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  if (g_counting) ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace foresight::gateway {
namespace {

TEST(NoAllocation, GatewayReadWriteAndFailedAllocateNothingInTheStep) {
  config::EmulatorConfig ec = default_emulator();
  ec.set_listen_port(0);
  ec.set_lockstep(true);
  ec.set_idle_exit_s(0.3);
  Emulator emu(ec);
  std::thread robot([&] { emu.run(nullptr); });
  config::GatewayConfig g = default_gateway();
  g.set_robot_address("127.0.0.1:" + std::to_string(emu.port()));
  g.set_listen_port(0);
  g.set_reply_timeout_s(0.005);
  {
    Gateway gw(g, false);
    PlantReading r;
    // What the plant driver calls each step: read, write, and whether the plant failed.
    bool failed = false;
    auto step = [&](int k) {
      gw.read(&r);
      const double tau[2] = {10.0 * (k % 7), -1.0 * (k % 5)};
      gw.write(tau);
      failed = failed || gw.failed();
    };
    for (int k = 0; k < 50; ++k) step(k);  // warm-up: the link armed
    g_counting = true;
    for (int k = 50; k < 550; ++k) step(k);
    g_counting = false;
    EXPECT_EQ(g_allocations, 0u) << "allocations in 500 gateway steps";
    EXPECT_GT(gw.counters().state_frames, 500u);
    EXPECT_FALSE(failed) << gw.health().message;
  }
  robot.join();
}

TEST(NoAllocation, StepLatencyAllocatesNothingInTheStep) {
  StepLatency l("test", 1000);
  g_counting = true;
  for (uint64_t k = 0; k < 1000; ++k) {
    l.sent(k, static_cast<int64_t>(k) * 1000, static_cast<int64_t>(k + 1) * 1000);
    l.answered(k, static_cast<int64_t>(k) * 1000 + 50);
  }
  g_counting = false;
  EXPECT_EQ(g_allocations, 0u);
  EXPECT_EQ(l.samples_ns().size(), 1000u);
}

// The counter itself works (else the zeros above would prove nothing).
TEST(NoAllocation, TheCounterSeesAnAllocation) {
  g_allocations = 0;
  g_counting = true;
  auto* v = new std::vector<int>(100);
  g_counting = false;
  delete v;
  EXPECT_GE(g_allocations, 1u);
}

}  // namespace
}  // namespace foresight::gateway
