// The gateway's step allocates nothing (a real-time step must not call malloc): every operator new
// of the test's thread is counted while the gateway runs against the emulator (on its own thread,
// not counted), after a warm-up.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <new>
#include <string>
#include <thread>

#include <openssl/crypto.h>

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

// libcrypto's own allocations (the frames' HMAC), counted the same way: its allocator is replaced
// before it allocates anything.
namespace {
void* crypto_malloc(size_t n, const char*, int) {
  if (g_counting) ++g_allocations;
  return std::malloc(n);
}
void* crypto_realloc(void* p, size_t n, const char*, int) {
  if (g_counting) ++g_allocations;
  return std::realloc(p, n);
}
void crypto_free(void* p, const char*, int) { std::free(p); }
const bool g_crypto_counted = CRYPTO_set_mem_functions(crypto_malloc, crypto_realloc, crypto_free) == 1;
}  // namespace

namespace foresight::gateway {
namespace {

TEST(NoAllocation, GatewayReadWriteAndFailedAllocateNothingInTheStep) {
  config::EmulatorConfig ec = default_emulator();
  ec.set_listen_port(0);
  ec.set_lockstep(true);
  Emulator emu(ec);
  std::atomic<bool> stop{false};
  std::thread robot([&] { emu.run(&stop); });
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
  stop.store(true);
  robot.join();
}

// With the frames authenticated (HMAC-SHA256 both ways), the step allocates nothing either, in
// libcrypto included.
TEST(NoAllocation, AnAuthenticatedLinkAllocatesNothingInTheStep) {
  ASSERT_TRUE(g_crypto_counted) << "libcrypto allocated before its allocator could be replaced";
  const std::string key = std::string(GATEWAY_NO_ALLOC_TMP) + "/no_alloc.key";
  { std::ofstream(key) << "00112233445566778899aabbccddeeff00112233445566778899aabbccddeeff\n"; }
  ::chmod(key.c_str(), 0600);
  config::EmulatorConfig ec = default_emulator();
  ec.set_listen_port(0);
  ec.set_lockstep(true);
  ec.set_mac_key_file(key);
  Emulator emu(ec);
  std::atomic<bool> stop{false};
  std::thread robot([&] { emu.run(&stop); });
  config::GatewayConfig g = default_gateway();
  g.set_robot_address("127.0.0.1:" + std::to_string(emu.port()));
  g.set_listen_port(0);
  g.set_reply_timeout_s(0.005);
  g.set_mac_key_file(key);
  {
    Gateway gw(g, false);
    PlantReading r;
    auto step = [&](int k) {
      gw.read(&r);
      const double tau[2] = {10.0 * (k % 7), -1.0 * (k % 5)};
      gw.write(tau);
    };
    for (int k = 0; k < 50; ++k) step(k);
    g_allocations = 0;
    g_counting = true;
    for (int k = 50; k < 550; ++k) step(k);
    g_counting = false;
    EXPECT_EQ(g_allocations, 0u) << "allocations in 500 authenticated gateway steps";
    EXPECT_GT(gw.counters().state_frames, 500u);
    EXPECT_EQ(gw.counters().bad_mac, 0u);
    EXPECT_FALSE(gw.failed()) << gw.health().message;
  }
  stop.store(true);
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
