// What the gateway trusts (issue 25): state frames from the robot's address only, readings the arm
// can physically give only (else a sensor fault, and after a few in a row a failed link), and with a
// shared key every frame authenticated (HMAC-SHA256) and bound to its session, so that a flipped bit
// or a replayed frame is refused. Lockstep, over loopback, no DDS.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <mutex>
#include <numbers>
#include <openssl/evp.h>
#include <openssl/hmac.h>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "emulated_robot.h"
#include "emulator.h"
#include "frame_mac.h"
#include "gateway.h"
#include "gateway_config.h"
#include "protocol.h"
#include "udp.h"

namespace foresight::gateway {
namespace {

using test_robot::emulator_config;
using test_robot::Robot;

config::GatewayConfig gateway_config(uint16_t robot_port) {
  config::GatewayConfig g = default_gateway();
  g.set_robot_address("127.0.0.1:" + std::to_string(robot_port));
  g.set_listen_port(0);
  g.set_reply_timeout_s(0.005);
  g.set_dead_link_frames(20);
  g.mutable_runtime()->set_start_timeout_s(0.5);  // a reset that fails, fails within 1 s
  return g;
}

// A key file of the test (owner-only, as load_mac_key asks).
std::string key_file(const std::string& name, const std::string& hex, unsigned mode = 0600) {
  const std::string p = std::string(GATEWAY_TEST_TMP) + "/" + name;
  { std::ofstream(p) << hex << "\n"; }
  ::chmod(p.c_str(), mode);
  return p;
}
const std::string kKeyHex = "000102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f";
const std::string kOtherKeyHex = "ff0102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f";

// Counts of the default encoders (640000 and 409600 per rev) for an angle.
int32_t counts_of(int joint, double q_rad) {
  const double per_rad = (joint == 0 ? 640000.0 : 409600.0) / (2.0 * std::numbers::pi);
  return static_cast<int32_t>(std::llround(q_rad * per_rad));
}

// A robot the test scripts: answers each command frame with state frame k of its session (k = 0
// answers a reset), from `frame(k)`, optionally authenticated, optionally tampered with; every
// datagram it sent is kept (a recording an attacker could replay).
class ScriptedRobot {
 public:
  using Script = std::function<StateFrame(uint32_t k)>;
  using Tamper = std::function<void(uint32_t k, std::vector<uint8_t>* bytes)>;
  explicit ScriptedRobot(Script frame, const std::string& key = "") : frame_(std::move(frame)) {
    if (!key.empty()) mac_ = std::make_unique<FrameMac>(load_mac_key(key));
    th_ = std::thread([this] { serve(); });
  }
  ~ScriptedRobot() {
    stop_.store(true);
    th_.join();
  }
  uint16_t port() const { return sock_.port(); }
  void set_tamper(Tamper t) {
    std::lock_guard<std::mutex> l(m_);
    tamper_ = std::move(t);
  }
  // The datagram sent as frame k of session `session_index` (0: the first).
  std::vector<uint8_t> sent(size_t session_index, uint32_t k) {
    std::lock_guard<std::mutex> l(m_);
    return sessions_.at(session_index).at(k);
  }
  // Sends bytes to the gateway from the robot's own address (a replay, or an on-path forger).
  void send_raw(const std::vector<uint8_t>& b) {
    std::lock_guard<std::mutex> l(m_);
    sock_.send(b.data(), b.size());
  }

 private:
  void serve() {
    uint8_t buf[256];
    while (!stop_.load()) {
      const long n = sock_.recv(buf, sizeof buf, 20'000'000, true);
      if (n < 0) continue;
      CommandFrame c;
      uint64_t session = 0;
      const ParseStatus s = mac_ ? decode(buf, static_cast<size_t>(n), *mac_, &c, &session) : decode(buf, static_cast<size_t>(n), &c);
      if (s != ParseStatus::kOk) continue;
      std::lock_guard<std::mutex> l(m_);
      if (c.flags & kCommandReset) {
        k_ = 0;
        session_ = session;
        sessions_.emplace_back();
      } else if (sessions_.empty()) {
        continue;
      } else {
        ++k_;
      }
      StateFrame f = frame_(k_);
      f.seq = k_;
      std::vector<uint8_t> b(kStateFrameSize + (mac_ ? kAuthSize : 0));
      if (mac_) encode(f, session_, *mac_, b.data());
      else encode(f, b.data());
      if (tamper_) tamper_(k_, &b);
      sessions_.back().push_back(b);
      sock_.send(b.data(), b.size());
    }
  }
  Script frame_;
  std::unique_ptr<FrameMac> mac_;
  UdpSocket sock_{0};
  std::mutex m_;
  Tamper tamper_;
  uint32_t k_ = 0;
  uint64_t session_ = 0;
  std::vector<std::vector<std::vector<uint8_t>>> sessions_;
  std::atomic<bool> stop_{false};
  std::thread th_;
};

// An arm at rest at q = (0.3, 0.6) rad with the force sensor's noise (a count that moves).
StateFrame at_rest(uint32_t k) {
  StateFrame f;
  f.stamp_ns = static_cast<uint64_t>(k) * 1'000'000;
  f.encoder_counts[0] = counts_of(0, 0.3);
  f.encoder_counts[1] = counts_of(1, 0.6);
  f.force_adc_counts[0] = static_cast<int16_t>(k % 3);
  f.status = kStatusForceFresh;
  return f;
}

// Flips bit `bit` of frame bytes and, when `fix_crc`, makes the CRC-32 valid again (a forger
// knows the CRC; only the key makes a valid tag).
void flip(std::vector<uint8_t>* b, size_t bit, bool fix_crc) {
  (*b)[bit / 8] ^= static_cast<uint8_t>(1u << (bit % 8));
  if (!fix_crc) return;
  const uint32_t crc = crc32(b->data(), kStateFrameSize - 4);
  for (int i = 0; i < 4; ++i) (*b)[kStateFrameSize - 4 + i] = static_cast<uint8_t>(crc >> (8 * i));
}

// ---------------------------------------------------------------- the robot's address only

// The attack of issue 25: a local process sends state frames with a valid CRC and the next sequence
// number, from its own port. Every one is refused and counted; the joint state published stays the
// robot's, and the run goes on.
TEST(GatewayTrust, ForgedFramesFromAnotherPortAreRefusedAndCounted) {
  Robot robot(emulator_config());
  Gateway gw(gateway_config(robot.emu.port()), false);
  UdpSocket forger(0);
  PlantReading r;
  const double zero[2] = {0.0, 0.0};
  gw.read(&r);
  const double q0 = r.joint_state.q_rad[0];
  uint64_t forged = 0;
  for (int k = 0; k < 200; ++k) {
    if (k >= 50 && k < 64) {
      // The forger's frame: the next seq, a valid CRC, q = 21082 rad, to the gateway's port.
      forger.set_peer("127.0.0.1:" + std::to_string(gw.port()));
      StateFrame f;
      f.seq = static_cast<uint32_t>(k + 1);
      f.encoder_counts[0] = counts_of(0, 21082.0);
      f.encoder_counts[1] = counts_of(1, 1.0);
      f.status = kStatusForceFresh;
      uint8_t b[kStateFrameSize];
      encode(f, b);
      forger.send(b, sizeof b);
      ++forged;
    }
    gw.write(zero);
    gw.read(&r);
    EXPECT_LT(std::abs(r.joint_state.q_rad[0] - q0), 0.01) << "a forged joint state was published at step " << k;
    EXPECT_LT(std::abs(r.joint_state.qd_rad_s[0]), 1.0) << k;
  }
  EXPECT_EQ(gw.counters().foreign, forged) << gw.health().message;
  EXPECT_EQ(gw.counters().implausible, 0u);
  EXPECT_FALSE(gw.failed()) << gw.health().message;
  EXPECT_NE(gw.health().message.find("foreign 14"), std::string::npos) << gw.health().message;
  EXPECT_GT(gw.health().faults, 0u);
}

// The emulator (the robot) takes command frames from its gateway only: a second sender's valid
// command (the next seq) is dropped and counted, and the robot stepped once per gateway command.
TEST(GatewayTrust, TheEmulatorRefusesCommandsFromAnotherSender) {
  Robot robot(emulator_config());
  UdpSocket forger(0);
  forger.set_peer("127.0.0.1:" + std::to_string(robot.emu.port()));
  int writes = 0;
  {
    Gateway gw(gateway_config(robot.emu.port()), false);
    PlantReading r;
    for (int k = 0; k < 100; ++k) {
      gw.read(&r);
      if (k == 40) {
        CommandFrame c;
        c.seq = 1000000;  // newer than any of the gateway's
        c.torque_dac_counts[0] = 127;
        c.flags = kCommandEnable;
        uint8_t b[kCommandFrameSize];
        encode(c, b);
        forger.send(b, sizeof b);
      }
      const double tau[2] = {1.0, 0.0};
      gw.write(tau);
      ++writes;
    }
    EXPECT_EQ(gw.counters().out_of_order, 0u) << "the robot answered a forged command";
  }
  robot.stop();
  EXPECT_EQ(robot.emu.counters().foreign, 1u);
  EXPECT_EQ(robot.emu.counters().commands, static_cast<uint64_t>(writes));
}

// ---------------------------------------------------------------- impossible readings

TEST(GatewayTrust, TheBoundsAreDerivedFromTheConfiguration) {
  config::GatewayConfig g = default_gateway();
  const SensorBounds b = sensor_bounds(g);
  // Joint limits ±3.2 rad widened by the margin, a full turn.
  EXPECT_DOUBLE_EQ(b.q_min_rad[0], -3.2 - 2.0 * std::numbers::pi);
  EXPECT_DOUBLE_EQ(b.q_max_rad[1], 3.2 + 2.0 * std::numbers::pi);
  // The speed the actuators' work over the widened ranges could give the arm (the thesis arm:
  // λ_min(M) ≈ 0.058 kg·m² at q2 = 0; 1897 J), doubled: a few hundred rad/s, far above any real motion.
  EXPECT_GT(b.qd_max_rad_s[0], 200.0);
  EXPECT_LT(b.qd_max_rad_s[0], 700.0);
  EXPECT_DOUBLE_EQ(b.qd_max_rad_s[0], b.qd_max_rad_s[1]);
  set2(g.mutable_max_joint_speed_rad_s(), 4.0, 6.0);
  g.set_sensor_margin_rad(0.1);
  const SensorBounds c = sensor_bounds(g);
  EXPECT_DOUBLE_EQ(c.qd_max_rad_s[0], 4.0);
  EXPECT_DOUBLE_EQ(c.qd_max_rad_s[1], 6.0);
  EXPECT_DOUBLE_EQ(c.q_max_rad[0], 3.3);
  // Stronger actuators can move the arm faster: the derived bound grows with the torque limits.
  config::GatewayConfig strong = default_gateway();
  set2(strong.mutable_torque_limit_nm(), 360.0, 40.0);
  EXPECT_NEAR(sensor_bounds(strong).qd_max_rad_s[0], 2.0 * b.qd_max_rad_s[0], 1e-9);
}

// One impossible reading (each kind) is counted and not published; the next good frame is.
TEST(GatewayTrust, AnImpossibleReadingIsASensorFaultNotAState) {
  struct Case {
    const char* what;
    std::function<void(StateFrame*)> spoil;
  };
  const Case cases[] = {
      {"beyond the joint limit", [](StateFrame* f) { f->encoder_counts[0] = counts_of(0, 21082.0); }},
      {"beyond the limit by more than the margin",
       [](StateFrame* f) { f->encoder_counts[1] = counts_of(1, -3.2 - 2.0 * std::numbers::pi - 0.05); }},
      {"a jump the arm cannot make", [](StateFrame* f) { f->encoder_counts[1] = counts_of(1, 0.6 + 1.0); }},
      {"a force count no 12-bit ADC gives", [](StateFrame* f) { f->force_adc_counts[1] = 3000; }},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    ScriptedRobot robot([&](uint32_t k) {
      StateFrame f = at_rest(k);
      if (k == 30) c.spoil(&f);
      return f;
    });
    Gateway gw(gateway_config(robot.port()), false);
    PlantReading r;
    const double zero[2] = {0.0, 0.0};
    for (int k = 0; k < 60; ++k) {
      gw.read(&r);
      EXPECT_NEAR(r.joint_state.q_rad[0], 0.3, 1e-4) << "step " << k;
      EXPECT_NEAR(r.joint_state.q_rad[1], 0.6, 1e-4) << "step " << k;
      EXPECT_LT(std::abs(r.joint_state.qd_rad_s[1]), 1e-6) << "step " << k;
      EXPECT_LT(std::abs(r.raw_wrench.force_n[1]), 1.0) << "step " << k;
      gw.write(zero);
    }
    EXPECT_EQ(gw.counters().implausible, 1u) << gw.health().message;
    EXPECT_EQ(gw.counters().missing, 1u) << "the faulty frame's step had no new state";
    EXPECT_FALSE(gw.failed()) << gw.health().message;
    EXPECT_NE(gw.health().message.find("impossible 1"), std::string::npos) << gw.health().message;
  }
}

// A sensor that keeps giving impossible readings fails the link after sensor_fault_frames (3) in a
// row: torque 0, the failure's message names the fault.
TEST(GatewayTrust, ImpossibleReadingsInARowFailTheLinkWithTorqueZero) {
  ScriptedRobot robot([](uint32_t k) {
    StateFrame f = at_rest(k);
    if (k >= 20) f.encoder_counts[0] = counts_of(0, 21082.0);
    return f;
  });
  Gateway gw(gateway_config(robot.port()), false);
  PlantReading r;
  const double tau[2] = {20.0, 2.0};
  int failed_at = -1;
  for (int k = 0; k < 40 && failed_at < 0; ++k) {
    gw.read(&r);
    gw.write(tau);
    if (gw.failed()) failed_at = k;
  }
  // Frame 20 comes with step 19's command; frames 20, 21, 22 are the three in a row.
  EXPECT_EQ(failed_at, 21) << gw.health().message;
  EXPECT_EQ(gw.counters().implausible, 3u);
  const std::string m = gw.health().message;
  EXPECT_EQ(m.rfind("sensor fault: 3 impossible state frames in a row (joint 1 at 2.108e+04 rad, beyond 9.483)", 0), 0u) << m;
  EXPECT_TRUE(gw.health().failed);
  gw.read(&r);
  gw.write(tau);
  EXPECT_EQ(gw.last_command().flags & kCommandEnable, 0);
  EXPECT_EQ(gw.last_command().torque_dac_counts[0], 0);
}

// The real robot's frames never look impossible: the emulator under a torque that swings the arm.
TEST(GatewayTrust, TheEmulatedArmInMotionGivesNoFault) {
  Robot robot(emulator_config());
  config::GatewayConfig g = gateway_config(robot.emu.port());
  Gateway gw(g, false);
  PlantReading r;
  double fastest = 0;
  for (int k = 0; k < 1500; ++k) {
    gw.read(&r);
    fastest = std::max(fastest, std::abs(r.joint_state.qd_rad_s[1]));
    const double tau[2] = {40.0 * std::sin(0.01 * k), 8.0 * std::cos(0.02 * k)};
    gw.write(tau);
  }
  EXPECT_GT(fastest, 1.0) << "the arm did not move: this test needs it to";
  EXPECT_EQ(gw.counters().implausible, 0u) << gw.health().message;
}

// ---------------------------------------------------------------- the frames' MAC

TEST(FrameMac, MatchesRfc4231AndLibcrypto) {
  auto hex = [](const uint8_t* p, size_t n) {
    std::string s;
    char b[3];
    for (size_t i = 0; i < n; ++i) {
      std::snprintf(b, sizeof b, "%02x", p[i]);
      s += b;
    }
    return s;
  };
  auto tag_of = [&](const std::vector<uint8_t>& key, const std::string& msg) {
    uint8_t t[kMacTagSize];
    FrameMac(key).tag(reinterpret_cast<const uint8_t*>(msg.data()), msg.size(), t);
    return hex(t, sizeof t);
  };
  // RFC 4231 test cases 1, 2 and 6 (a key longer than the block is hashed first).
  EXPECT_EQ(tag_of(std::vector<uint8_t>(20, 0x0b), "Hi There"),
            "b0344c61d8db38535ca8afceaf0bf12b881dc200c9833da726e9376c2e32cff7");
  EXPECT_EQ(tag_of({'J', 'e', 'f', 'e'}, "what do ya want for nothing?"),
            "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843");
  EXPECT_EQ(tag_of(std::vector<uint8_t>(131, 0xaa), "Test Using Larger Than Block-Size Key - Hash Key First"),
            "60e431591ee0b67f0d8a26aacbf5b77f8e0bc6213728c5140546040f0ee37f54");
  // And libcrypto's own HMAC on random keys and frames.
  std::mt19937_64 rng(25);
  for (int it = 0; it < 200; ++it) {
    std::vector<uint8_t> key(1 + rng() % 100), msg(rng() % 80);
    for (auto& b : key) b = static_cast<uint8_t>(rng());
    for (auto& b : msg) b = static_cast<uint8_t>(rng());
    uint8_t ref[EVP_MAX_MD_SIZE];
    unsigned len = 0;
    HMAC(EVP_sha256(), key.data(), static_cast<int>(key.size()), msg.data(), msg.size(), ref, &len);
    ASSERT_EQ(len, kMacTagSize);
    uint8_t t[kMacTagSize];
    FrameMac m(key);
    m.tag(msg.data(), msg.size(), t);
    EXPECT_EQ(std::memcmp(t, ref, kMacTagSize), 0) << "iteration " << it;
    EXPECT_TRUE(m.verify(msg.data(), msg.size(), ref));
    t[it % kMacTagSize] ^= 1;
    EXPECT_FALSE(m.verify(msg.data(), msg.size(), t));
  }
}

TEST(FrameMac, AnAuthenticatedFrameRoundTripsAndAnyFlippedBitIsRefused) {
  const FrameMac mac(load_mac_key(key_file("rt.key", kKeyHex)));
  StateFrame f = at_rest(7);
  f.seq = 7;
  std::vector<uint8_t> b(kStateFrameSize + kAuthSize);
  encode(f, 0x1122334455667788ull, mac, b.data());
  StateFrame g;
  uint64_t session = 0;
  ASSERT_EQ(decode(b.data(), b.size(), mac, &g, &session), ParseStatus::kOk);
  EXPECT_EQ(session, 0x1122334455667788ull);
  EXPECT_EQ(g.seq, 7u);
  EXPECT_EQ(g.encoder_counts[0], f.encoder_counts[0]);
  EXPECT_EQ(decode(b.data(), kStateFrameSize, &g), ParseStatus::kOk) << "the frame itself is a version-1 frame";
  EXPECT_EQ(decode(b.data(), b.size(), &g), ParseStatus::kLong) << "an unauthenticated receiver refuses it";
  EXPECT_EQ(decode(b.data(), kStateFrameSize, mac, &g, &session), ParseStatus::kShort);
  // Every single bit: with the CRC made valid again, the tag (or the frame's own checks) refuse it.
  for (size_t bit = 0; bit < b.size() * 8; ++bit) {
    std::vector<uint8_t> x = b;
    flip(&x, bit, bit < (kStateFrameSize - 4) * 8);
    const ParseStatus s = decode(x.data(), x.size(), mac, &g, &session);
    EXPECT_NE(s, ParseStatus::kOk) << "bit " << bit;
    if (bit >= kStateFrameSize * 8) {
      EXPECT_EQ(s, ParseStatus::kBadMac) << "bit " << bit;
    }
  }
  // Another key's tag.
  const FrameMac other(load_mac_key(key_file("rt_other.key", kOtherKeyHex)));
  EXPECT_EQ(decode(b.data(), b.size(), other, &g, &session), ParseStatus::kBadMac);
}

TEST(FrameMac, KeyFilesAreCheckedWithAClearMessage) {
  auto refusal = [](const std::string& path) {
    try {
      load_mac_key(path);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(refusal(key_file("ok.key", kKeyHex)), "");
  EXPECT_NE(refusal(key_file("open.key", kKeyHex, 0644)).find("readable or writable by others than its owner (mode 644)"),
            std::string::npos);
  EXPECT_NE(refusal(key_file("short.key", "00112233")).find("holds 8 hex digits: a key needs at least 64"), std::string::npos);
  EXPECT_NE(refusal(key_file("bad.key", kKeyHex + "zz")).find("holds 'z', not a hex digit"), std::string::npos);
  EXPECT_NE(refusal(key_file("odd.key", kKeyHex + "0")).find("odd number"), std::string::npos);
  const std::string none = refusal(std::string(GATEWAY_TEST_TMP) + "/no_such.key");
  EXPECT_NE(none.find("cannot be read"), std::string::npos) << none;
  EXPECT_NE(none.find("openssl rand -hex 32"), std::string::npos) << none;
}

// Gateway and emulator with the same key: the link runs, and gives exactly the states of the
// unauthenticated link.
TEST(GatewayMac, AnAuthenticatedLinkGivesTheSameStates) {
  const std::string key = key_file("link.key", kKeyHex);
  auto run = [&](bool authenticated) {
    config::EmulatorConfig ec = emulator_config();
    if (authenticated) ec.set_mac_key_file(key);
    Robot robot(ec);
    config::GatewayConfig g = gateway_config(robot.emu.port());
    if (authenticated) g.set_mac_key_file(key);
    Gateway gw(g, false);
    PlantReading r;
    std::vector<double> q;
    for (int k = 0; k < 300; ++k) {
      gw.read(&r);
      q.push_back(r.joint_state.q_rad[0]);
      q.push_back(r.raw_wrench.force_n[1]);
      const double tau[2] = {20.0 * std::sin(0.01 * k), 3.0};
      gw.write(tau);
    }
    EXPECT_EQ(gw.counters().bad_mac + gw.counters().old_session + gw.counters().bad_frame, 0u) << gw.health().message;
    EXPECT_EQ(gw.counters().missing, 0u) << gw.health().message;
    return q;
  };
  EXPECT_EQ(run(true), run(false));
}

// An on-path forger (from the robot's own address) flips a bit and fixes the CRC: the tag refuses
// it, before the seq is looked at. Without fixing the CRC it is a bad checksum (the CRC comes first).
TEST(GatewayMac, AFlippedBitIsRefusedByTheMac) {
  const std::string key = key_file("flip.key", kKeyHex);
  ScriptedRobot robot(at_rest, key);
  robot.set_tamper([](uint32_t k, std::vector<uint8_t>* b) {
    if (k == 20) flip(b, 16 * 8 + 3, true);   // encoder count of joint 1, CRC valid again
    if (k == 30) flip(b, 16 * 8 + 3, false);  // the same bit, CRC left as it was
  });
  config::GatewayConfig g = gateway_config(robot.port());
  g.set_mac_key_file(key);
  Gateway gw(g, false);
  PlantReading r;
  const double zero[2] = {0.0, 0.0};
  for (int k = 0; k < 50; ++k) {
    gw.read(&r);
    EXPECT_EQ(r.joint_state.q_rad[0], static_cast<double>(counts_of(0, 0.3)) / (640000.0 / (2.0 * std::numbers::pi)))
        << "a tampered frame was published at step " << k;
    gw.write(zero);
  }
  EXPECT_EQ(gw.counters().bad_mac, 1u) << gw.health().message;
  EXPECT_EQ(gw.counters().bad_checksum, 1u) << gw.health().message;
  EXPECT_EQ(gw.counters().missing, 2u);
  EXPECT_EQ(gw.counters().state_frames, 49u);
}

// A replayed frame: within its session its seq is old (out of order); after a reset (a new
// session) an old session's frame is refused even with a seq ahead of the new session's, which the
// seq alone would have let through.
TEST(GatewayMac, AReplayedOldFrameIsRefused) {
  const std::string key = key_file("replay.key", kKeyHex);
  ScriptedRobot robot([](uint32_t k) {
    StateFrame f = at_rest(k);
    f.encoder_counts[0] += static_cast<int32_t>(k);  // each frame its own reading
    return f;
  }, key);
  config::GatewayConfig g = gateway_config(robot.port());
  g.set_mac_key_file(key);
  Gateway gw(g, false);
  PlantReading r;
  const double zero[2] = {0.0, 0.0};
  for (int k = 0; k < 40; ++k) {
    gw.read(&r);
    gw.write(zero);
  }
  const uint64_t first_session = gw.session();
  // Within the session: frame 10 again.
  robot.send_raw(robot.sent(0, 10));
  gw.read(&r);
  gw.write(zero);
  EXPECT_EQ(gw.counters().out_of_order, 1u) << gw.health().message;
  // A new session (the link re-armed), 5 frames in; frame 30 of the first session replayed.
  gw.reset();
  EXPECT_NE(gw.session(), first_session);
  for (int k = 0; k < 5; ++k) {
    gw.read(&r);
    gw.write(zero);
  }
  gw.read(&r);  // frame 5 of the new session
  robot.send_raw(robot.sent(0, 30));
  gw.write(zero);  // its answer, frame 6, comes after the replay
  gw.read(&r);
  EXPECT_EQ(gw.counters().old_session, 1u) << gw.health().message;
  const double per_rad = 640000.0 / (2.0 * std::numbers::pi);
  EXPECT_EQ(r.joint_state.q_rad[0], static_cast<double>(counts_of(0, 0.3) + 6) / per_rad)
      << "not the session's own frame 6 (frame 30 of the old session was taken?)";
  EXPECT_EQ(gw.counters().out_of_order, 1u) << gw.health().message;
  EXPECT_FALSE(gw.failed());
}

// Keys that differ (or a key on one side only): the robot answers nothing the gateway can take,
// and the gateway's reset fails saying where to look.
TEST(GatewayMac, AKeyMismatchFailsTheResetWithAHint) {
  config::EmulatorConfig ec = emulator_config();
  ec.set_mac_key_file(key_file("emu.key", kOtherKeyHex));
  Robot robot(ec);
  config::GatewayConfig g = gateway_config(robot.emu.port());
  g.set_mac_key_file(key_file("gw.key", kKeyHex));
  Gateway gw(g, false);
  PlantReading r;
  try {
    gw.read(&r);
    FAIL() << "the reset was answered";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("did not answer a reset within 1"), std::string::npos) << m;
    EXPECT_NE(m.find("the same mac_key_file"), std::string::npos) << m;
  }
  robot.stop();
  EXPECT_GT(robot.emu.counters().bad_mac, 0u);
}

}  // namespace
}  // namespace foresight::gateway
