// The MCAP writer: data section (header, schemas, channels, chunks with their message indexes,
// metadata), then DataEnd, the summary section, the summary offsets and the footer.
#include <algorithm>
#include <cerrno>
#include <cstring>

#include "mcap.h"
#include "mcap_compression.h"
#include "mcap_records.h"

namespace foresight::mcap {

using namespace detail;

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
  if (n && std::fwrite(p, 1, n, f_) != n) {
    const int e = errno;
    throw Error(path_ + ": write failed at offset " + std::to_string(offset_) + (e ? std::string(" (") + std::strerror(e) + ")" : "") +
                (e == ENOSPC ? ": the disk is full" : ""));
  }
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
  encode_schema(body_, s);
  emit_record(Op::kSchema, body_);
  schemas_.push_back(std::move(s));
  return schemas_.back().id;
}

uint16_t Writer::add_channel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                             const std::map<std::string, std::string>& metadata) {
  if (schema_id > schemas_.size()) throw Error(path_ + ": channel '" + topic + "' names unknown schema " + std::to_string(schema_id));
  Channel c{static_cast<uint16_t>(channels_.size()), schema_id, topic, message_encoding, metadata};
  body_.clear();
  encode_channel(body_, c);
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
  const uint64_t len = kMessageHeader + size;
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
  if (size) std::memcpy(p + kMessageHeader, data, size);

  if (stats_.message_count == 0 || log_time_ns < stats_.message_start_time) stats_.message_start_time = log_time_ns;
  if (stats_.message_count == 0 || log_time_ns > stats_.message_end_time) stats_.message_end_time = log_time_ns;
  ++stats_.message_count;
  ++stats_.channel_message_counts[channel_id];
}

void Writer::close_chunk() {
  if (!chunk_open_) return;
  ChunkHeader h;
  h.start = chunk_start_;
  h.end = chunk_end_;
  h.uncompressed_size = chunk_.size();
  h.crc = crc32(chunk_.data(), chunk_.size());
  h.compression = compression_name(opt_.compression);
  size_t records_size = 0;
  compress(opt_.compression, opt_.zstd_level, chunk_, scratch_, h.records, records_size, path_);
  h.records_size = records_size;

  ChunkIndex ci;
  ci.message_start_time = chunk_start_;
  ci.message_end_time = chunk_end_;
  ci.chunk_start_offset = offset_;
  ci.compression = h.compression;
  ci.compressed_size = records_size;
  ci.uncompressed_size = chunk_.size();

  body_.clear();
  encode_chunk_header(body_, h);
  uint8_t prefix[kRecordPrefix];
  prefix[0] = static_cast<uint8_t>(Op::kChunk);
  patch_u64(prefix + 1, body_.size() + records_size);
  emit(prefix, sizeof prefix);
  emit(body_.data(), body_.size());
  emit(h.records, records_size);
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
  encode_metadata(body_, Metadata{name, entries});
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
  std::vector<std::pair<Op, std::pair<uint64_t, uint64_t>>> groups;
  auto group = [&](Op op, const auto& items, auto&& encode) {
    if (items.empty()) return;
    const uint64_t start = offset_;
    for (const auto& item : items) {
      body_.clear();
      encode(item);
      emit_record(op, body_);
    }
    groups.push_back({op, {start, offset_ - start}});
  };
  // The running data CRC is reused as the summary CRC from summary_start on.
  data_crc_ = 0;
  group(Op::kSchema, schemas_, [&](const Schema& s) { encode_schema(body_, s); });
  group(Op::kChannel, channels_, [&](const Channel& c) { encode_channel(body_, c); });
  stats_.schema_count = static_cast<uint16_t>(schemas_.size());
  stats_.channel_count = static_cast<uint32_t>(channels_.size());
  group(Op::kStatistics, std::vector<Statistics>{stats_}, [&](const Statistics& s) { encode_statistics(body_, s); });
  group(Op::kMetadataIndex, metadata_index_, [&](const auto& entry) {
    const auto& [name, where] = entry;
    put_u64(body_, where.first);
    put_u64(body_, where.second);
    put_string(body_, name);
  });
  group(Op::kChunkIndex, chunk_indexes_, [&](const ChunkIndex& ci) { encode_chunk_index(body_, ci); });
  const uint64_t summary_offset_start = offset_;
  for (const auto& [op, where] : groups) {
    body_.clear();
    put_u8(body_, static_cast<uint8_t>(op));
    put_u64(body_, where.first);
    put_u64(body_, where.second);
    emit_record(Op::kSummaryOffset, body_);
  }
  // Footer: its CRC field covers everything from summary_start through summary_offset_start.
  uint8_t footer[kRecordPrefix + kFooterBody];
  footer[0] = static_cast<uint8_t>(Op::kFooter);
  patch_u64(footer + 1, kFooterBody);
  patch_u64(footer + 9, summary_start);
  patch_u64(footer + 17, summary_offset_start);
  const uint32_t summary_crc = crc32(footer, 25, data_crc_);
  for (int i = 0; i < 4; ++i) footer[25 + i] = static_cast<uint8_t>(summary_crc >> (8 * i));
  emit(footer, sizeof footer);
  emit(kMagic, sizeof kMagic);
  std::FILE* f = f_;
  f_ = nullptr;
  if (std::fclose(f) != 0) throw Error(path_ + ": close failed");
}

}  // namespace foresight::mcap
