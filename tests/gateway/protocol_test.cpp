// The wire protocol: round trip, byte order, and a fuzz of the parser (fixed seed).
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "protocol.h"

namespace foresight::gateway {
namespace {

StateFrame sample_state() {
  StateFrame f;
  f.seq = 0x01020304;
  f.stamp_ns = 0x1122334455667788ull;
  f.encoder_counts[0] = -123456;
  f.encoder_counts[1] = 2000000000;
  f.force_adc_counts[0] = -2048;
  f.force_adc_counts[1] = 2047;
  f.status = kStatusForceFresh | kStatusEnabled;
  return f;
}

TEST(Protocol, Crc32MatchesTheStandardCheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(crc32(reinterpret_cast<const uint8_t*>(s), 9), 0xCBF43926u);
}

TEST(Protocol, StateRoundTripIsExactAndLittleEndian) {
  const StateFrame f = sample_state();
  uint8_t b[kStateFrameSize];
  encode(f, b);
  EXPECT_EQ(b[4], 0x04);  // seq, least significant byte first
  EXPECT_EQ(b[7], 0x01);
  EXPECT_EQ(b[8], 0x88);
  StateFrame g;
  ASSERT_EQ(decode(b, sizeof b, &g), ParseStatus::kOk);
  EXPECT_EQ(g.seq, f.seq);
  EXPECT_EQ(g.stamp_ns, f.stamp_ns);
  EXPECT_EQ(g.encoder_counts[0], f.encoder_counts[0]);
  EXPECT_EQ(g.encoder_counts[1], f.encoder_counts[1]);
  EXPECT_EQ(g.force_adc_counts[0], f.force_adc_counts[0]);
  EXPECT_EQ(g.force_adc_counts[1], f.force_adc_counts[1]);
  EXPECT_EQ(g.status, f.status);
}

TEST(Protocol, CommandRoundTripAndStatuses) {
  CommandFrame c;
  c.seq = 77;
  c.torque_dac_counts[0] = -127;
  c.torque_dac_counts[1] = 5;
  c.flags = kCommandEnable;
  uint8_t b[kCommandFrameSize];
  encode(c, b);
  CommandFrame d;
  ASSERT_EQ(decode(b, sizeof b, &d), ParseStatus::kOk);
  EXPECT_EQ(d.seq, 77u);
  EXPECT_EQ(d.torque_dac_counts[0], -127);
  EXPECT_EQ(d.torque_dac_counts[1], 5);
  EXPECT_EQ(d.flags, kCommandEnable);
  EXPECT_EQ(decode(b, sizeof b - 1, &d), ParseStatus::kShort);
  StateFrame s;
  EXPECT_EQ(decode(b, sizeof b, &s), ParseStatus::kShort);  // a command is too short for a state
  b[0] = 2;  // another version, checksum made valid
  const uint32_t crc = crc32(b, 16);
  for (int i = 0; i < 4; ++i) b[16 + i] = static_cast<uint8_t>(crc >> (8 * i));
  EXPECT_EQ(decode(b, sizeof b, &d), ParseStatus::kUnknownVersion);
  b[5] ^= 1;
  EXPECT_EQ(decode(b, sizeof b, &d), ParseStatus::kBadChecksum);
}

// ≥ 1e6 random and mutated frames: the parser never crashes, and accepts a frame only if its bytes
// are exactly a valid encoding (a mutated frame is accepted only when the mutation undid itself).
TEST(Protocol, FuzzNeverAcceptsACorruptedFrame) {
  std::mt19937_64 rng(20261215);
  uint8_t good_s[kStateFrameSize], good_c[kCommandFrameSize], b[64];
  uint64_t accepted_mutants = 0, rejected = 0;
  const int kN = 1'200'000;
  for (int it = 0; it < kN; ++it) {
    StateFrame f;
    f.seq = static_cast<uint32_t>(rng());
    f.stamp_ns = rng();
    f.encoder_counts[0] = static_cast<int32_t>(rng());
    f.encoder_counts[1] = static_cast<int32_t>(rng());
    f.force_adc_counts[0] = static_cast<int16_t>(rng());
    f.status = static_cast<uint32_t>(rng());
    encode(f, good_s);
    CommandFrame c;
    c.seq = static_cast<uint32_t>(rng());
    c.torque_dac_counts[0] = static_cast<int16_t>(static_cast<int>(rng() % 255) - 127);
    c.flags = static_cast<uint8_t>(rng() % 4);
    encode(c, good_c);
    const bool state = it % 2 == 0;
    const uint8_t* good = state ? good_s : good_c;
    const size_t size = state ? kStateFrameSize : kCommandFrameSize;
    size_t n = size;
    switch (rng() % 4) {
      case 0:  // random bytes of a random length
        n = rng() % sizeof b;
        for (size_t i = 0; i < n; ++i) b[i] = static_cast<uint8_t>(rng());
        break;
      case 1: {  // 1-3 random bit flips (CRC-32 detects every one)
        std::memcpy(b, good, size);
        const int flips = 1 + static_cast<int>(rng() % 3);
        for (int k = 0; k < flips; ++k) {
          const size_t bit = rng() % (size * 8);
          b[bit / 8] ^= static_cast<uint8_t>(1u << (bit % 8));
        }
        break;
      }
      case 2: {  // a burst of up to 4 random bytes (≤ 32 bits: detected)
        std::memcpy(b, good, size);
        const size_t at = rng() % (size - 3);
        for (size_t k = 0; k < 1 + rng() % 4; ++k) b[at + k] = static_cast<uint8_t>(rng());
        break;
      }
      default:  // truncated or extended
        std::memcpy(b, good, size);
        n = rng() % sizeof b;
        for (size_t i = size; i < n; ++i) b[i] = static_cast<uint8_t>(rng());
        break;
    }
    StateFrame fs;
    CommandFrame fc;
    const ParseStatus s1 = decode(b, n, &fs);
    const ParseStatus s2 = decode(b, n, &fc);
    const bool same = n == size && std::memcmp(b, good, size) == 0;
    const bool ok = state ? s1 == ParseStatus::kOk : s2 == ParseStatus::kOk;
    if (ok) {
      ASSERT_TRUE(same) << "iteration " << it << ": a corrupted frame was accepted";
      ++accepted_mutants;
    } else {
      ++rejected;
    }
    // The other kind never parses as this one's (their lengths differ).
    ASSERT_NE(state ? s2 : s1, ParseStatus::kOk);
  }
  EXPECT_GE(rejected + accepted_mutants, 1'000'000u);
  EXPECT_GT(rejected, 900'000u);
  std::printf("fuzz: %d frames, %llu rejected, %llu accepted (all unchanged)\n", kN, (unsigned long long)rejected,
              (unsigned long long)accepted_mutants);
}

}  // namespace
}  // namespace foresight::gateway
