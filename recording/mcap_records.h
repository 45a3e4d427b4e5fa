// The MCAP record layout (spec, "Records") shared by the writer, the reader and recovery: the magic,
// little-endian encoding, a bounds-checked decoding cursor, and one encoder and one parser per
// record body, so that a record is laid out in one place whichever section it is written to.
// Internal to the MCAP library (recording/mcap_*.cpp); users include mcap.h.
#pragma once

#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "mcap.h"

namespace foresight::mcap::detail {

inline constexpr uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};
inline constexpr size_t kRecordPrefix = 9;  // opcode + u64 length
inline constexpr size_t kFooterBody = 20;   // summary start, summary offset start, summary CRC
inline constexpr size_t kMessageHeader = 2 + 4 + 8 + 8;  // channel, sequence, log time, publish time

// ---------------------------------------------------------------- little-endian encoding

// Appends v to b, little-endian (a string: u32 length, then its bytes).
inline void put_u8(std::vector<uint8_t>& b, uint8_t v) { b.push_back(v); }
inline void put_u16(std::vector<uint8_t>& b, uint16_t v) {
  b.push_back(static_cast<uint8_t>(v));
  b.push_back(static_cast<uint8_t>(v >> 8));
}
inline void put_u32(std::vector<uint8_t>& b, uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
}
inline void put_u64(std::vector<uint8_t>& b, uint64_t v) {
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
}
inline void put_bytes(std::vector<uint8_t>& b, const void* p, size_t n) {
  const auto* c = static_cast<const uint8_t*>(p);
  b.insert(b.end(), c, c + n);
}
inline void put_string(std::vector<uint8_t>& b, std::string_view s) {
  put_u32(b, static_cast<uint32_t>(s.size()));
  put_bytes(b, s.data(), s.size());
}
// A map as the spec lays it out: u32 byte length, then its entries.
void put_string_map(std::vector<uint8_t>& b, const std::map<std::string, std::string>& m);
void put_u16_u64_map(std::vector<uint8_t>& b, const std::map<uint16_t, uint64_t>& m);
// Writes a u64 at p.
inline void patch_u64(uint8_t* p, uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}
// Reads a u64 at p.
inline uint64_t load_u64(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(p[i]) << (8 * i);
  return v;
}

// Bounds-checked little-endian decoding of one record body; ok() turns false on overrun.
class Cursor {
 public:
  Cursor(const uint8_t* p, size_t n) : p_(p), n_(n) {}
  bool ok() const { return ok_; }
  size_t left() const { return n_ - i_; }
  size_t pos() const { return i_; }
  const uint8_t* here() const { return p_ + i_; }
  bool need(size_t k) {
    if (!ok_ || n_ - i_ < k) ok_ = false;
    return ok_;
  }
  uint8_t u8() { return need(1) ? p_[i_++] : 0; }
  uint16_t u16() {
    if (!need(2)) return 0;
    const uint16_t v = static_cast<uint16_t>(p_[i_] | (p_[i_ + 1] << 8));
    i_ += 2;
    return v;
  }
  uint32_t u32() {
    if (!need(4)) return 0;
    uint32_t v = 0;
    for (int k = 0; k < 4; ++k) v |= static_cast<uint32_t>(p_[i_ + k]) << (8 * k);
    i_ += 4;
    return v;
  }
  uint64_t u64() {
    if (!need(8)) return 0;
    const uint64_t v = load_u64(p_ + i_);
    i_ += 8;
    return v;
  }
  std::string str() {
    const uint32_t n = u32();
    if (!need(n)) return {};
    std::string s(reinterpret_cast<const char*>(p_ + i_), n);
    i_ += n;
    return s;
  }
  // Skips k bytes, returning where they start (nullptr on overrun).
  const uint8_t* skip(size_t k) {
    if (!need(k)) return nullptr;
    const uint8_t* s = p_ + i_;
    i_ += k;
    return s;
  }
  // Maps as put_string_map() and put_u16_u64_map() lay them out.
  std::map<std::string, std::string> string_map();
  std::map<uint16_t, uint64_t> u16_u64_map();

 private:
  const uint8_t* p_;
  size_t n_;
  size_t i_ = 0;
  bool ok_ = true;
};

// One record framed in a buffer: opcode and body.
struct RecordView {
  Op op{};
  const uint8_t* body = nullptr;
  uint64_t length = 0;  // body length
};

// Frames the record at pos of a buffer of n bytes: false if its prefix or body would run past n.
inline bool frame_record(const uint8_t* p, size_t n, size_t pos, RecordView& r) {
  if (pos > n || n - pos < kRecordPrefix) return false;
  r.op = static_cast<Op>(p[pos]);
  r.length = load_u64(p + pos + 1);
  if (r.length > n - pos - kRecordPrefix) return false;
  r.body = p + pos + kRecordPrefix;
  return true;
}

// ---------------------------------------------------------------- record bodies

// The parts of a chunk record body.
struct ChunkHeader {
  uint64_t start = 0, end = 0, uncompressed_size = 0;
  uint32_t crc = 0;
  std::string compression;
  const uint8_t* records = nullptr;
  uint64_t records_size = 0;
};

// Record bodies appended to b, in the spec's field order (one layout per record, mcap_records.cpp).
void encode_schema(std::vector<uint8_t>& b, const Schema& s);
void encode_channel(std::vector<uint8_t>& b, const Channel& c);
void encode_metadata(std::vector<uint8_t>& b, const Metadata& m);
void encode_statistics(std::vector<uint8_t>& b, const Statistics& s);
void encode_chunk_index(std::vector<uint8_t>& b, const ChunkIndex& ci);
// A chunk's header fields (the compressed records follow them).
void encode_chunk_header(std::vector<uint8_t>& b, const ChunkHeader& h);

// Record bodies read from c, by the same layouts; c.ok() turns false if a body is cut short.
Schema parse_schema(Cursor& c);
Channel parse_channel(Cursor& c);
Metadata parse_metadata(Cursor& c);
Statistics parse_statistics(Cursor& c);
ChunkIndex parse_chunk_index(Cursor& c);
// False if the body is cut short.
bool parse_chunk(Cursor& c, ChunkHeader& h);
// False if the body is shorter than a message header; the data is the rest of the body.
bool parse_message(Cursor& c, MessageView& m);

// The bytes of a whole file; throws Error naming it if it cannot be read.
std::vector<uint8_t> read_file(const std::string& path);

}  // namespace foresight::mcap::detail
