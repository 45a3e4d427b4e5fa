// The MCAP reader: a scan of every record in file order that skips damage and stops at a truncated
// tail, the summary section read through the footer, and a check of every index against the data.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <optional>
#include <set>

#include "mcap.h"
#include "mcap_compression.h"
#include "mcap_records.h"

namespace foresight::mcap {

using namespace detail;

namespace {

// Reads the footer and summary of a whole file into s; false, with why, if there is none or it is
// damaged.
bool parse_summary(const std::vector<uint8_t>& file, Summary& s, std::string& why) {
  constexpr size_t kFooter = kRecordPrefix + kFooterBody;
  if (file.size() < 2 * sizeof kMagic + kFooter ||
      std::memcmp(file.data() + file.size() - sizeof kMagic, kMagic, sizeof kMagic) != 0) {
    why = "no trailing magic (the file is truncated; try `foresight recover`)";
    return false;
  }
  const size_t fpos = file.size() - sizeof kMagic - kFooter;
  if (file[fpos] != static_cast<uint8_t>(Op::kFooter)) {
    why = "no footer at offset " + std::to_string(fpos);
    return false;
  }
  Cursor fc(file.data() + fpos + kRecordPrefix, kFooterBody);
  const uint64_t summary_start = fc.u64();
  const uint64_t summary_offset_start = fc.u64();
  const uint32_t summary_crc = fc.u32();
  if (summary_start == 0) {
    why = "the file has no summary section";
    return false;
  }
  if (summary_start > fpos || summary_offset_start > fpos || summary_offset_start < summary_start) {
    why = "footer offsets out of range";
    return false;
  }
  if (summary_crc != 0 && crc32(file.data() + summary_start, fpos + 25 - summary_start) != summary_crc) {
    why = "summary CRC mismatch";
    return false;
  }
  size_t pos = summary_start;
  while (pos < fpos) {
    RecordView rec;
    if (!frame_record(file.data(), fpos, pos, rec)) {
      why = (fpos - pos < kRecordPrefix ? "summary record header cut at offset " : "summary record overruns at offset ") +
            std::to_string(pos);
      return false;
    }
    Cursor c(rec.body, rec.length);
    switch (rec.op) {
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
    if (!c.ok()) {
      why = "malformed summary record at offset " + std::to_string(pos);
      return false;
    }
    pos += kRecordPrefix + rec.length;
  }
  return true;
}

// A chunk's records, decompressed and checked: false, with why, if they do not decompress, fail
// their CRC or do not frame to exactly the chunk's size. records gets (opcode, body offset, length).
bool open_chunk(const ChunkHeader& h, std::vector<uint8_t>& buf, std::vector<std::pair<Op, std::pair<size_t, size_t>>>& records,
                std::string& why) {
  std::string cause;
  if (!decompress(h.compression, h.records, h.records_size, h.uncompressed_size, buf, cause)) {
    why = "chunk cannot be decompressed (" + cause + ")";
    return false;
  }
  if (h.crc != 0 && crc32(buf.data(), buf.size()) != h.crc) {
    why = "chunk CRC mismatch";
    return false;
  }
  records.clear();
  size_t q = 0;
  while (q < buf.size()) {
    RecordView rec;
    if (!frame_record(buf.data(), buf.size(), q, rec)) {
      why = "damaged records inside chunk";
      return false;
    }
    records.push_back({rec.op, {q + kRecordPrefix, rec.length}});
    q += kRecordPrefix + rec.length;
  }
  return true;
}

// True if the opcode is one the spec defines.
bool known_op(uint8_t op) { return op >= static_cast<uint8_t>(Op::kHeader) && op <= static_cast<uint8_t>(Op::kDataEnd); }

// Where a scan resumes after damage: the records of a file that check out on their own.
class Resync {
 public:
  Resync(const std::vector<uint8_t>& file, const Summary* summary) : f_(file) {
    if (!summary) return;
    for (const auto& ci : summary->chunk_indexes) {
      known_.insert(ci.chunk_start_offset);
      for (const auto& [ch, off] : ci.message_index_offsets) known_.insert(off);
    }
    for (const auto& [name, off] : summary->metadata_index) known_.insert(off);
  }

  // The first offset after pos (whose record was refused; framed_length is its body length if its
  // prefix was whole) at which the scan can go on, or nothing: the next record the summary names,
  // the record right after the refused one if it checks out, else the next offset that does.
  std::optional<size_t> after(size_t pos, std::optional<uint64_t> framed_length) {
    std::optional<size_t> best;
    for (auto it = known_.upper_bound(pos); it != known_.end(); ++it) {
      RecordView rec;
      if (frame_record(f_.data(), f_.size(), *it, rec) && known_op(f_[*it])) {
        best = *it;
        break;
      }
    }
    if (framed_length) {
      const size_t next = pos + kRecordPrefix + *framed_length;
      if ((!best || next < *best) && sound(next)) best = next;
    }
    if (best) return best;
    for (size_t q = pos + 1; q + kRecordPrefix <= f_.size(); ++q)
      if (sound(q)) return q;
    return std::nullopt;
  }

 private:
  // True if a whole record at q checks out without the summary's word for it: a chunk decompresses
  // to its CRC and frames its records; a metadata, schema, channel or message index record parses
  // to exactly its length and is followed by a record that frames; DataEnd is followed by one; a
  // footer by the trailing magic at the end of the file.
  bool sound(size_t q) {
    RecordView rec;
    if (q >= f_.size() || !frame_record(f_.data(), f_.size(), q, rec)) return false;
    Cursor c(rec.body, rec.length);
    const size_t next = q + kRecordPrefix + rec.length;
    RecordView after;
    const bool followed = frame_record(f_.data(), f_.size(), next, after) && known_op(f_[next]);
    switch (rec.op) {
      case Op::kChunk: {
        ChunkHeader h;
        if (!parse_chunk(c, h) || c.left() != 0 || h.crc == 0) return false;
        if (!h.compression.empty() && h.compression != "zstd" && h.compression != "lz4") return false;
        std::string why;
        return open_chunk(h, buf_, records_, why);
      }
      case Op::kMetadata: {
        const Metadata md = parse_metadata(c);
        if (!c.ok() || c.left() != 0 || md.name.empty()) return false;
        for (const char ch : md.name)
          if (ch < 0x20 || ch > 0x7E) return false;
        return followed;
      }
      case Op::kSchema:
        parse_schema(c);
        return c.ok() && c.left() == 0 && followed;
      case Op::kChannel:
        parse_channel(c);
        return c.ok() && c.left() == 0 && followed;
      case Op::kMessageIndex: {
        c.u16();
        const uint32_t n = c.u32();
        return c.ok() && n % 16 == 0 && c.left() == n && followed;
      }
      case Op::kDataEnd:
        return rec.length == 4 && followed;
      case Op::kFooter:
        return rec.length == kFooterBody && next + sizeof kMagic == f_.size() &&
               std::memcmp(f_.data() + next, kMagic, sizeof kMagic) == 0;
      default:
        return false;
    }
  }

  const std::vector<uint8_t>& f_;
  std::set<size_t> known_;
  std::vector<uint8_t> buf_;
  std::vector<std::pair<Op, std::pair<size_t, size_t>>> records_;
};

void note_message(ScanResult& r, const MessageView& m) {
  if (r.message_count == 0 || m.log_time_ns < r.message_start_time) r.message_start_time = m.log_time_ns;
  if (r.message_count == 0 || m.log_time_ns > r.message_end_time) r.message_end_time = m.log_time_ns;
  ++r.message_count;
  ++r.channel_message_counts[m.channel_id];
}

// Messages the message index record at off lists (0 if it is not one).
uint64_t indexed_messages(const std::vector<uint8_t>& file, uint64_t off) {
  RecordView rec;
  if (off > file.size() || !frame_record(file.data(), file.size(), off, rec) || rec.op != Op::kMessageIndex) return 0;
  Cursor c(rec.body, rec.length);
  c.u16();
  const uint32_t n = c.u32();
  return c.ok() ? n / 16 : 0;
}

// Fills in what the summary's chunk index says each skipped stretch held.
void attribute_damage(const std::vector<uint8_t>& file, const Summary& s, ScanResult& r) {
  std::vector<const ChunkIndex*> order;
  for (const auto& ci : s.chunk_indexes) order.push_back(&ci);
  std::stable_sort(order.begin(), order.end(),
                   [](const ChunkIndex* a, const ChunkIndex* b) { return a->chunk_start_offset < b->chunk_start_offset; });
  for (Damage& d : r.damage) {
    d.indexed = true;
    d.chunks.clear();
    d.messages = 0;
    bool any = false;
    for (size_t i = 0; i < order.size(); ++i) {
      const ChunkIndex& ci = *order[i];
      if (ci.chunk_start_offset < d.offset || ci.chunk_start_offset >= d.offset + d.length) continue;
      d.chunks.push_back(i);
      for (const auto& [ch, off] : ci.message_index_offsets) d.messages += indexed_messages(file, off);
      d.start_time_ns = any ? std::min(d.start_time_ns, ci.message_start_time) : ci.message_start_time;
      d.end_time_ns = any ? std::max(d.end_time_ns, ci.message_end_time) : ci.message_end_time;
      any = true;
    }
  }
}

std::string seconds(uint64_t ns) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", static_cast<double>(ns) * 1e-9);
  return b;
}

}  // namespace

uint64_t ScanResult::lost_chunks() const {
  uint64_t n = 0;
  for (const auto& d : damage) n += d.chunks.size();
  return n;
}

uint64_t ScanResult::lost_messages() const {
  uint64_t n = 0;
  for (const auto& d : damage) n += d.messages;
  return n;
}

std::string describe(const Damage& d, const ScanResult& r) {
  std::string what;
  if (d.chunks.empty()) {
    what = d.indexed ? "no chunk (a record outside chunks)" : "unindexed data";
  } else {
    what = d.chunks.size() == 1 ? "chunk " : "chunks ";
    for (size_t i = 0; i < d.chunks.size(); ++i) what += (i ? "," : "") + std::to_string(d.chunks[i]);
    if (r.has_summary) what += " of " + std::to_string(r.summary_chunks);
  }
  if (d.indexed && !d.chunks.empty()) {
    what += " (" + std::to_string(d.messages) + " messages, log time " + seconds(d.start_time_ns) + "-" +
            seconds(d.end_time_ns) + " s)";
  } else if (!d.indexed) {
    what += " (messages unknown, log time between " + seconds(d.start_time_ns) + " and " +
            (d.end_time_ns ? seconds(d.end_time_ns) + " s)" : "the end)");
  }
  return what + ": " + d.reason + " (" + std::to_string(d.length) + " bytes skipped)";
}

std::string describe_loss(const ScanResult& r) {
  std::string out;
  if (!r.damage.empty()) {
    out = std::to_string(r.damage.size()) + (r.damage.size() == 1 ? " damaged stretch skipped: " : " damaged stretches skipped: ");
    for (size_t i = 0; i < r.damage.size(); ++i) out += (i ? "; " : "") + describe(r.damage[i], r);
  }
  if (r.data_crc_mismatch)
    out += (out.empty() ? "" : "; ") +
           std::string("data section CRC mismatch: a record outside the chunks (metadata, schema, channel or "
                       "message index) is damaged");
  if (!r.has_footer) out += (out.empty() ? "" : "; ") + std::string("truncated: ") + r.stop_reason;
  return out;
}

ScanResult scan(const std::string& path, const std::function<void(const MessageView&)>& on_message) {
  const std::vector<uint8_t> file = read_file(path);
  ScanResult r;
  if (file.size() < sizeof kMagic || std::memcmp(file.data(), kMagic, sizeof kMagic) != 0)
    throw Error(path + ": not an MCAP file (bad magic at offset 0)");
  // The summary, when the file has an intact one, names every chunk: the scan resumes at the next
  // one after damage and knows what the damaged one held.
  Summary summary;
  std::string no_summary;
  r.has_summary = parse_summary(file, summary, no_summary);
  if (r.has_summary) {
    r.summary_chunks = summary.chunk_indexes.size();
    r.summary_messages = summary.statistics.message_count;
  }
  Resync resync(file, r.has_summary ? &summary : nullptr);
  std::set<uint64_t> chunk_offsets;
  for (const auto& ci : summary.chunk_indexes) chunk_offsets.insert(ci.chunk_start_offset);

  size_t pos = sizeof kMagic;
  bool first = true;
  std::vector<uint8_t> chunk_buf;
  std::vector<std::pair<Op, std::pair<size_t, size_t>>> chunk_records;
  size_t pending_end = r.damage.size();  // the first stretch still waiting for the next message's time
  auto message = [&](const MessageView& m) {
    for (; pending_end < r.damage.size(); ++pending_end) r.damage[pending_end].end_time_ns = m.log_time_ns;
    note_message(r, m);
    if (on_message) on_message(m);
  };
  auto stop = [&](const std::string& why) {
    r.truncated = true;
    r.stop_reason = why + " at offset " + std::to_string(pos);
  };
  // Skips the refused record at pos: false (and the scan stops) if nothing after it checks out.
  auto skip = [&](const std::string& why, std::optional<uint64_t> framed_length) {
    const std::optional<size_t> next = first ? std::nullopt : resync.after(pos, framed_length);
    if (!next) {
      stop(why);
      return false;
    }
    Damage d;
    d.offset = pos;
    d.length = *next - pos;
    d.reason = why + " at offset " + std::to_string(pos);
    if (file[pos] == static_cast<uint8_t>(Op::kChunk)) d.chunks.push_back(r.chunk_count + r.lost_chunks());
    d.start_time_ns = r.message_count ? r.message_end_time : 0;
    r.damage.push_back(std::move(d));
    pos = *next;
    return true;
  };
  for (;;) {
    if (file.size() - pos < kRecordPrefix) {
      stop(pos == file.size() ? "file ends before the footer" : "incomplete record header");
      break;
    }
    RecordView rec;
    if (!frame_record(file.data(), file.size(), pos, rec)) {
      const uint64_t len = load_u64(file.data() + pos + 1);
      if (skip("incomplete record (opcode " + std::to_string(file[pos]) + ", " + std::to_string(len) + " bytes)",
               std::nullopt))
        continue;
      break;
    }
    const Op op = rec.op;
    const uint64_t len = rec.length;
    Cursor c(rec.body, len);
    if (first && op != Op::kHeader) throw Error(path + ": first record is not a header");
    bool good = true;
    std::string why;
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
        if ((good = parse_message(c, m))) message(m);
        break;
      }
      case Op::kChunk: {
        ChunkHeader h;
        if (!(good = parse_chunk(c, h))) break;
        // Open the whole chunk first so that a damaged chunk yields nothing.
        if (!open_chunk(h, chunk_buf, chunk_records, why)) {
          good = false;
          break;
        }
        ++r.chunk_count;
        for (const auto& [iop, where] : chunk_records) {
          Cursor in(chunk_buf.data() + where.first, where.second);
          if (iop == Op::kSchema) {
            Schema s = parse_schema(in);
            if (in.ok()) r.schemas[s.id] = std::move(s);
          } else if (iop == Op::kChannel) {
            Channel ch = parse_channel(in);
            if (in.ok()) r.channels[ch.id] = std::move(ch);
          } else if (iop == Op::kMessage) {
            MessageView m;
            if (parse_message(in, m)) message(m);
          }
        }
        break;
      }
      case Op::kMetadata: {
        Metadata md = parse_metadata(c);
        if ((good = c.ok())) r.metadata.push_back(std::move(md));
        break;
      }
      case Op::kDataEnd: {
        r.has_data_end = true;
        // Its CRC covers every byte before it: damage outside the chunks (which have their own)
        // shows here. After a skipped stretch it cannot match, and says nothing new.
        const uint32_t crc = c.u32();
        r.data_crc_mismatch = c.ok() && crc != 0 && r.damage.empty() && crc32(file.data(), pos) != crc;
        break;
      }
      case Op::kFooter:
        pos += kRecordPrefix + len;
        r.valid_bytes = pos;
        if (file.size() - pos >= sizeof kMagic && std::memcmp(file.data() + pos, kMagic, sizeof kMagic) == 0) {
          r.has_footer = true;
        } else {
          stop("footer without trailing magic");
        }
        break;
      default:
        // Message indexes, summary records and unknown opcodes carry nothing a scan needs, unless
        // the index says a chunk starts here: then its opcode is what was damaged.
        if (chunk_offsets.count(pos)) {
          good = false;
          why = "the record where the index has a chunk is not one (opcode " + std::to_string(file[pos]) + ")";
        }
        break;
    }
    if (op == Op::kFooter) break;
    if (!good) {
      if (why.empty()) why = "malformed record (opcode " + std::to_string(static_cast<int>(op)) + ")";
      if (skip(why, len)) continue;
      break;
    }
    first = false;
    pos += kRecordPrefix + len;
    r.valid_bytes = pos;
  }
  if (r.has_summary) {
    attribute_damage(file, summary, r);
    // Schemas and channels announced only in a damaged stretch are still named by the summary.
    for (const auto& [id, s] : summary.schemas) r.schemas.emplace(id, s);
    for (const auto& [id, ch] : summary.channels) r.channels.emplace(id, ch);
  }
  return r;
}

Summary read_summary(const std::string& path) {
  const std::vector<uint8_t> file = read_file(path);
  Summary s;
  std::string why;
  if (!parse_summary(file, s, why)) throw Error(path + ": " + why);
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
    if (load_u64(file.data() + ci.chunk_start_offset + 1) != ci.chunk_length - kRecordPrefix)
      throw Error(where + ": record length does not match its chunk index");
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
      RecordView rec;
      if (!frame_record(file.data(), file.size(), off, rec) || rec.op != Op::kMessageIndex)
        throw Error(where + ": message index of channel " + std::to_string(ch) + " missing");
      index_bytes += kRecordPrefix + rec.length;
      Cursor mi(rec.body, rec.length);
      if (mi.u16() != ch) throw Error(where + ": message index names another channel");
      const uint32_t n = mi.u32();
      for (uint32_t k = 0; k < n / 16; ++k) {
        const uint64_t t = mi.u64();
        const uint64_t at = mi.u64();
        if (at + kRecordPrefix + kMessageHeader > buf.size() || buf[at] != static_cast<uint8_t>(Op::kMessage))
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

}  // namespace foresight::mcap
