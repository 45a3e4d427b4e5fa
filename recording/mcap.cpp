#include "mcap.h"

#include <lz4frame.h>
#include <zstd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <limits>
#include <string_view>

namespace foresight::mcap {

namespace {

constexpr uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};
constexpr size_t kRecordPrefix = 9;  // opcode + u64 length

// ---------------------------------------------------------------- CRC-32, slicing by 8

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

// ---------------------------------------------------------------- little-endian encoding

void put_u8(std::vector<uint8_t>& b, uint8_t v) { b.push_back(v); }
void put_u16(std::vector<uint8_t>& b, uint16_t v) {
  b.push_back(static_cast<uint8_t>(v));
  b.push_back(static_cast<uint8_t>(v >> 8));
}
void put_u32(std::vector<uint8_t>& b, uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
}
void put_u64(std::vector<uint8_t>& b, uint64_t v) {
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
}
void put_bytes(std::vector<uint8_t>& b, const void* p, size_t n) {
  const auto* c = static_cast<const uint8_t*>(p);
  b.insert(b.end(), c, c + n);
}
void put_string(std::vector<uint8_t>& b, std::string_view s) {
  put_u32(b, static_cast<uint32_t>(s.size()));
  put_bytes(b, s.data(), s.size());
}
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
// Patches a u64 at position pos of b.
void patch_u64(uint8_t* p, uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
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
    uint16_t v = static_cast<uint16_t>(p_[i_] | (p_[i_ + 1] << 8));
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
    uint64_t v = 0;
    for (int k = 0; k < 8; ++k) v |= static_cast<uint64_t>(p_[i_ + k]) << (8 * k);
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
  // Skips k bytes, returning where they start.
  const uint8_t* skip(size_t k) {
    if (!need(k)) return nullptr;
    const uint8_t* s = p_ + i_;
    i_ += k;
    return s;
  }
  std::map<std::string, std::string> string_map() {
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
  std::map<uint16_t, uint64_t> u16_u64_map() {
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

 private:
  const uint8_t* p_;
  size_t n_;
  size_t i_ = 0;
  bool ok_ = true;
};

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

// Decompresses a chunk's records into out; false (with why) on failure.
bool decompress(const std::string& compression, const uint8_t* src, size_t n, uint64_t uncompressed_size,
                std::vector<uint8_t>& out, std::string& why) {
  out.resize(uncompressed_size);
  if (compression.empty()) {
    if (n != uncompressed_size) {
      why = "uncompressed chunk size mismatch";
      return false;
    }
    if (n) std::memcpy(out.data(), src, n);
    return true;
  }
  if (compression == "zstd") {
    const size_t r = ZSTD_decompress(out.data(), out.size(), src, n);
    if (ZSTD_isError(r) || r != uncompressed_size) {
      why = std::string("zstd: ") + (ZSTD_isError(r) ? ZSTD_getErrorName(r) : "size mismatch");
      return false;
    }
    return true;
  }
  if (compression == "lz4") {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) {
      why = "lz4: no context";
      return false;
    }
    size_t in_pos = 0, out_pos = 0;
    bool good = true;
    while (in_pos < n) {
      size_t src_size = n - in_pos, dst_size = out.size() - out_pos;
      const size_t r = LZ4F_decompress(ctx, out.data() + out_pos, &dst_size, src + in_pos, &src_size, nullptr);
      if (LZ4F_isError(r)) {
        why = std::string("lz4: ") + LZ4F_getErrorName(r);
        good = false;
        break;
      }
      in_pos += src_size;
      out_pos += dst_size;
      if (r == 0) break;
      if (src_size == 0 && dst_size == 0) {
        why = "lz4: no progress";
        good = false;
        break;
      }
    }
    LZ4F_freeDecompressionContext(ctx);
    if (good && out_pos != uncompressed_size) {
      why = "lz4: size mismatch";
      good = false;
    }
    return good;
  }
  why = "unknown compression '" + compression + "'";
  return false;
}

Schema parse_schema(Cursor& c) {
  Schema s;
  s.id = c.u16();
  s.name = c.str();
  s.encoding = c.str();
  const uint32_t n = c.u32();
  const uint8_t* d = c.skip(n);
  if (d) s.data.assign(reinterpret_cast<const char*>(d), n);
  return s;
}

Channel parse_channel(Cursor& c) {
  Channel ch;
  ch.id = c.u16();
  ch.schema_id = c.u16();
  ch.topic = c.str();
  ch.message_encoding = c.str();
  ch.metadata = c.string_map();
  return ch;
}

ChunkIndex parse_chunk_index(Cursor& c) {
  ChunkIndex ci;
  ci.message_start_time = c.u64();
  ci.message_end_time = c.u64();
  ci.chunk_start_offset = c.u64();
  ci.chunk_length = c.u64();
  ci.message_index_offsets = c.u16_u64_map();
  ci.message_index_length = c.u64();
  ci.compression = c.str();
  ci.compressed_size = c.u64();
  ci.uncompressed_size = c.u64();
  return ci;
}

Statistics parse_statistics(Cursor& c) {
  Statistics s;
  s.message_count = c.u64();
  s.schema_count = c.u16();
  s.channel_count = c.u32();
  s.attachment_count = c.u32();
  s.metadata_count = c.u32();
  s.chunk_count = c.u32();
  s.message_start_time = c.u64();
  s.message_end_time = c.u64();
  s.channel_message_counts = c.u16_u64_map();
  return s;
}

// The parts of a chunk record body.
struct ChunkHeader {
  uint64_t start = 0, end = 0, uncompressed_size = 0;
  uint32_t crc = 0;
  std::string compression;
  const uint8_t* records = nullptr;
  uint64_t records_size = 0;
};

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

void note_message(ScanResult& r, const MessageView& m) {
  if (r.message_count == 0 || m.log_time_ns < r.message_start_time) r.message_start_time = m.log_time_ns;
  if (r.message_count == 0 || m.log_time_ns > r.message_end_time) r.message_end_time = m.log_time_ns;
  ++r.message_count;
  ++r.channel_message_counts[m.channel_id];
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

}  // namespace

Compression parse_compression(const std::string& name) {
  if (name == "zstd") return Compression::kZstd;
  if (name == "lz4") return Compression::kLz4;
  if (name == "none" || name.empty()) return Compression::kNone;
  throw Error("compression '" + name + "' is not one of zstd, lz4, none");
}

const char* compression_name(Compression c) {
  switch (c) {
    case Compression::kZstd:
      return "zstd";
    case Compression::kLz4:
      return "lz4";
    case Compression::kNone:
      break;
  }
  return "";
}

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

// ---------------------------------------------------------------- Writer

Writer::Writer(const std::string& path, WriterOptions options) : path_(path), opt_(std::move(options)) {
  f_ = std::fopen(path.c_str(), "wb");
  if (!f_) throw Error(path + ": cannot create: " + std::strerror(errno));
  std::setvbuf(f_, nullptr, _IOFBF, 1 << 20);
  emit(kMagic, sizeof kMagic);
  body_.clear();
  put_string(body_, opt_.profile);
  put_string(body_, opt_.library);
  emit_record(Op::kHeader, body_);
  chunk_.reserve(opt_.chunk_size_bytes + 4096);
}

Writer::~Writer() {
  try {
    close();
  } catch (const std::exception&) {
    if (f_) std::fclose(f_);
    f_ = nullptr;
  }
}

void Writer::emit(const void* p, size_t n) {
  if (!f_) throw Error(path_ + ": write after close");
  if (n && std::fwrite(p, 1, n, f_) != n) throw Error(path_ + ": write failed at offset " + std::to_string(offset_));
  data_crc_ = crc32(p, n, data_crc_);
  offset_ += n;
}

void Writer::emit_record(Op op, const std::vector<uint8_t>& body) {
  uint8_t prefix[kRecordPrefix];
  prefix[0] = static_cast<uint8_t>(op);
  patch_u64(prefix + 1, body.size());
  emit(prefix, sizeof prefix);
  emit(body.data(), body.size());
}

uint16_t Writer::add_schema(const std::string& name, const std::string& encoding, const std::string& data) {
  Schema s{static_cast<uint16_t>(schemas_.size() + 1), name, encoding, data};
  body_.clear();
  put_u16(body_, s.id);
  put_string(body_, s.name);
  put_string(body_, s.encoding);
  put_string(body_, s.data);
  emit_record(Op::kSchema, body_);
  schemas_.push_back(std::move(s));
  return schemas_.back().id;
}

uint16_t Writer::add_channel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                             const std::map<std::string, std::string>& metadata) {
  if (schema_id > schemas_.size()) throw Error(path_ + ": channel '" + topic + "' names unknown schema " + std::to_string(schema_id));
  Channel c{static_cast<uint16_t>(channels_.size()), schema_id, topic, message_encoding, metadata};
  body_.clear();
  put_u16(body_, c.id);
  put_u16(body_, c.schema_id);
  put_string(body_, c.topic);
  put_string(body_, c.message_encoding);
  put_string_map(body_, c.metadata);
  emit_record(Op::kChannel, body_);
  channels_.push_back(std::move(c));
  return channels_.back().id;
}

void Writer::write(uint16_t channel_id, uint32_t sequence, uint64_t log_time_ns, uint64_t publish_time_ns,
                   const void* data, size_t size) {
  if (channel_id >= channels_.size()) throw Error(path_ + ": message on unknown channel " + std::to_string(channel_id));
  if (chunk_open_) {
    const uint64_t first = chunk_start_;
    if (chunk_.size() >= opt_.chunk_size_bytes || (log_time_ns >= first && log_time_ns - first >= opt_.chunk_period_ns))
      close_chunk();
  }
  if (!chunk_open_) {
    chunk_open_ = true;
    chunk_start_ = chunk_end_ = log_time_ns;
  }
  chunk_start_ = std::min(chunk_start_, log_time_ns);
  chunk_end_ = std::max(chunk_end_, log_time_ns);
  chunk_index_[channel_id].emplace_back(log_time_ns, chunk_.size());
  // Message record, written straight into the chunk buffer.
  const uint64_t len = 2 + 4 + 8 + 8 + size;
  const size_t at = chunk_.size();
  chunk_.resize(at + kRecordPrefix + len);
  uint8_t* p = chunk_.data() + at;
  p[0] = static_cast<uint8_t>(Op::kMessage);
  patch_u64(p + 1, len);
  p += kRecordPrefix;
  p[0] = static_cast<uint8_t>(channel_id);
  p[1] = static_cast<uint8_t>(channel_id >> 8);
  for (int i = 0; i < 4; ++i) p[2 + i] = static_cast<uint8_t>(sequence >> (8 * i));
  patch_u64(p + 6, log_time_ns);
  patch_u64(p + 14, publish_time_ns);
  if (size) std::memcpy(p + 22, data, size);

  if (stats_.message_count == 0 || log_time_ns < stats_.message_start_time) stats_.message_start_time = log_time_ns;
  if (stats_.message_count == 0 || log_time_ns > stats_.message_end_time) stats_.message_end_time = log_time_ns;
  ++stats_.message_count;
  ++stats_.channel_message_counts[channel_id];
}

void Writer::close_chunk() {
  if (!chunk_open_) return;
  const uint32_t crc = crc32(chunk_.data(), chunk_.size());
  const uint8_t* records = chunk_.data();
  size_t records_size = chunk_.size();
  switch (opt_.compression) {
    case Compression::kNone:
      break;
    case Compression::kZstd: {
      scratch_.resize(ZSTD_compressBound(chunk_.size()));
      const size_t r = ZSTD_compress(scratch_.data(), scratch_.size(), chunk_.data(), chunk_.size(), opt_.zstd_level);
      if (ZSTD_isError(r)) throw Error(path_ + ": zstd: " + ZSTD_getErrorName(r));
      records = scratch_.data();
      records_size = r;
      break;
    }
    case Compression::kLz4: {
      LZ4F_preferences_t prefs;
      std::memset(&prefs, 0, sizeof prefs);
      prefs.frameInfo.contentSize = chunk_.size();
      scratch_.resize(LZ4F_compressFrameBound(chunk_.size(), &prefs));
      const size_t r = LZ4F_compressFrame(scratch_.data(), scratch_.size(), chunk_.data(), chunk_.size(), &prefs);
      if (LZ4F_isError(r)) throw Error(path_ + ": lz4: " + LZ4F_getErrorName(r));
      records = scratch_.data();
      records_size = r;
      break;
    }
  }
  const std::string comp = compression_name(opt_.compression);
  ChunkIndex ci;
  ci.message_start_time = chunk_start_;
  ci.message_end_time = chunk_end_;
  ci.chunk_start_offset = offset_;
  ci.compression = comp;
  ci.compressed_size = records_size;
  ci.uncompressed_size = chunk_.size();

  body_.clear();
  put_u64(body_, chunk_start_);
  put_u64(body_, chunk_end_);
  put_u64(body_, chunk_.size());
  put_u32(body_, crc);
  put_string(body_, comp);
  put_u64(body_, records_size);
  uint8_t prefix[kRecordPrefix];
  prefix[0] = static_cast<uint8_t>(Op::kChunk);
  patch_u64(prefix + 1, body_.size() + records_size);
  emit(prefix, sizeof prefix);
  emit(body_.data(), body_.size());
  emit(records, records_size);
  ci.chunk_length = offset_ - ci.chunk_start_offset;

  // Message indexes, one per channel that has messages in this chunk (spec: after the chunk).
  const uint64_t index_start = offset_;
  for (const auto& [ch, entries] : chunk_index_) {
    ci.message_index_offsets[ch] = offset_;
    body_.clear();
    put_u16(body_, ch);
    put_u32(body_, static_cast<uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) {
      put_u64(body_, t);
      put_u64(body_, off);
    }
    emit_record(Op::kMessageIndex, body_);
  }
  ci.message_index_length = offset_ - index_start;
  chunk_indexes_.push_back(std::move(ci));
  ++stats_.chunk_count;

  chunk_.clear();
  chunk_index_.clear();
  chunk_open_ = false;
  if (opt_.flush_each_chunk && std::fflush(f_) != 0) throw Error(path_ + ": flush failed");
}

void Writer::add_metadata(const std::string& name, const std::map<std::string, std::string>& entries) {
  body_.clear();
  put_string(body_, name);
  put_string_map(body_, entries);
  const uint64_t at = offset_;
  emit_record(Op::kMetadata, body_);
  metadata_index_.push_back({name, {at, offset_ - at}});
  ++stats_.metadata_count;
  if (opt_.flush_each_chunk && std::fflush(f_) != 0) throw Error(path_ + ": flush failed");
}

void Writer::flush() {
  close_chunk();
  if (f_ && std::fflush(f_) != 0) throw Error(path_ + ": flush failed");
}

void Writer::close() {
  if (!f_) return;
  close_chunk();
  // DataEnd: CRC of every byte before it (magic, header and data records).
  body_.clear();
  put_u32(body_, data_crc_);
  emit_record(Op::kDataEnd, body_);

  // Summary section: one group per record kind, then the summary offsets. The summary CRC covers
  // the summary and summary offset sections and the footer up to its own CRC field.
  const uint64_t summary_start = offset_;
  uint32_t summary_crc = 0;
  std::vector<std::pair<Op, std::pair<uint64_t, uint64_t>>> groups;
  auto group = [&](Op op, auto&& body_of, size_t count) {
    if (count == 0) return;
    const uint64_t start = offset_;
    for (size_t i = 0; i < count; ++i) {
      body_.clear();
      body_of(i);
      emit_record(op, body_);
    }
    groups.push_back({op, {start, offset_ - start}});
  };
  // The running data CRC is reused as the summary CRC from summary_start on.
  data_crc_ = 0;
  group(Op::kSchema, [&](size_t i) {
    const Schema& s = schemas_[i];
    put_u16(body_, s.id);
    put_string(body_, s.name);
    put_string(body_, s.encoding);
    put_string(body_, s.data);
  }, schemas_.size());
  group(Op::kChannel, [&](size_t i) {
    const Channel& c = channels_[i];
    put_u16(body_, c.id);
    put_u16(body_, c.schema_id);
    put_string(body_, c.topic);
    put_string(body_, c.message_encoding);
    put_string_map(body_, c.metadata);
  }, channels_.size());
  stats_.schema_count = static_cast<uint16_t>(schemas_.size());
  stats_.channel_count = static_cast<uint32_t>(channels_.size());
  group(Op::kStatistics, [&](size_t) {
    put_u64(body_, stats_.message_count);
    put_u16(body_, stats_.schema_count);
    put_u32(body_, stats_.channel_count);
    put_u32(body_, stats_.attachment_count);
    put_u32(body_, stats_.metadata_count);
    put_u32(body_, stats_.chunk_count);
    put_u64(body_, stats_.message_start_time);
    put_u64(body_, stats_.message_end_time);
    put_u16_u64_map(body_, stats_.channel_message_counts);
  }, 1);
  group(Op::kMetadataIndex, [&](size_t i) {
    const auto& [name, where] = metadata_index_[i];
    put_u64(body_, where.first);
    put_u64(body_, where.second);
    put_string(body_, name);
  }, metadata_index_.size());
  group(Op::kChunkIndex, [&](size_t i) {
    const ChunkIndex& ci = chunk_indexes_[i];
    put_u64(body_, ci.message_start_time);
    put_u64(body_, ci.message_end_time);
    put_u64(body_, ci.chunk_start_offset);
    put_u64(body_, ci.chunk_length);
    put_u16_u64_map(body_, ci.message_index_offsets);
    put_u64(body_, ci.message_index_length);
    put_string(body_, ci.compression);
    put_u64(body_, ci.compressed_size);
    put_u64(body_, ci.uncompressed_size);
  }, chunk_indexes_.size());
  const uint64_t summary_offset_start = offset_;
  for (const auto& [op, where] : groups) {
    body_.clear();
    put_u8(body_, static_cast<uint8_t>(op));
    put_u64(body_, where.first);
    put_u64(body_, where.second);
    emit_record(Op::kSummaryOffset, body_);
  }
  // Footer: its CRC field covers everything from summary_start through summary_offset_start.
  uint8_t footer[kRecordPrefix + 20];
  footer[0] = static_cast<uint8_t>(Op::kFooter);
  patch_u64(footer + 1, 20);
  patch_u64(footer + 9, summary_start);
  patch_u64(footer + 17, summary_offset_start);
  summary_crc = crc32(footer, 25, data_crc_);
  for (int i = 0; i < 4; ++i) footer[25 + i] = static_cast<uint8_t>(summary_crc >> (8 * i));
  emit(footer, sizeof footer);
  emit(kMagic, sizeof kMagic);
  std::FILE* f = f_;
  f_ = nullptr;
  if (std::fclose(f) != 0) throw Error(path_ + ": close failed");
}

// ---------------------------------------------------------------- Reader

ScanResult scan(const std::string& path, const std::function<void(const MessageView&)>& on_message) {
  const std::vector<uint8_t> file = read_file(path);
  ScanResult r;
  if (file.size() < sizeof kMagic || std::memcmp(file.data(), kMagic, sizeof kMagic) != 0)
    throw Error(path + ": not an MCAP file (bad magic at offset 0)");
  size_t pos = sizeof kMagic;
  bool first = true;
  std::vector<uint8_t> chunk_buf;
  auto stop = [&](const std::string& why) {
    r.truncated = true;
    r.stop_reason = why + " at offset " + std::to_string(pos);
  };
  for (;;) {
    if (file.size() - pos < kRecordPrefix) {
      stop(pos == file.size() ? "file ends before the footer" : "incomplete record header");
      break;
    }
    const auto op = static_cast<Op>(file[pos]);
    uint64_t len = 0;
    for (int i = 0; i < 8; ++i) len |= static_cast<uint64_t>(file[pos + 1 + i]) << (8 * i);
    if (len > file.size() - pos - kRecordPrefix) {
      stop("incomplete record (opcode " + std::to_string(static_cast<int>(op)) + ", " + std::to_string(len) + " bytes)");
      break;
    }
    Cursor c(file.data() + pos + kRecordPrefix, len);
    if (first && op != Op::kHeader) throw Error(path + ": first record is not a header");
    bool good = true;
    switch (op) {
      case Op::kHeader:
        r.profile = c.str();
        r.library = c.str();
        good = c.ok();
        break;
      case Op::kSchema: {
        Schema s = parse_schema(c);
        if ((good = c.ok())) r.schemas[s.id] = std::move(s);
        break;
      }
      case Op::kChannel: {
        Channel ch = parse_channel(c);
        if ((good = c.ok())) r.channels[ch.id] = std::move(ch);
        break;
      }
      case Op::kMessage: {
        MessageView m;
        if ((good = parse_message(c, m))) {
          note_message(r, m);
          if (on_message) on_message(m);
        }
        break;
      }
      case Op::kChunk: {
        ChunkHeader h;
        if (!(good = parse_chunk(c, h))) break;
        std::string why;
        if (!decompress(h.compression, h.records, h.records_size, h.uncompressed_size, chunk_buf, why)) {
          stop("chunk cannot be decompressed (" + why + ")");
          return r;
        }
        if (h.crc != 0 && crc32(chunk_buf.data(), chunk_buf.size()) != h.crc) {
          stop("chunk CRC mismatch");
          return r;
        }
        // Parse the chunk's records first so that a damaged chunk yields nothing.
        std::vector<std::pair<size_t, size_t>> msgs;
        size_t q = 0;
        while (q < chunk_buf.size()) {
          if (chunk_buf.size() - q < kRecordPrefix) {
            good = false;
            break;
          }
          uint64_t l = 0;
          for (int i = 0; i < 8; ++i) l |= static_cast<uint64_t>(chunk_buf[q + 1 + i]) << (8 * i);
          if (l > chunk_buf.size() - q - kRecordPrefix) {
            good = false;
            break;
          }
          Cursor in(chunk_buf.data() + q + kRecordPrefix, l);
          const auto iop = static_cast<Op>(chunk_buf[q]);
          if (iop == Op::kSchema) {
            Schema s = parse_schema(in);
            if (in.ok()) r.schemas[s.id] = std::move(s);
          } else if (iop == Op::kChannel) {
            Channel ch = parse_channel(in);
            if (in.ok()) r.channels[ch.id] = std::move(ch);
          } else if (iop == Op::kMessage) {
            msgs.emplace_back(q + kRecordPrefix, l);
          }
          q += kRecordPrefix + l;
        }
        if (!good) {
          stop("damaged records inside chunk");
          return r;
        }
        ++r.chunk_count;
        for (const auto& [at, l] : msgs) {
          Cursor in(chunk_buf.data() + at, l);
          MessageView m;
          if (!parse_message(in, m)) continue;
          note_message(r, m);
          if (on_message) on_message(m);
        }
        break;
      }
      case Op::kMetadata: {
        Metadata md;
        md.name = c.str();
        md.entries = c.string_map();
        if ((good = c.ok())) r.metadata.push_back(std::move(md));
        break;
      }
      case Op::kDataEnd:
        r.has_data_end = true;
        break;
      case Op::kFooter:
        pos += kRecordPrefix + len;
        r.valid_bytes = pos;
        if (file.size() - pos >= sizeof kMagic && std::memcmp(file.data() + pos, kMagic, sizeof kMagic) == 0) {
          r.has_footer = true;
        } else {
          stop("footer without trailing magic");
        }
        return r;
      default:
        // Message indexes, summary records and unknown opcodes carry nothing a scan needs.
        break;
    }
    if (!good) {
      stop("malformed record (opcode " + std::to_string(static_cast<int>(op)) + ")");
      break;
    }
    first = false;
    pos += kRecordPrefix + len;
    r.valid_bytes = pos;
  }
  return r;
}

Summary read_summary(const std::string& path) {
  const std::vector<uint8_t> file = read_file(path);
  constexpr size_t kFooter = kRecordPrefix + 20;
  if (file.size() < 2 * sizeof kMagic + kFooter ||
      std::memcmp(file.data() + file.size() - sizeof kMagic, kMagic, sizeof kMagic) != 0)
    throw Error(path + ": no trailing magic (the file is truncated; try `foresight recover`)");
  const size_t fpos = file.size() - sizeof kMagic - kFooter;
  if (file[fpos] != static_cast<uint8_t>(Op::kFooter)) throw Error(path + ": no footer at offset " + std::to_string(fpos));
  Cursor fc(file.data() + fpos + kRecordPrefix, 20);
  const uint64_t summary_start = fc.u64();
  const uint64_t summary_offset_start = fc.u64();
  const uint32_t summary_crc = fc.u32();
  if (summary_start == 0) throw Error(path + ": the file has no summary section");
  if (summary_start > fpos || summary_offset_start > fpos || summary_offset_start < summary_start)
    throw Error(path + ": footer offsets out of range");
  if (summary_crc != 0) {
    const uint32_t got = crc32(file.data() + summary_start, fpos + 25 - summary_start);
    if (got != summary_crc) throw Error(path + ": summary CRC mismatch");
  }
  Summary s;
  size_t pos = summary_start;
  while (pos < fpos) {
    if (fpos - pos < kRecordPrefix) throw Error(path + ": summary record header cut at offset " + std::to_string(pos));
    const auto op = static_cast<Op>(file[pos]);
    Cursor lc(file.data() + pos + 1, 8);
    const uint64_t len = lc.u64();
    if (len > fpos - pos - kRecordPrefix) throw Error(path + ": summary record overruns at offset " + std::to_string(pos));
    Cursor c(file.data() + pos + kRecordPrefix, len);
    switch (op) {
      case Op::kSchema: {
        Schema sc = parse_schema(c);
        s.schemas[sc.id] = std::move(sc);
        break;
      }
      case Op::kChannel: {
        Channel ch = parse_channel(c);
        s.channels[ch.id] = std::move(ch);
        break;
      }
      case Op::kStatistics:
        s.statistics = parse_statistics(c);
        break;
      case Op::kChunkIndex:
        s.chunk_indexes.push_back(parse_chunk_index(c));
        break;
      case Op::kMetadataIndex: {
        const uint64_t off = c.u64();
        c.u64();
        s.metadata_index.emplace_back(c.str(), off);
        break;
      }
      case Op::kSummaryOffset: {
        const uint8_t g = c.u8();
        const uint64_t start = c.u64();
        s.summary_offsets[g] = {start, c.u64()};
        break;
      }
      default:
        break;
    }
    if (!c.ok()) throw Error(path + ": malformed summary record at offset " + std::to_string(pos));
    pos += kRecordPrefix + len;
  }
  return s;
}

uint64_t verify_indexes(const std::string& path) {
  const Summary s = read_summary(path);
  const std::vector<uint8_t> file = read_file(path);
  uint64_t total = 0;
  std::vector<uint8_t> buf;
  for (const ChunkIndex& ci : s.chunk_indexes) {
    const std::string where = path + ": chunk at offset " + std::to_string(ci.chunk_start_offset);
    if (ci.chunk_start_offset + ci.chunk_length > file.size() || ci.chunk_length < kRecordPrefix)
      throw Error(where + ": out of the file");
    if (file[ci.chunk_start_offset] != static_cast<uint8_t>(Op::kChunk)) throw Error(where + ": not a chunk record");
    Cursor c(file.data() + ci.chunk_start_offset + kRecordPrefix, ci.chunk_length - kRecordPrefix);
    ChunkHeader h;
    if (!parse_chunk(c, h)) throw Error(where + ": malformed");
    if (h.records_size != ci.compressed_size || h.uncompressed_size != ci.uncompressed_size ||
        h.start != ci.message_start_time || h.end != ci.message_end_time || h.compression != ci.compression)
      throw Error(where + ": does not match its chunk index");
    std::string why;
    if (!decompress(h.compression, h.records, h.records_size, h.uncompressed_size, buf, why)) throw Error(where + ": " + why);
    if (h.crc != 0 && crc32(buf.data(), buf.size()) != h.crc) throw Error(where + ": CRC mismatch");
    uint64_t index_bytes = 0;
    for (const auto& [ch, off] : ci.message_index_offsets) {
      if (off + kRecordPrefix > file.size() || file[off] != static_cast<uint8_t>(Op::kMessageIndex))
        throw Error(where + ": message index of channel " + std::to_string(ch) + " missing");
      Cursor lc(file.data() + off + 1, 8);
      const uint64_t len = lc.u64();
      index_bytes += kRecordPrefix + len;
      Cursor mi(file.data() + off + kRecordPrefix, len);
      if (mi.u16() != ch) throw Error(where + ": message index names another channel");
      const uint32_t n = mi.u32();
      for (uint32_t k = 0; k < n / 16; ++k) {
        const uint64_t t = mi.u64();
        const uint64_t at = mi.u64();
        if (at + kRecordPrefix + 22 > buf.size() || buf[at] != static_cast<uint8_t>(Op::kMessage))
          throw Error(where + ": message index entry points at no message");
        Cursor m(buf.data() + at + kRecordPrefix, buf.size() - at - kRecordPrefix);
        MessageView v;
        parse_message(m, v);
        if (v.channel_id != ch || v.log_time_ns != t) throw Error(where + ": message index entry does not match its message");
        ++total;
      }
      if (!mi.ok()) throw Error(where + ": malformed message index");
    }
    if (index_bytes != ci.message_index_length) throw Error(where + ": message index length mismatch");
  }
  if (total != s.statistics.message_count)
    throw Error(path + ": indexes hold " + std::to_string(total) + " messages, statistics say " +
                std::to_string(s.statistics.message_count));
  return total;
}

RecoverResult recover(const std::string& in_path, const std::string& out_path, WriterOptions options,
                      const RecoverFilter& filter) {
  if (in_path == out_path) throw Error(in_path + ": recover needs a different output file");
  RecoverResult res;
  // Messages are copied in file order; schemas and channels keep their ids (the writer assigns
  // them densely, so gaps are filled with placeholders to preserve ids).
  struct Held {
    uint16_t channel;
    uint32_t seq;
    uint64_t log, pub;
    std::vector<uint8_t> data;
  };
  std::vector<Held> held;
  res.input = scan(in_path, [&](const MessageView& m) {
    held.push_back({m.channel_id, m.sequence, m.log_time_ns, m.publish_time_ns,
                    std::vector<uint8_t>(m.data, m.data + m.size)});
  });
  options.profile = res.input.profile;
  if (!res.input.library.empty()) options.library = res.input.library;
  Writer w(out_path, options);
  uint16_t next_schema = 1;
  for (const auto& [id, s] : res.input.schemas) {
    while (next_schema < id) next_schema = static_cast<uint16_t>(w.add_schema("", "", "") + 1);
    w.add_schema(s.name, s.encoding, s.data);
    next_schema = static_cast<uint16_t>(id + 1);
  }
  uint16_t next_channel = 0;
  for (const auto& [id, c] : res.input.channels) {
    while (next_channel < id) next_channel = static_cast<uint16_t>(w.add_channel(0, "", "") + 1);
    w.add_channel(c.schema_id, c.topic, c.message_encoding, c.metadata);
    next_channel = static_cast<uint16_t>(id + 1);
  }
  for (const Metadata& md : res.input.metadata) w.add_metadata(md.name, md.entries);
  for (const Held& h : held) {
    auto ch = res.input.channels.find(h.channel);
    if (ch == res.input.channels.end() || h.log > filter.until_log_time_ns) continue;
    if (filter.keep_channel && !filter.keep_channel(ch->second)) continue;
    w.write(h.channel, h.seq, h.log, h.pub, h.data.data(), h.data.size());
    ++res.messages;
  }
  w.close();
  return res;
}

}  // namespace foresight::mcap
