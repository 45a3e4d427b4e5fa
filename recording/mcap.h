// A hand-written MCAP (https://mcap.dev/spec, major version 0) writer and reader: chunked and
// compressed (zstd, lz4 frame or none) with message indexes, chunk indexes, statistics, metadata
// and the summary section. Chunks close at least every chunk_period_ns of log time and are flushed
// to the kernel as they close, so a killed writer leaves every completed chunk readable; scan()
// reads such a truncated file, skips a damaged chunk to keep every intact one after it, and says
// what was lost; recover() rewrites what is readable as a complete indexed file.
// Pure library: files only, no DDS. Sources: mcap_records (layout, CRC), mcap_compression,
// mcap_writer, mcap_reader (scan, summary, index check), mcap_recover.
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace foresight::mcap {

// A file could not be written or read; what() names the file and the offset at fault.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// MCAP record opcodes (spec, "Records").
enum class Op : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// Chunk compression.
enum class Compression { kNone, kZstd, kLz4 };

// "zstd", "lz4" or "none" (also "" for none); throws Error on any other name.
Compression parse_compression(const std::string& name);
// The MCAP name of a compression ("" for none, as the spec requires).
const char* compression_name(Compression c);

// CRC-32 (ISO-HDLC, the zlib polynomial) of a buffer, continuing from crc (0 to start).
uint32_t crc32(const void* data, size_t size, uint32_t crc = 0);

// A schema record.
struct Schema {
  uint16_t id = 0;
  std::string name;      // e.g. "foresight::msg::JointState"
  std::string encoding;  // e.g. "omgidl"
  std::string data;      // the schema text
};

// A channel record.
struct Channel {
  uint16_t id = 0;
  uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;  // e.g. "cdr"
  std::map<std::string, std::string> metadata;
};

// A metadata record: a name and string pairs.
struct Metadata {
  std::string name;
  std::map<std::string, std::string> entries;
};

// One message as the reader yields it; data is valid only during the callback.
struct MessageView {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time_ns = 0;
  uint64_t publish_time_ns = 0;
  const uint8_t* data = nullptr;
  size_t size = 0;
};

// A chunk index record (summary section).
struct ChunkIndex {
  uint64_t message_start_time = 0, message_end_time = 0;
  uint64_t chunk_start_offset = 0, chunk_length = 0;
  std::map<uint16_t, uint64_t> message_index_offsets;  // channel id -> file offset of its index
  uint64_t message_index_length = 0;
  std::string compression;
  uint64_t compressed_size = 0, uncompressed_size = 0;
};

// The statistics record (summary section).
struct Statistics {
  uint64_t message_count = 0;
  uint16_t schema_count = 0;
  uint32_t channel_count = 0, attachment_count = 0, metadata_count = 0, chunk_count = 0;
  uint64_t message_start_time = 0, message_end_time = 0;
  std::map<uint16_t, uint64_t> channel_message_counts;
};

// How the writer chunks and compresses.
struct WriterOptions {
  Compression compression = Compression::kZstd;
  int zstd_level = 1;                            // zstd compression level
  uint64_t chunk_size_bytes = 4u << 20;          // a chunk closes at this uncompressed size
  uint64_t chunk_period_ns = 250'000'000;        // ... and when a message is this much later than its first, ns
  bool flush_each_chunk = true;                  // hand every closed chunk to the kernel (crash safety)
  std::string profile;                           // header profile ("" : none)
  std::string library = "foresight-mcap";        // header library
};

// Writes one MCAP file. Not copyable; close() (or the destructor) writes the summary and footer.
class Writer {
 public:
  // Creates (truncates) path and writes the magic and header; throws Error if it cannot.
  Writer(const std::string& path, WriterOptions options = {});
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  // Closes the file if still open (errors are swallowed; call close() to see them).
  ~Writer();

  // Adds a schema (written at once to the data section); returns its id (1, 2, ...).
  uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  // Adds a channel on a schema (written at once); returns its id (0, 1, ...).
  uint16_t add_channel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                       const std::map<std::string, std::string>& metadata = {});
  // Appends a message to the open chunk, closing the chunk first when it is full or old.
  void write(uint16_t channel_id, uint32_t sequence, uint64_t log_time_ns, uint64_t publish_time_ns,
             const void* data, size_t size);
  // Writes a metadata record (outside chunks) and indexes it.
  void add_metadata(const std::string& name, const std::map<std::string, std::string>& entries);
  // Closes the open chunk (if any) and flushes it to the kernel.
  void flush();
  // Closes the open chunk, writes DataEnd, the summary, the summary offsets, footer and magic.
  void close();
  // Messages written so far.
  uint64_t message_count() const { return stats_.message_count; }
  // Bytes written to the file so far.
  uint64_t bytes_written() const { return offset_; }

 private:
  void emit(const void* p, size_t n);
  void emit_record(Op op, const std::vector<uint8_t>& body);
  void close_chunk();

  std::FILE* f_ = nullptr;
  std::string path_;
  WriterOptions opt_;
  uint64_t offset_ = 0;
  uint32_t data_crc_ = 0;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<std::pair<std::string, std::pair<uint64_t, uint64_t>>> metadata_index_;  // name, offset, length
  std::vector<ChunkIndex> chunk_indexes_;
  Statistics stats_;
  // The open chunk: its uncompressed records and per-channel (log time, offset) index.
  std::vector<uint8_t> chunk_;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;
  uint64_t chunk_start_ = 0, chunk_end_ = 0;
  bool chunk_open_ = false;
  std::vector<uint8_t> scratch_;  // compression output, reused
  std::vector<uint8_t> body_;     // record body, reused
};

// A stretch of a file that scan() could not use and skipped: a damaged chunk or record. What it
// held is known when the file's summary indexes it (indexed), else only where it lies.
struct Damage {
  uint64_t offset = 0;          // file offset of the first byte skipped
  uint64_t length = 0;          // bytes skipped, up to the next intact record
  std::string reason;           // why the record at offset was refused
  bool indexed = false;         // chunks, messages and the time span come from the summary's indexes
  std::vector<uint64_t> chunks; // numbers (0 = first chunk of the file) of the chunks lost
  uint64_t messages = 0;        // messages lost (indexed only)
  // Log time span lost, ns: the chunks' span if indexed, else between the last message read before
  // the stretch and the first one after it (end 0: none after).
  uint64_t start_time_ns = 0, end_time_ns = 0;
};

// What a scan of a file found.
struct ScanResult {
  std::string profile, library;
  std::map<uint16_t, Schema> schemas;
  std::map<uint16_t, Channel> channels;
  std::vector<Metadata> metadata;
  uint64_t message_count = 0;
  uint64_t chunk_count = 0;   // intact chunks read
  std::map<uint16_t, uint64_t> channel_message_counts;
  uint64_t message_start_time = 0, message_end_time = 0;  // log time, ns (0 if no message)
  bool has_data_end = false;  // DataEnd record seen
  bool data_crc_mismatch = false;  // DataEnd's CRC disagrees though no chunk was skipped: damage outside chunks
  bool has_footer = false;    // footer and trailing magic seen (the file was closed properly)
  bool truncated = false;     // the file ends (or breaks for good) before its footer
  std::string stop_reason;    // why the scan stopped early (empty when it reached the footer)
  uint64_t valid_bytes = 0;   // end offset of the last complete record
  std::vector<Damage> damage; // stretches skipped; the scan went on after each
  bool has_summary = false;   // the summary section was read (its chunk index names lost chunks)
  uint64_t summary_chunks = 0, summary_messages = 0;  // chunks and messages the summary counts

  // Nothing lost: footer reached, no stretch skipped, the data section's CRC holds.
  bool intact() const { return has_footer && damage.empty() && !data_crc_mismatch; }
  // Chunks in the skipped stretches.
  uint64_t lost_chunks() const;
  // Messages in the skipped stretches (those the summary indexes).
  uint64_t lost_messages() const;
};

// One line on what a scan lost ("" if intact): the skipped stretches (chunk numbers, messages, log
// time, reason), a data section CRC mismatch and a truncated tail.
std::string describe_loss(const ScanResult& r);
// One line on one skipped stretch, e.g. "chunk 10 of 34 (1234 messages, log time 2.500-2.750 s):
// chunk CRC mismatch at offset 5678 (4096 bytes skipped)".
std::string describe(const Damage& d, const ScanResult& r);

// Reads every record of a file in order. A damaged record or chunk (bad CRC, does not decompress,
// malformed) is skipped: the scan resumes at the next record the summary's index names, or else at
// the next offset where a whole record checks out (a chunk by its CRC), and notes the stretch in
// damage. A tail that ends before the footer stops the scan (truncated, stop_reason). on_message
// (may be empty) gets each message of every intact chunk and every message outside chunks. Throws
// Error if the file cannot be opened or does not begin with the MCAP magic and header.
ScanResult scan(const std::string& path, const std::function<void(const MessageView&)>& on_message = {});

// The summary of a complete file, read through its footer.
struct Summary {
  Statistics statistics;
  std::vector<ChunkIndex> chunk_indexes;
  std::map<uint16_t, Schema> schemas;
  std::map<uint16_t, Channel> channels;
  std::vector<std::pair<std::string, uint64_t>> metadata_index;  // name, record offset
  std::map<uint8_t, std::pair<uint64_t, uint64_t>> summary_offsets;  // opcode -> start, length
};

// Reads the footer and summary section (checking the summary CRC); throws Error if the file has
// none or it is damaged.
Summary read_summary(const std::string& path);

// Checks every chunk index of a complete file against the chunks and message indexes it points
// to (offsets, lengths, CRCs, message counts); returns the messages indexed. Throws Error on any
// mismatch.
uint64_t verify_indexes(const std::string& path);

// The metadata record recover() adds to a file rewritten from a truncated or damaged one: source,
// lost_chunks, lost_chunk_numbers, lost_messages ("unknown" where the input had no index),
// lost_log_time_s, damaged_stretches, truncated, reason, recovered_messages, complete ("false").
inline constexpr const char* kRecoveryMetadata = "recovery";

// What recover() did.
struct RecoverResult {
  ScanResult input;       // the scan of the damaged file
  uint64_t messages = 0;  // messages written to the new file
};

// What recover() keeps (default: everything readable).
struct RecoverFilter {
  std::function<bool(const Channel&)> keep_channel;  // empty: every channel
  uint64_t until_log_time_ns = UINT64_MAX;           // messages logged after this are dropped
};

// Rewrites the readable part of in_path (every intact chunk) as a complete indexed file at out_path,
// optionally trimmed to some channels and a time span. If the input was truncated or damaged the
// output carries a kRecoveryMetadata record saying what was lost.
RecoverResult recover(const std::string& in_path, const std::string& out_path, WriterOptions options = {},
                      const RecoverFilter& filter = {});

}  // namespace foresight::mcap
