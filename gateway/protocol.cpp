#include "protocol.h"

#include <array>

namespace foresight::gateway {

namespace {

constexpr std::array<uint32_t, 256> make_table() {
  std::array<uint32_t, 256> t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}
constexpr std::array<uint32_t, 256> kTable = make_table();

// Little-endian stores and loads, independent of the host's byte order.
void put16(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
}
void put32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}
void put64(uint8_t* p, uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}
uint16_t get16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
uint32_t get32(const uint8_t* p) {
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
uint64_t get64(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

// Size, checksum, version, type and zero reserved bytes, in that order: a corrupted version byte
// reads as a bad checksum, a well-formed frame of another version as unknown.
ParseStatus check(const uint8_t* p, size_t n, size_t size, uint8_t type) {
  if (n < size) return ParseStatus::kShort;
  if (n > size) return ParseStatus::kLong;
  if (crc32(p, size - 4) != get32(p + size - 4)) return ParseStatus::kBadChecksum;
  if (p[0] != kProtocolVersion) return ParseStatus::kUnknownVersion;
  if (p[1] != type) return ParseStatus::kWrongType;
  if (p[2] != 0 || p[3] != 0) return ParseStatus::kMalformed;
  return ParseStatus::kOk;
}

}  // namespace

const char* to_string(ParseStatus s) {
  switch (s) {
    case ParseStatus::kOk: return "ok";
    case ParseStatus::kShort: return "short";
    case ParseStatus::kLong: return "long";
    case ParseStatus::kBadChecksum: return "bad checksum";
    case ParseStatus::kUnknownVersion: return "unknown version";
    case ParseStatus::kWrongType: return "wrong type";
    case ParseStatus::kMalformed: return "malformed";
    case ParseStatus::kBadMac: return "bad mac";
  }
  return "?";
}

uint32_t crc32(const uint8_t* p, size_t n) {
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) c = kTable[(c ^ p[i]) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

void encode(const StateFrame& f, uint8_t out[kStateFrameSize]) {
  out[0] = f.version;
  out[1] = kStateType;
  put16(out + 2, 0);
  put32(out + 4, f.seq);
  put64(out + 8, f.stamp_ns);
  put32(out + 16, static_cast<uint32_t>(f.encoder_counts[0]));
  put32(out + 20, static_cast<uint32_t>(f.encoder_counts[1]));
  put16(out + 24, static_cast<uint16_t>(f.force_adc_counts[0]));
  put16(out + 26, static_cast<uint16_t>(f.force_adc_counts[1]));
  put32(out + 28, f.status);
  put32(out + 32, crc32(out, 32));
}

void encode(const CommandFrame& f, uint8_t out[kCommandFrameSize]) {
  out[0] = f.version;
  out[1] = kCommandType;
  put16(out + 2, 0);
  put32(out + 4, f.seq);
  put16(out + 8, static_cast<uint16_t>(f.torque_dac_counts[0]));
  put16(out + 10, static_cast<uint16_t>(f.torque_dac_counts[1]));
  out[12] = f.flags;
  out[13] = out[14] = out[15] = 0;
  put32(out + 16, crc32(out, 16));
}

ParseStatus decode(const uint8_t* p, size_t n, StateFrame* f) {
  const ParseStatus s = check(p, n, kStateFrameSize, kStateType);
  if (s != ParseStatus::kOk) return s;
  f->version = p[0];
  f->seq = get32(p + 4);
  f->stamp_ns = get64(p + 8);
  f->encoder_counts[0] = static_cast<int32_t>(get32(p + 16));
  f->encoder_counts[1] = static_cast<int32_t>(get32(p + 20));
  f->force_adc_counts[0] = static_cast<int16_t>(get16(p + 24));
  f->force_adc_counts[1] = static_cast<int16_t>(get16(p + 26));
  f->status = get32(p + 28);
  return ParseStatus::kOk;
}

ParseStatus decode(const uint8_t* p, size_t n, CommandFrame* f) {
  const ParseStatus s = check(p, n, kCommandFrameSize, kCommandType);
  if (s != ParseStatus::kOk) return s;
  if (p[13] != 0 || p[14] != 0 || p[15] != 0 || (p[12] & ~(kCommandEnable | kCommandReset)) != 0)
    return ParseStatus::kMalformed;
  const int16_t t0 = static_cast<int16_t>(get16(p + 8)), t1 = static_cast<int16_t>(get16(p + 10));
  if (t0 < -127 || t0 > 127 || t1 < -127 || t1 > 127) return ParseStatus::kMalformed;
  f->version = p[0];
  f->seq = get32(p + 4);
  f->torque_dac_counts[0] = t0;
  f->torque_dac_counts[1] = t1;
  f->flags = p[12];
  return ParseStatus::kOk;
}

namespace {

// The frame's checks, then the tag over the frame and its session.
template <typename Frame>
ParseStatus decode_authenticated(const uint8_t* p, size_t n, size_t size, const FrameMac& mac, Frame* f,
                                 uint64_t* session) {
  if (n < size + kAuthSize) return ParseStatus::kShort;
  if (n > size + kAuthSize) return ParseStatus::kLong;
  Frame g;
  const ParseStatus s = decode(p, size, &g);
  if (s != ParseStatus::kOk) return s;
  if (!mac.verify(p, size + kSessionSize, p + size + kSessionSize)) return ParseStatus::kBadMac;
  *f = g;
  *session = get64(p + size);
  return ParseStatus::kOk;
}

template <typename Frame>
void encode_authenticated(const Frame& f, size_t size, uint64_t session, const FrameMac& mac, uint8_t* out) {
  encode(f, out);
  put64(out + size, session);
  mac.tag(out, size + kSessionSize, out + size + kSessionSize);
}

}  // namespace

void encode(const StateFrame& f, uint64_t session, const FrameMac& mac, uint8_t out[kStateFrameSize + kAuthSize]) {
  encode_authenticated(f, kStateFrameSize, session, mac, out);
}

void encode(const CommandFrame& f, uint64_t session, const FrameMac& mac, uint8_t out[kCommandFrameSize + kAuthSize]) {
  encode_authenticated(f, kCommandFrameSize, session, mac, out);
}

ParseStatus decode(const uint8_t* p, size_t n, const FrameMac& mac, StateFrame* f, uint64_t* session) {
  return decode_authenticated(p, n, kStateFrameSize, mac, f, session);
}

ParseStatus decode(const uint8_t* p, size_t n, const FrameMac& mac, CommandFrame* f, uint64_t* session) {
  return decode_authenticated(p, n, kCommandFrameSize, mac, f, session);
}

}  // namespace foresight::gateway
