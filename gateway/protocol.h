// The wire protocol between the gateway and the robot (gateway/PROTOCOL.md): fixed-layout UDP
// frames, explicit little-endian byte order, CRC-32 (IEEE 802.3), and optionally a session and an
// HMAC-SHA256 tag after each frame (authenticated link). Pure: no sockets, no allocation.
#pragma once

#include <cstddef>
#include <cstdint>

#include "frame_mac.h"

namespace foresight::gateway {

inline constexpr uint8_t kProtocolVersion = 1;
inline constexpr uint8_t kStateType = 'S';
inline constexpr uint8_t kCommandType = 'C';
inline constexpr size_t kStateFrameSize = 36;    // bytes on the wire
inline constexpr size_t kCommandFrameSize = 20;
// An authenticated frame is the frame, then its session (u64) and the HMAC-SHA256 tag of both.
inline constexpr size_t kSessionSize = 8;
inline constexpr size_t kAuthSize = kSessionSize + kMacTagSize;  // bytes after the frame
inline constexpr size_t kMaxFrameSize = kStateFrameSize + kAuthSize;  // the largest datagram of the protocol

// Status bits of a state frame.
inline constexpr uint32_t kStatusForceFresh = 1u << 0;  // a new force-sensor sample this period
inline constexpr uint32_t kStatusWatchdog = 1u << 1;    // the robot's own watchdog has latched torque 0
inline constexpr uint32_t kStatusEnabled = 1u << 2;     // the torque of the last command was applied
inline constexpr uint32_t kStatusClamped = 1u << 3;     // the amplifier limited the last command

// Flag bits of a command frame.
inline constexpr uint8_t kCommandEnable = 1u << 0;  // apply the torque (else 0)
inline constexpr uint8_t kCommandReset = 1u << 1;   // re-arm: back to the initial state, latches cleared

// Robot → gateway, once per control period.
struct StateFrame {
  uint8_t version = kProtocolVersion;
  uint32_t seq = 0;             // frames since reset
  uint64_t stamp_ns = 0;        // robot clock, ns
  int32_t encoder_counts[2] = {0, 0};
  int16_t force_adc_counts[2] = {0, 0};  // 12-bit two's complement, sign-extended
  uint32_t status = 0;
};

// Gateway → robot, once per control period.
struct CommandFrame {
  uint8_t version = kProtocolVersion;
  uint32_t seq = 0;             // commands since the gateway started; strictly increasing
  int16_t torque_dac_counts[2] = {0, 0};  // 8-bit DAC, in [-127, 127]
  uint8_t flags = 0;
};

// Result of decoding a frame; only kOk frames may be acted on.
enum class ParseStatus : uint8_t { kOk, kShort, kLong, kBadChecksum, kUnknownVersion, kWrongType, kMalformed, kBadMac };

// Name of a status, for logs.
const char* to_string(ParseStatus s);

// CRC-32 (reflected polynomial 0xEDB88320, init and final xor 0xFFFFFFFF) of n bytes.
uint32_t crc32(const uint8_t* p, size_t n);

// Writes the frame into out (kStateFrameSize / kCommandFrameSize bytes).
void encode(const StateFrame& f, uint8_t out[kStateFrameSize]);
void encode(const CommandFrame& f, uint8_t out[kCommandFrameSize]);

// Decodes n bytes; *f is written only when the result is kOk.
ParseStatus decode(const uint8_t* p, size_t n, StateFrame* f);
ParseStatus decode(const uint8_t* p, size_t n, CommandFrame* f);

// Authenticated: writes the frame, then `session` and the tag of both (size + kAuthSize bytes).
void encode(const StateFrame& f, uint64_t session, const FrameMac& mac, uint8_t out[kStateFrameSize + kAuthSize]);
void encode(const CommandFrame& f, uint64_t session, const FrameMac& mac, uint8_t out[kCommandFrameSize + kAuthSize]);

// Authenticated: length, the frame's own checks (as decode above), then the tag (kBadMac); *f and
// *session are written only when the result is kOk. The caller checks the session, then the seq.
ParseStatus decode(const uint8_t* p, size_t n, const FrameMac& mac, StateFrame* f, uint64_t* session);
ParseStatus decode(const uint8_t* p, size_t n, const FrameMac& mac, CommandFrame* f, uint64_t* session);

}  // namespace foresight::gateway
