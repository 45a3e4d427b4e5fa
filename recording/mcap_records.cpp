#include "mcap_records.h"

#include <array>
#include <concepts>
#include <type_traits>
#include <cerrno>
#include <fstream>

namespace foresight::mcap {

namespace {

// CRC-32 tables for slicing by 8.
struct CrcTables {
  std::array<std::array<uint32_t, 256>, 8> t{};
  CrcTables() {
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
      t[0][i] = c;
    }
    for (uint32_t i = 0; i < 256; ++i)
      for (size_t s = 1; s < 8; ++s) t[s][i] = (t[s - 1][i] >> 8) ^ t[0][t[s - 1][i] & 0xFFu];
  }
};

const CrcTables& crc_tables() {
  static const CrcTables tables;
  return tables;
}

}  // namespace

uint32_t crc32(const void* data, size_t size, uint32_t crc) {
  const auto& t = crc_tables().t;
  const auto* p = static_cast<const uint8_t*>(data);
  uint32_t c = ~crc;
  while (size >= 8) {
    const uint32_t lo = c ^ (static_cast<uint32_t>(p[0]) | static_cast<uint32_t>(p[1]) << 8 |
                             static_cast<uint32_t>(p[2]) << 16 | static_cast<uint32_t>(p[3]) << 24);
    c = t[7][lo & 0xFF] ^ t[6][(lo >> 8) & 0xFF] ^ t[5][(lo >> 16) & 0xFF] ^ t[4][lo >> 24] ^ t[3][p[4]] ^
        t[2][p[5]] ^ t[1][p[6]] ^ t[0][p[7]];
    p += 8;
    size -= 8;
  }
  while (size--) c = t[0][(c ^ *p++) & 0xFF] ^ (c >> 8);
  return ~c;
}

namespace detail {

void put_string_map(std::vector<uint8_t>& b, const std::map<std::string, std::string>& m) {
  std::vector<uint8_t> inner;
  for (const auto& [k, v] : m) {
    put_string(inner, k);
    put_string(inner, v);
  }
  put_u32(b, static_cast<uint32_t>(inner.size()));
  put_bytes(b, inner.data(), inner.size());
}

void put_u16_u64_map(std::vector<uint8_t>& b, const std::map<uint16_t, uint64_t>& m) {
  put_u32(b, static_cast<uint32_t>(m.size() * 10));
  for (const auto& [k, v] : m) {
    put_u16(b, k);
    put_u64(b, v);
  }
}

std::map<std::string, std::string> Cursor::string_map() {
  std::map<std::string, std::string> m;
  const uint32_t n = u32();
  if (!need(n)) return m;
  Cursor in(p_ + i_, n);
  while (in.ok() && in.left() > 0) {
    std::string k = in.str();
    std::string v = in.str();
    if (in.ok()) m.emplace(std::move(k), std::move(v));
  }
  if (!in.ok()) ok_ = false;
  i_ += n;
  return m;
}

std::map<uint16_t, uint64_t> Cursor::u16_u64_map() {
  std::map<uint16_t, uint64_t> m;
  const uint32_t n = u32();
  if (!need(n) || n % 10 != 0) {
    ok_ = false;
    return m;
  }
  Cursor in(p_ + i_, n);
  while (in.left() > 0) {
    const uint16_t k = in.u16();
    m[k] = in.u64();
  }
  i_ += n;
  return m;
}

namespace {

// Field by field encoding and decoding, so that each record body's layout is written once.
struct Encode {
  std::vector<uint8_t>& b;
  void operator()(uint16_t v) { put_u16(b, v); }
  void operator()(uint32_t v) { put_u32(b, v); }
  void operator()(uint64_t v) { put_u64(b, v); }
  void operator()(const std::string& v) { put_string(b, v); }
  void operator()(const std::map<std::string, std::string>& v) { put_string_map(b, v); }
  void operator()(const std::map<uint16_t, uint64_t>& v) { put_u16_u64_map(b, v); }
};

struct Decode {
  Cursor& c;
  void operator()(uint16_t& v) { v = c.u16(); }
  void operator()(uint32_t& v) { v = c.u32(); }
  void operator()(uint64_t& v) { v = c.u64(); }
  void operator()(std::string& v) { v = c.str(); }
  void operator()(std::map<std::string, std::string>& v) { v = c.string_map(); }
  void operator()(std::map<uint16_t, uint64_t>& v) { v = c.u16_u64_map(); }
};

template <typename R, typename T>
concept Record = std::same_as<std::remove_const_t<R>, T>;

// The body layouts (spec, "Records"), for R = T (decoding) and R = const T (encoding).
template <typename IO, Record<Schema> R>
void layout(IO& io, R& s) {
  io(s.id);
  io(s.name);
  io(s.encoding);
  io(s.data);
}

template <typename IO, Record<Channel> R>
void layout(IO& io, R& c) {
  io(c.id);
  io(c.schema_id);
  io(c.topic);
  io(c.message_encoding);
  io(c.metadata);
}

template <typename IO, Record<Metadata> R>
void layout(IO& io, R& m) {
  io(m.name);
  io(m.entries);
}

template <typename IO, Record<Statistics> R>
void layout(IO& io, R& s) {
  io(s.message_count);
  io(s.schema_count);
  io(s.channel_count);
  io(s.attachment_count);
  io(s.metadata_count);
  io(s.chunk_count);
  io(s.message_start_time);
  io(s.message_end_time);
  io(s.channel_message_counts);
}

template <typename IO, Record<ChunkIndex> R>
void layout(IO& io, R& ci) {
  io(ci.message_start_time);
  io(ci.message_end_time);
  io(ci.chunk_start_offset);
  io(ci.chunk_length);
  io(ci.message_index_offsets);
  io(ci.message_index_length);
  io(ci.compression);
  io(ci.compressed_size);
  io(ci.uncompressed_size);
}

template <typename T>
void encode(std::vector<uint8_t>& b, const T& record) {
  Encode e{b};
  layout(e, record);
}

template <typename T>
T decode(Cursor& c) {
  T record;
  Decode d{c};
  layout(d, record);
  return record;
}

}  // namespace

void encode_schema(std::vector<uint8_t>& b, const Schema& s) { encode(b, s); }
void encode_channel(std::vector<uint8_t>& b, const Channel& c) { encode(b, c); }
void encode_metadata(std::vector<uint8_t>& b, const Metadata& m) { encode(b, m); }
void encode_statistics(std::vector<uint8_t>& b, const Statistics& s) { encode(b, s); }
void encode_chunk_index(std::vector<uint8_t>& b, const ChunkIndex& ci) { encode(b, ci); }

void encode_chunk_header(std::vector<uint8_t>& b, const ChunkHeader& h) {
  put_u64(b, h.start);
  put_u64(b, h.end);
  put_u64(b, h.uncompressed_size);
  put_u32(b, h.crc);
  put_string(b, h.compression);
  put_u64(b, h.records_size);
}

Schema parse_schema(Cursor& c) { return decode<Schema>(c); }
Channel parse_channel(Cursor& c) { return decode<Channel>(c); }
Metadata parse_metadata(Cursor& c) { return decode<Metadata>(c); }
Statistics parse_statistics(Cursor& c) { return decode<Statistics>(c); }
ChunkIndex parse_chunk_index(Cursor& c) { return decode<ChunkIndex>(c); }

bool parse_chunk(Cursor& c, ChunkHeader& h) {
  h.start = c.u64();
  h.end = c.u64();
  h.uncompressed_size = c.u64();
  h.crc = c.u32();
  h.compression = c.str();
  h.records_size = c.u64();
  h.records = c.skip(h.records_size);
  return c.ok() && h.records;
}

bool parse_message(Cursor& c, MessageView& m) {
  m.channel_id = c.u16();
  m.sequence = c.u32();
  m.log_time_ns = c.u64();
  m.publish_time_ns = c.u64();
  if (!c.ok()) return false;
  m.size = c.left();
  m.data = c.skip(m.size);
  return true;
}

std::vector<uint8_t> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open: " + std::strerror(errno));
  in.seekg(0, std::ios::end);
  const auto size = static_cast<size_t>(in.tellg());
  in.seekg(0);
  std::vector<uint8_t> buf(size);
  if (size > 0 && !in.read(reinterpret_cast<char*>(buf.data()), static_cast<std::streamsize>(size)))
    throw Error(path + ": cannot read " + std::to_string(size) + " bytes");
  return buf;
}

}  // namespace detail

}  // namespace foresight::mcap
