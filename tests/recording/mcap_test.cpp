// Tests of recording/mcap_*: round trip for every compression, chunks closed by data time, a
// writer killed mid-chunk leaving every completed chunk readable, recovery to an indexed file that
// says what was lost, and a damaged chunk (found by its CRC, its compression or its framing)
// skipped with every chunk after it kept, with and without the summary's index.
#include "mcap.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace foresight::mcap;

namespace {

std::string tmp_path(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("foresight_mcap_test_" + std::to_string(getpid()));
  fs::create_directories(dir);
  return (dir / name).string();
}

// Payload of message i on channel c: deterministic bytes of a length that varies.
std::vector<uint8_t> payload(uint64_t i, uint16_t c) {
  std::vector<uint8_t> p(16 + (i * 7 + c) % 200);
  for (size_t k = 0; k < p.size(); ++k) p[k] = static_cast<uint8_t>(i * 31 + k * 7 + c);
  return p;
}

constexpr uint64_t kMs = 1'000'000;

// Writes n steps at 1 kHz on 3 channels; returns the writer's message count.
void write_steps(Writer& w, uint64_t n) {
  for (uint64_t i = 0; i < n; ++i)
    for (uint16_t c = 0; c < 3; ++c) {
      const auto p = payload(i, c);
      w.write(c, static_cast<uint32_t>(i), i * kMs, i * kMs + 1, p.data(), p.size());
    }
}

void setup(Writer& w) {
  const uint16_t s1 = w.add_schema("pkg::A", "omgidl", "struct A { long x; };");
  const uint16_t s2 = w.add_schema("pkg::B", "omgidl", "struct B { double y; };");
  w.add_channel(s1, "topic/a", "cdr", {{"k", "v"}});
  w.add_channel(s2, "topic/b", "cdr");
  w.add_channel(s1, "topic/c", "cdr");
  w.add_metadata("run", {{"launch", "components { kind: \"plant\" }"}, {"version", "1"}});
}

}  // namespace

TEST(Crc32, MatchesTheStandardCheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(crc32(s, 9), 0xCBF43926u);
  // Continuing a CRC over two parts equals the CRC of the whole.
  EXPECT_EQ(crc32(s + 4, 5, crc32(s, 4)), 0xCBF43926u);
}

class RoundTrip : public ::testing::TestWithParam<Compression> {};

TEST_P(RoundTrip, EveryMessageSchemaChannelAndMetadataComesBack) {
  const std::string path = tmp_path(std::string("rt_") + compression_name(GetParam()) + ".mcap");
  WriterOptions o;
  o.compression = GetParam();
  {
    Writer w(path, o);
    setup(w);
    write_steps(w, 2000);
    w.add_metadata("foresight.lost_samples", {{"topic/a", "0"}});
    w.close();
  }
  uint64_t seen = 0;
  bool bytes_ok = true;
  const ScanResult r = scan(path, [&](const MessageView& m) {
    const auto p = payload(m.sequence, m.channel_id);
    if (m.size != p.size() || !std::equal(p.begin(), p.end(), m.data) || m.log_time_ns != m.sequence * kMs ||
        m.publish_time_ns != m.log_time_ns + 1)
      bytes_ok = false;
    ++seen;
  });
  EXPECT_TRUE(bytes_ok);
  EXPECT_TRUE(r.has_footer);
  EXPECT_TRUE(r.has_data_end);
  EXPECT_FALSE(r.truncated) << r.stop_reason;
  EXPECT_EQ(seen, 6000u);
  EXPECT_EQ(r.message_count, 6000u);
  ASSERT_EQ(r.schemas.size(), 2u);
  EXPECT_EQ(r.schemas.at(2).name, "pkg::B");
  EXPECT_EQ(r.schemas.at(1).data, "struct A { long x; };");
  ASSERT_EQ(r.channels.size(), 3u);
  EXPECT_EQ(r.channels.at(0).metadata.at("k"), "v");
  EXPECT_EQ(r.channels.at(1).topic, "topic/b");
  EXPECT_EQ(r.channels.at(1).schema_id, 2);
  ASSERT_EQ(r.metadata.size(), 2u);
  EXPECT_EQ(r.metadata[0].entries.at("launch"), "components { kind: \"plant\" }");
  EXPECT_EQ(r.message_end_time, 1999 * kMs);

  const Summary s = read_summary(path);
  EXPECT_EQ(s.statistics.message_count, 6000u);
  EXPECT_EQ(s.statistics.channel_count, 3u);
  EXPECT_EQ(s.statistics.schema_count, 2u);
  EXPECT_EQ(s.statistics.metadata_count, 2u);
  EXPECT_EQ(s.statistics.channel_message_counts.at(2), 2000u);
  EXPECT_EQ(s.statistics.chunk_count, s.chunk_indexes.size());
  EXPECT_EQ(s.metadata_index.size(), 2u);
  EXPECT_EQ(s.channels.size(), 3u);
  EXPECT_TRUE(s.summary_offsets.count(static_cast<uint8_t>(Op::kChunkIndex)));
  EXPECT_EQ(verify_indexes(path), 6000u);
}

INSTANTIATE_TEST_SUITE_P(Compressions, RoundTrip,
                         ::testing::Values(Compression::kNone, Compression::kZstd, Compression::kLz4),
                         [](const ::testing::TestParamInfo<Compression>& i) {
                           return std::string(compression_name(i.param)[0] ? compression_name(i.param) : "none");
                         });

TEST(Chunking, ChunksCloseEvery250MsOfDataTime) {
  const std::string path = tmp_path("period.mcap");
  {
    Writer w(path);
    setup(w);
    write_steps(w, 2000);  // 2 s at 1 kHz
  }
  const Summary s = read_summary(path);
  ASSERT_EQ(s.chunk_indexes.size(), 8u);
  for (const auto& ci : s.chunk_indexes) {
    EXPECT_LT(ci.message_end_time - ci.message_start_time, 250 * kMs);
    EXPECT_EQ(ci.compression, "zstd");
    EXPECT_LT(ci.compressed_size, ci.uncompressed_size);
  }
}

TEST(CrashSafety, WriterKilledMidChunkLeavesEveryCompletedChunkReadable) {
  const std::string path = tmp_path("killed.mcap");
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    Writer w(path);
    setup(w);
    write_steps(w, 900);  // chunks [0,250) [250,500) [500,750) closed; [750,900) still open
    kill(getpid(), SIGKILL);
    _exit(0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status));
  ASSERT_EQ(WTERMSIG(status), SIGKILL);

  uint64_t max_seq = 0;
  const ScanResult r = scan(path, [&](const MessageView& m) { max_seq = std::max<uint64_t>(max_seq, m.sequence); });
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.has_footer);
  EXPECT_EQ(r.chunk_count, 3u);
  EXPECT_EQ(r.message_count, 750u * 3);
  EXPECT_EQ(max_seq, 749u);
  EXPECT_EQ(r.metadata.size(), 1u);
  EXPECT_THROW(read_summary(path), Error);

  const std::string out = tmp_path("killed_recovered.mcap");
  const RecoverResult rr = recover(path, out);
  EXPECT_EQ(rr.messages, 750u * 3);
  EXPECT_EQ(verify_indexes(out), 750u * 3);
  const ScanResult r2 = scan(out);
  EXPECT_TRUE(r2.has_footer);
  EXPECT_EQ(r2.channels.size(), 3u);
  EXPECT_EQ(r2.schemas.size(), 2u);
  // The writer's metadata, and the recovery record: the tail after chunk 3 is lost, extent unknown.
  ASSERT_EQ(r2.metadata.size(), 2u);
  EXPECT_EQ(r2.metadata[1].name, kRecoveryMetadata);
  EXPECT_EQ(r2.metadata[1].entries.at("truncated"), "true");
  EXPECT_EQ(r2.metadata[1].entries.at("complete"), "false");
  EXPECT_EQ(r2.metadata[1].entries.at("recovered_messages"), "2250");
}

TEST(CrashSafety, TruncationAnywhereInAChunkKeepsTheChunksBeforeIt) {
  const std::string path = tmp_path("full.mcap");
  {
    Writer w(path);
    setup(w);
    write_steps(w, 2000);
  }
  const Summary s = read_summary(path);
  ASSERT_GE(s.chunk_indexes.size(), 4u);
  std::ifstream in(path, std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::mt19937_64 rng(42);
  for (size_t k = 1; k < s.chunk_indexes.size(); ++k) {
    const auto& ci = s.chunk_indexes[k];
    // Cut somewhere inside chunk k (its header, its data, or its message indexes).
    const uint64_t span = ci.chunk_length + ci.message_index_length - 1;
    const uint64_t cut = ci.chunk_start_offset + 1 + rng() % span;
    const std::string cut_path = tmp_path("cut.mcap");
    std::ofstream(cut_path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(cut));
    const ScanResult r = scan(cut_path);
    EXPECT_TRUE(r.truncated) << "cut at " << cut;
    // A cut inside the message indexes leaves chunk k itself complete.
    const bool chunk_whole = cut >= ci.chunk_start_offset + ci.chunk_length;
    EXPECT_EQ(r.chunk_count, k + (chunk_whole ? 1 : 0)) << "cut at " << cut;
    const std::string out = tmp_path("cut_recovered.mcap");
    const RecoverResult rr = recover(cut_path, out);
    EXPECT_EQ(verify_indexes(out), rr.messages);
    EXPECT_EQ(rr.messages, r.message_count);
  }
}

namespace {

std::vector<char> slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void spit(const std::string& path, const std::vector<char>& bytes, size_t n) {
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(n));
}

// Steps (message sequence numbers) whose messages a scan of path yields, each with its count.
std::map<uint32_t, int> steps_read(const std::string& path, ScanResult* r = nullptr) {
  std::map<uint32_t, int> seen;
  const ScanResult s = scan(path, [&](const MessageView& m) { ++seen[m.sequence]; });
  if (r) *r = s;
  return seen;
}

// Where a byte is flipped in the damaged chunk.
enum class Flip { kRecords, kCompressionName, kLength };

struct DamageCase {
  Compression compression;
  Flip flip;
  bool keep_summary;  // false: the file is also cut before its summary, so no index helps
};

std::string case_name(const ::testing::TestParamInfo<DamageCase>& i) {
  const char* c = compression_name(i.param.compression)[0] ? compression_name(i.param.compression) : "none";
  const char* f = i.param.flip == Flip::kRecords ? "records" : i.param.flip == Flip::kCompressionName ? "header" : "length";
  return std::string(c) + "_" + f + (i.param.keep_summary ? "_indexed" : "_unindexed");
}

}  // namespace

class DamagedChunk : public ::testing::TestWithParam<DamageCase> {};

TEST_P(DamagedChunk, ADamagedMiddleChunkIsSkippedAndEveryOtherChunkKept) {
  const DamageCase& dc = GetParam();
  const std::string path = tmp_path("damage_" + case_name({dc, 0}) + ".mcap");
  WriterOptions o;
  o.compression = dc.compression;
  {
    Writer w(path, o);
    setup(w);
    write_steps(w, 2000);  // 8 chunks of 250 steps
    w.add_metadata("foresight.lost_samples", {{"total", "0"}});
  }
  const Summary s = read_summary(path);
  ASSERT_EQ(s.chunk_indexes.size(), 8u);
  const size_t bad = 4;
  const ChunkIndex& ci = s.chunk_indexes[bad];
  std::vector<char> bytes = slurp(path);
  // The chunk body: start, end, uncompressed size, CRC, compression name, records.
  const size_t body = ci.chunk_start_offset + 9;
  size_t at = 0;
  switch (dc.flip) {
    case Flip::kRecords: at = ci.chunk_start_offset + ci.chunk_length / 2; break;
    case Flip::kCompressionName: at = body + 8 + 8 + 8 + 4; break;  // the name's length
    case Flip::kLength: at = ci.chunk_start_offset + 1 + 5; break;  // a high byte of the record length
  }
  bytes[at] = static_cast<char>(bytes[at] ^ 0x5A);
  // Without its summary: cut right after DataEnd (the footer and index are gone).
  size_t size = bytes.size();
  if (!dc.keep_summary) {
    size = static_cast<size_t>(s.summary_offsets.begin()->second.first);  // the summary's first group
  }
  const std::string damaged = tmp_path("damaged.mcap");
  spit(damaged, bytes, size);

  ScanResult r;
  const auto seen = steps_read(damaged, &r);
  // Every step outside the damaged chunk, on all three channels; none inside it.
  const uint64_t lo = ci.message_start_time / kMs, hi = ci.message_end_time / kMs;
  for (uint32_t k = 0; k < 2000; ++k) {
    const bool lost = k >= lo && k <= hi;
    const auto it = seen.find(k);
    EXPECT_EQ(it == seen.end() ? 0 : it->second, lost ? 0 : 3) << "step " << k;
  }
  EXPECT_EQ(r.chunk_count, 7u);
  EXPECT_EQ(r.message_count, (2000u - 250u) * 3);
  ASSERT_EQ(r.damage.size(), 1u);
  const foresight::mcap::Damage& d = r.damage[0];
  EXPECT_EQ(d.offset, ci.chunk_start_offset);
  ASSERT_EQ(d.chunks.size(), 1u);
  EXPECT_EQ(d.chunks[0], bad);
  EXPECT_EQ(r.metadata.size(), 2u) << "the metadata after the damage is kept";
  EXPECT_EQ(r.has_footer, dc.keep_summary);
  EXPECT_FALSE(r.intact());
  const std::string text = describe_loss(r);
  EXPECT_NE(text.find("chunk 4"), std::string::npos) << text;
  if (dc.keep_summary) {
    EXPECT_TRUE(d.indexed);
    EXPECT_EQ(d.messages, 750u);
    EXPECT_EQ(d.start_time_ns, ci.message_start_time);
    EXPECT_EQ(d.end_time_ns, ci.message_end_time);
    EXPECT_EQ(r.lost_messages(), 750u);
    EXPECT_NE(text.find("chunk 4 of 8 (750 messages, log time 1.000-1.249 s)"), std::string::npos) << text;
  } else {
    EXPECT_FALSE(d.indexed);
    // Between the last step read before the stretch and the first one after it.
    EXPECT_EQ(d.start_time_ns, (lo - 1) * kMs);
    EXPECT_EQ(d.end_time_ns, (hi + 1) * kMs);
  }
  EXPECT_THROW(verify_indexes(damaged), Error);

  // The recovered file holds every other chunk, is indexed, and says what was lost.
  const std::string out = tmp_path("damaged_recovered.mcap");
  const RecoverResult rr = recover(damaged, out);
  EXPECT_EQ(rr.messages, (2000u - 250u) * 3);
  EXPECT_EQ(verify_indexes(out), rr.messages);
  ScanResult r2;
  EXPECT_EQ(steps_read(out, &r2), seen);
  EXPECT_TRUE(r2.intact());
  ASSERT_EQ(r2.metadata.size(), 3u);
  EXPECT_EQ(r2.metadata[2].name, kRecoveryMetadata);
  const auto& e = r2.metadata[2].entries;
  EXPECT_EQ(e.at("complete"), "false");
  EXPECT_EQ(e.at("damaged_stretches"), "1");
  EXPECT_EQ(e.at("lost_chunk_numbers"), "4");
  EXPECT_EQ(e.at("lost_chunks"), dc.keep_summary ? "1" : "unknown");
  EXPECT_EQ(e.at("lost_messages"), dc.keep_summary ? "750" : "unknown");
  EXPECT_EQ(e.at("truncated"), dc.keep_summary ? "false" : "true");
}

INSTANTIATE_TEST_SUITE_P(Flips, DamagedChunk,
                         ::testing::Values(DamageCase{Compression::kNone, Flip::kRecords, true},
                                           DamageCase{Compression::kZstd, Flip::kRecords, true},
                                           DamageCase{Compression::kLz4, Flip::kRecords, true},
                                           DamageCase{Compression::kZstd, Flip::kCompressionName, true},
                                           DamageCase{Compression::kZstd, Flip::kLength, true},
                                           DamageCase{Compression::kNone, Flip::kRecords, false},
                                           DamageCase{Compression::kZstd, Flip::kRecords, false},
                                           DamageCase{Compression::kZstd, Flip::kLength, false}),
                         case_name);

TEST(Damage, TheChunkCrcIsWhatFindsAFlipInUncompressedRecords) {
  const std::string path = tmp_path("corrupt.mcap");
  WriterOptions o;
  o.compression = Compression::kNone;
  {
    Writer w(path, o);
    setup(w);
    write_steps(w, 1000);
  }
  const Summary s = read_summary(path);
  ASSERT_GE(s.chunk_indexes.size(), 3u);
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  const auto& ci = s.chunk_indexes[1];
  f.seekp(static_cast<std::streamoff>(ci.chunk_start_offset + ci.chunk_length - 3));
  f.put('\x55');
  f.close();
  const ScanResult r = scan(path);
  EXPECT_FALSE(r.truncated);
  EXPECT_EQ(r.chunk_count, s.chunk_indexes.size() - 1);
  ASSERT_EQ(r.damage.size(), 1u);
  EXPECT_NE(r.damage[0].reason.find("CRC"), std::string::npos) << r.damage[0].reason;
  EXPECT_THROW(verify_indexes(path), Error);
}

TEST(Damage, AFlipOutsideTheChunksIsFoundByTheDataSectionCrc) {
  const std::string path = tmp_path("metadata_flip.mcap");
  {
    Writer w(path);
    setup(w);
    write_steps(w, 600);
  }
  std::vector<char> bytes = slurp(path);
  const std::string needle = "components { kind";  // inside the "run" metadata record
  const auto at = std::search(bytes.begin(), bytes.end(), needle.begin(), needle.end());
  ASSERT_NE(at, bytes.end());
  *at = 'C';
  spit(path, bytes, bytes.size());
  const ScanResult r = scan(path);
  EXPECT_TRUE(r.has_footer);
  EXPECT_TRUE(r.damage.empty());
  EXPECT_EQ(r.message_count, 600u * 3) << "every chunk is read";
  EXPECT_TRUE(r.data_crc_mismatch);
  EXPECT_FALSE(r.intact());
  EXPECT_NE(describe_loss(r).find("data section CRC mismatch"), std::string::npos) << describe_loss(r);
  // An undamaged file's CRC holds.
  const std::string good = tmp_path("metadata_good.mcap");
  {
    Writer w(good);
    setup(w);
    write_steps(w, 600);
  }
  EXPECT_TRUE(scan(good).intact());
}

TEST(Errors, NotAnMcapFileIsRefusedWithItsName) {
  const std::string path = tmp_path("not.mcap");
  std::ofstream(path) << "hello world, not mcap";
  try {
    scan(path);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
}
