// The recording tools on a damaged real recording, and the recorder on a closed log pipe (issue
// 14): one flipped byte in the middle chunk of a golden recording loses that chunk only, and info,
// export, measure and recover keep every other chunk and say what was lost; a recorder whose
// stderr pipe has no reader still closes its file with summary and footer on SIGINT.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "fixtures/shell.h"
#include "mcap.h"
#include "recording.h"

namespace fs = std::filesystem;
using namespace foresight;

namespace {

using fixtures::sh;
using fixtures::slurp;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("foresight_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// True once process pid catches SIGINT (its stop handler is installed), read from /proc.
bool catches_sigint(pid_t pid) {
  std::ifstream st("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(st, line))
    if (line.rfind("SigCgt:", 0) == 0) return (std::stoull(line.substr(7), nullptr, 16) >> (SIGINT - 1)) & 1u;
  return false;
}

// Rows of a CSV file after its header.
long csv_rows(const fs::path& p) {
  const std::string t = slurp(p);
  return static_cast<long>(std::count(t.begin(), t.end(), '\n')) - 1;
}

}  // namespace

class DamagedGolden : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    dir_ = temp_dir("damaged_" + GetParam());
    original_ = (fs::path(FORESIGHT_GOLDEN_DIR) / (GetParam() + ".mcap")).string();
    damaged_ = (dir_ / "damaged.mcap").string();
    fs::copy_file(original_, damaged_);
    const mcap::Summary s = mcap::read_summary(original_);
    ASSERT_GE(s.chunk_indexes.size(), 5u);
    chunks_ = s.chunk_indexes.size();
    middle_ = chunks_ / 2;
    chunk_ = s.chunk_indexes[middle_];
    // One byte in the middle of the middle chunk's compressed records.
    std::fstream f(damaged_, std::ios::in | std::ios::out | std::ios::binary);
    const auto at = static_cast<std::streamoff>(chunk_.chunk_start_offset + chunk_.chunk_length / 2);
    f.seekg(at);
    const char c = static_cast<char>(f.get());
    f.seekp(at);
    f.put(static_cast<char>(c ^ 0x10));
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  std::string bin() const { return FORESIGHT_BIN; }

  fs::path dir_;
  std::string original_, damaged_;
  size_t chunks_ = 0, middle_ = 0;
  mcap::ChunkIndex chunk_;
};

TEST_P(DamagedGolden, EveryOtherChunkSurvivesInInfoExportMeasureAndRecover) {
  const mcap::ScanResult whole = mcap::scan(original_);
  const mcap::ScanResult hurt = mcap::scan(damaged_);
  ASSERT_TRUE(whole.intact());
  // The damaged chunk only: every other chunk is read, up to the end of the run.
  EXPECT_EQ(hurt.chunk_count, chunks_ - 1);
  EXPECT_TRUE(hurt.has_footer);
  EXPECT_EQ(hurt.message_end_time, whole.message_end_time);
  ASSERT_EQ(hurt.damage.size(), 1u);
  // What the index says the chunk held is exactly what the scan misses, channel by channel.
  const uint64_t lost = whole.message_count - hurt.message_count;
  EXPECT_GT(lost, 0u);
  EXPECT_EQ(hurt.lost_messages(), lost);

  std::string out;
  // A damaged file: its summary, and a non-zero exit (a script stops at it).
  ASSERT_EQ(sh(bin() + " info --json " + damaged_, &out, false), 1) << out;
  const auto j = nlohmann::json::parse(out);
  EXPECT_FALSE(j["complete"].get<bool>());
  EXPECT_EQ(j["messages"].get<uint64_t>(), hurt.message_count);
  EXPECT_EQ(j["chunks"].get<uint64_t>(), chunks_ - 1);
  ASSERT_EQ(j["damaged"].size(), 1u);
  EXPECT_EQ(j["damaged"][0]["chunks"], nlohmann::json::array({middle_}));
  EXPECT_EQ(j["damaged"][0]["messages"].get<uint64_t>(), lost);
  EXPECT_NEAR(j["damaged"][0]["start_s"].get<double>(), static_cast<double>(chunk_.message_start_time) * 1e-9, 1e-9);
  EXPECT_NEAR(j["damaged"][0]["end_s"].get<double>(), static_cast<double>(chunk_.message_end_time) * 1e-9, 1e-9);
  EXPECT_EQ(j["lost_messages"].get<uint64_t>(), lost);
  ASSERT_EQ(sh(bin() + " info " + damaged_, &out), 1) << out;
  EXPECT_NE(out.find("is damaged"), std::string::npos) << out;
  EXPECT_NE(out.find("foresight recover " + damaged_), std::string::npos) << out;
  EXPECT_NE(out.find("Complete:      NO: damaged"), std::string::npos) << out;
  EXPECT_NE(out.find("Lost:          chunk " + std::to_string(middle_) + " of " + std::to_string(chunks_) + " (" +
                     std::to_string(lost) + " messages"),
            std::string::npos)
      << out;

  // Export: every sample outside the chunk, topic by topic.
  const fs::path csv = dir_ / "csv";
  ASSERT_EQ(sh(bin() + " export " + damaged_ + " --csv " + csv.string(), &out), 0) << out;
  EXPECT_NE(out.find("is not whole"), std::string::npos) << out;
  for (const auto& [id, all] : whole.channel_message_counts) {
    const std::string topic = hurt.channels.at(id).topic;
    const rec::TopicInfo* t = rec::find_topic(topic);
    ASSERT_NE(t, nullptr) << topic;
    const uint64_t n = hurt.channel_message_counts.count(id) ? hurt.channel_message_counts.at(id) : 0;
    EXPECT_EQ(csv_rows(csv / (std::string(t->short_name) + ".csv")), static_cast<long>(n)) << topic;
    EXPECT_GT(n, 0u) << topic;
    EXPECT_LT(n, all) << topic << ": the damaged chunk held some of it";
  }

  // Measure reads what is readable and says the file is not whole.
  ASSERT_EQ(sh(bin() + " measure " + damaged_, &out), 0) << out;
  EXPECT_NE(out.find("is not whole"), std::string::npos) << out;

  // Recover: an indexed file of every other chunk that says what it lost and never claims complete.
  const std::string fixed = (dir_ / "fixed.mcap").string();
  ASSERT_EQ(sh(bin() + " recover " + damaged_ + " --out " + fixed, &out), 0) << out;
  EXPECT_NE(out.find("lost 1 of " + std::to_string(chunks_) + " chunks, " + std::to_string(lost) + " of " +
                     std::to_string(whole.message_count) + " messages"),
            std::string::npos)
      << out;
  EXPECT_EQ(mcap::verify_indexes(fixed), hurt.message_count);
  const rec::Recording r = rec::read_recording(fixed);
  EXPECT_TRUE(r.scan.intact());
  EXPECT_EQ(r.scan.message_count, hurt.message_count);
  EXPECT_EQ(r.scan.channel_message_counts, hurt.channel_message_counts);
  const auto rec = r.metadata(mcap::kRecoveryMetadata);
  ASSERT_FALSE(rec.empty());
  EXPECT_EQ(rec.at("lost_chunks"), "1");
  EXPECT_EQ(rec.at("lost_chunk_numbers"), std::to_string(middle_));
  EXPECT_EQ(rec.at("lost_messages"), std::to_string(lost));
  EXPECT_EQ(rec.at("complete"), "false");
  ASSERT_EQ(sh(bin() + " info --json " + fixed + " 2>/dev/null", &out), 0) << out;
  const auto jf = nlohmann::json::parse(out);
  EXPECT_FALSE(jf["complete"].get<bool>());
  EXPECT_TRUE(jf["has_footer"].get<bool>());
  EXPECT_EQ(jf["recovery"]["lost_messages"], std::to_string(lost));
  ASSERT_EQ(sh(bin() + " info " + fixed, &out), 0) << out;
  EXPECT_NE(out.find("Complete:      NO: recovered from a damaged recording"), std::string::npos) << out;
  EXPECT_NE(out.find("Recovered:     from " + damaged_ + "; chunks lost: 1 (" + std::to_string(middle_) +
                     "); messages lost: " + std::to_string(lost) + ";"),
            std::string::npos)
      << out;
}

std::vector<std::string> goldens() {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(FORESIGHT_GOLDEN_DIR))
    if (e.path().extension() == ".mcap") out.push_back(e.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

INSTANTIATE_TEST_SUITE_P(GoldenRecordings, DamagedGolden, ::testing::ValuesIn(goldens()),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(DamagedGolden);

TEST(RecorderProcess, AClosedLogPipeDoesNotStopTheRecorderFromFinishingItsFile) {
  const fs::path dir = temp_dir("recorder_pipe");
  const std::string domain = std::to_string(180 + getpid() % 40);
  std::ofstream(dir / "recorder.textproto") << "dds { domain_id: " << domain << " }\n";
  const std::string file = (dir / "rec.mcap").string();
  int log[2];
  ASSERT_EQ(pipe(log), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    dup2(log[1], 2);
    const int null = open("/dev/null", O_WRONLY);
    dup2(null, 1);
    close(log[0]);
    close(log[1]);
    const std::string cfg = (dir / "recorder.textproto").string();
    execl(FORESIGHT_BIN, FORESIGHT_BIN, "recorder", "--config", cfg.c_str(), "--out", file.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // Nobody reads the log: the recorder's first line to stderr meets a pipe without a reader.
  close(log[0]);
  close(log[1]);
  // Once its stop handler is in place (it logs right after, before it records), stopped as an
  // operator would.
  int status = 0;
  bool exited = false;
  for (int i = 0; i < 400 && !exited && !catches_sigint(pid); ++i) {
    exited = waitpid(pid, &status, WNOHANG) == pid;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (!exited) {
    kill(pid, SIGINT);
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
  }
  ASSERT_FALSE(WIFSIGNALED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130);
  const rec::Recording r = rec::read_recording(file);
  EXPECT_TRUE(r.scan.intact()) << mcap::describe_loss(r.scan);
  EXPECT_NO_THROW(mcap::verify_indexes(file));
  EXPECT_EQ(r.metadata(rec::kLostMetadata).at("complete"), "false");
  if (!HasFailure()) fs::remove_all(dir);
}
