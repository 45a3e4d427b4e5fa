// The recorder process and the recording tools on a real run: one lockstep thesis run
// (`foresight run`, every component its own process, the recorder among them) is recorded once for
// the suite and checked: nothing lost, the measures from the recording equal the live run's, the
// official TypeScript MCAP reader agrees on schemas, channels and counts, CSV export, gnuplot
// figures, the viewer page in headless Chromium, a truncated copy recovers, a damaged chunk loses
// only itself, and a lockstep replay against a real controller process answers bit for bit what
// was recorded. Registered as one ctest entry so that the run is made once.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>
#include <zlib.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "fixtures/shell.h"
#include "mcap.h"
#include "recording.h"
#include "recording_tools.h"

namespace fs = std::filesystem;
using namespace foresight;

namespace {

// stdout only: some callers parse it.
int sh(const std::string& cmd, std::string* out = nullptr) { return fixtures::sh(cmd, out, false); }
using fixtures::slurp;

bool have_program(const std::string& name) { return sh("command -v " + name + " >/dev/null 2>&1") == 0; }

// Pixels of a PNG that differ from its top-left pixel (8-bit RGB/RGBA, non-interlaced); -1 if it
// cannot be decoded.
long png_non_background_pixels(const std::string& png, int* width = nullptr, int* height = nullptr) {
  if (png.size() < 8 || png.compare(1, 3, "PNG") != 0) return -1;
  size_t pos = 8;
  uint32_t w = 0, h = 0;
  int channels = 0;
  std::string idat;
  auto be32 = [&](size_t at) {
    return static_cast<uint32_t>(static_cast<uint8_t>(png[at])) << 24 | static_cast<uint32_t>(static_cast<uint8_t>(png[at + 1])) << 16 |
           static_cast<uint32_t>(static_cast<uint8_t>(png[at + 2])) << 8 | static_cast<uint8_t>(png[at + 3]);
  };
  while (pos + 8 <= png.size()) {
    const uint32_t len = be32(pos);
    const std::string type = png.substr(pos + 4, 4);
    if (pos + 12 + len > png.size()) return -1;
    if (type == "IHDR") {
      w = be32(pos + 8);
      h = be32(pos + 12);
      const int depth = static_cast<uint8_t>(png[pos + 16]), color = static_cast<uint8_t>(png[pos + 17]);
      if (depth != 8 || (color != 2 && color != 6) || png[pos + 20] != 0) return -1;
      channels = color == 2 ? 3 : 4;
    } else if (type == "IDAT") {
      idat += png.substr(pos + 8, len);
    }
    pos += 12 + len;
  }
  if (!w || !h) return -1;
  const size_t stride = static_cast<size_t>(w) * channels;
  std::vector<uint8_t> raw((stride + 1) * h);
  uLongf raw_len = static_cast<uLongf>(raw.size());
  if (uncompress(raw.data(), &raw_len, reinterpret_cast<const Bytef*>(idat.data()), static_cast<uLong>(idat.size())) != Z_OK)
    return -1;
  std::vector<uint8_t> img(stride * h), prev(stride, 0);
  for (uint32_t y = 0; y < h; ++y) {
    const uint8_t f = raw[y * (stride + 1)];
    const uint8_t* in = &raw[y * (stride + 1) + 1];
    uint8_t* row = &img[y * stride];
    for (size_t x = 0; x < stride; ++x) {
      const int a = x >= static_cast<size_t>(channels) ? row[x - channels] : 0, b = prev[x];
      const int c = x >= static_cast<size_t>(channels) ? prev[x - channels] : 0;
      int v = in[x];
      if (f == 1) v += a;
      else if (f == 2) v += b;
      else if (f == 3) v += (a + b) / 2;
      else if (f == 4) {
        const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
        v += (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
      }
      row[x] = static_cast<uint8_t>(v);
    }
    std::memcpy(prev.data(), row, stride);
  }
  long differ = 0;
  for (size_t i = 0; i < static_cast<size_t>(w) * h; ++i)
    if (std::memcmp(&img[i * channels], &img[0], 3) != 0) ++differ;
  if (width) *width = static_cast<int>(w);
  if (height) *height = static_cast<int>(h);
  return differ;
}

}  // namespace
// One recorded lockstep thesis run, shared by the suite (the run is the expensive part).
class RecordedRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("foresight_recorded_run_" + std::to_string(getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    // A domain of its own, so that tests running beside this one do not meet it.
    const std::string domain = std::to_string(100 + getpid() % 100);
    domain_ = new std::string(domain);
    rc_ = sh(std::string(FORESIGHT_BIN) + " run --scenario thesis --controller stiffness --no-estimators --quiet --domain " + domain +
             " --out " + dir_->string() + " > " + (*dir_ / "run.log").string() + " 2>&1");
  }
  static void TearDownTestSuite() {
    if (!::testing::UnitTest::GetInstance()->current_test_suite()->Failed()) fs::remove_all(*dir_);
    delete dir_;
    delete domain_;
  }
  void SetUp() override {
    ASSERT_EQ(rc_, 0) << "foresight run failed; log:\n" << slurp(*dir_ / "run.log");
    ASSERT_TRUE(fs::exists(mcap())) << "no run.mcap; log:\n" << slurp(*dir_ / "run.log");
  }
  static fs::path dir() { return *dir_; }
  static std::string mcap() { return (*dir_ / "run.mcap").string(); }
  static fs::path* dir_;
  static std::string* domain_;
  static int rc_;
};
fs::path* RecordedRun::dir_ = nullptr;
std::string* RecordedRun::domain_ = nullptr;
int RecordedRun::rc_ = -1;

TEST_F(RecordedRun, EveryStepOfEveryStreamIsRecordedAndNoneIsLost) {
  std::map<std::string, std::pair<uint64_t, uint64_t>> seq_range;  // topic -> count, max seq
  rec::Recording r = rec::read_recording(mcap());
  ASSERT_TRUE(r.scan.has_footer) << r.scan.stop_reason;
  EXPECT_EQ(mcap::verify_indexes(mcap()), r.scan.message_count);
  for (const auto& m : r.messages) {
    auto& [n, mx] = seq_range[r.topic_of(m.channel_id)];
    ++n;
    mx = std::max<uint64_t>(mx, m.sequence);
  }
  // The thesis run: 8 s at 1 kHz, states of steps 0..8000, answered up to step 7999 or 8000 (the
  // plant does not wait for an answer to its final state; the controller may still give one).
  for (const char* t : {"foresight/joint_state", "foresight/raw_wrench", "foresight/plant_truth", "foresight/reference"}) {
    ASSERT_TRUE(seq_range.count(t)) << t;
    EXPECT_EQ(seq_range[t].second, 8000u) << t;
    EXPECT_EQ(seq_range[t].first, 8001u) << t;
  }
  for (const char* t : {"foresight/joint_torque_command", "foresight/controller_status"}) {
    ASSERT_TRUE(seq_range.count(t)) << t;
    EXPECT_GE(seq_range[t].second, 7999u) << t;
    EXPECT_EQ(seq_range[t].first, seq_range[t].second + 1) << t << ": a step is missing";
  }
  EXPECT_GT(seq_range["foresight/health"].first, 3u);
  const auto lost = r.metadata(rec::kLostMetadata);
  ASSERT_TRUE(lost.count("total"));
  EXPECT_EQ(lost.at("total"), "0");
  EXPECT_EQ(lost.at("complete"), "true");
  EXPECT_EQ(lost.at("last_seq"), "8000");
  // The configuration that reproduces the run, and the version.
  const auto cfg = r.metadata(rec::kConfigMetadata);
  for (const char* k : {"launch", "plant", "planner", "controller", "scenario", "recorder"}) EXPECT_TRUE(cfg.count(k)) << k;
  EXPECT_EQ(cfg.at("controller"), slurp(dir() / "controller.textproto"));
  EXPECT_FALSE(r.metadata(rec::kVersionMetadata).at("version").empty());
  // Log time is sim time: step k at k ms.
  for (const auto& m : r.messages) {
    if (r.topic_of(m.channel_id) == "foresight/plant_truth") {
      EXPECT_EQ(m.log_time_ns, m.sequence * 1'000'000ull);
    }
  }
}

TEST_F(RecordedRun, InfoReportsTopicsCountsRatesAndNoLoss) {
  std::string out;
  ASSERT_EQ(sh(std::string(FORESIGHT_BIN) + " info --json " + mcap(), &out), 0);
  const auto j = nlohmann::json::parse(out);
  EXPECT_TRUE(j["complete"].get<bool>());
  EXPECT_EQ(j["lost_samples"].get<uint64_t>(), 0u);
  EXPECT_NEAR(j["duration_s"].get<double>(), 8.0, 1e-9);
  bool saw = false;
  for (const auto& t : j["topics"])
    if (t["topic"] == "foresight/joint_state") {
      saw = true;
      EXPECT_NEAR(t["rate_hz"].get<double>(), 1000.0, 1e-6);
      EXPECT_EQ(t["type"], "foresight::msg::JointState");
      EXPECT_EQ(t["encoding"], "cdr");
    }
  EXPECT_TRUE(saw);
  ASSERT_EQ(sh(std::string(FORESIGHT_BIN) + " info " + mcap(), &out), 0);
  EXPECT_NE(out.find("Complete:      yes"), std::string::npos) << out;
  ASSERT_EQ(sh(std::string(FORESIGHT_BIN) + " info --config-text controller " + mcap(), &out), 0);
  EXPECT_EQ(out, slurp(dir() / "controller.textproto"));
}

TEST_F(RecordedRun, MeasuresFromTheRecordingEqualTheLiveRun) {
  const auto live = nlohmann::json::parse(slurp(dir() / "measures.json"));
  std::string out;
  ASSERT_EQ(sh(std::string(FORESIGHT_BIN) + " measure " + mcap(), &out), 0);
  const auto from_file = nlohmann::json::parse(out);
  // The live monitor waits for the controller's last status, so every key matches exactly.
  for (const char* k : {"free_rms_mm", "impact_peak_n", "impact_slip_mm", "bounces", "hold_force_rms_n",
                        "slide_force_rms_n", "slide_track_rms_mm", "step_us_p50", "step_us_p99",
                        "deadline_misses", "lost_samples"}) {
    ASSERT_TRUE(from_file.contains(k)) << k;
    EXPECT_EQ(from_file[k], live[k]) << k;
  }
  EXPECT_EQ(from_file["lost_samples"], 0);
}

TEST_F(RecordedRun, TheOfficialTypeScriptReaderSeesTheSameSchemasChannelsAndCounts) {
  if (!have_program("node")) GTEST_SKIP() << "node is not installed (Debian: nodejs); the @mcap/core check needs it";
  const std::string js = FORESIGHT_MCAP_JS_DIR;
  // Offline first: a clone that has run `npm ci` once needs nothing from the network.
  if (!fs::exists(fs::path(js) / "node_modules" / "@mcap" / "core")) {
    ASSERT_EQ(sh("cd " + js + " && (npm ci --prefer-offline --no-audit --no-fund >/dev/null 2>&1 || "
                 "npm install --no-audit --no-fund >/dev/null 2>&1)"), 0)
        << "npm ci in " << js << " failed";
  }
  std::string out;
  ASSERT_EQ(sh("node " + js + "/check.js " + mcap(), &out), 0) << out;
  const auto j = nlohmann::json::parse(out);
  const mcap::ScanResult r = mcap::scan(mcap());
  ASSERT_EQ(j["schemas"].size(), r.schemas.size());
  for (const auto& s : j["schemas"]) {
    const auto& mine = r.schemas.at(s["id"].get<uint16_t>());
    EXPECT_EQ(s["name"], mine.name);
    EXPECT_EQ(s["encoding"], "omgidl");
    EXPECT_EQ(s["size"].get<size_t>(), mine.data.size());
  }
  ASSERT_EQ(j["channels"].size(), r.channels.size());
  for (const auto& c : j["channels"]) {
    const auto& mine = r.channels.at(c["id"].get<uint16_t>());
    EXPECT_EQ(c["topic"], mine.topic);
    EXPECT_EQ(c["messageEncoding"], "cdr");
    EXPECT_EQ(c["schemaId"].get<uint16_t>(), mine.schema_id);
    const uint64_t n = r.channel_message_counts.count(mine.id) ? r.channel_message_counts.at(mine.id) : 0;
    EXPECT_EQ(j["counts"].value(mine.topic, 0ull), n) << mine.topic;
    EXPECT_EQ(j["streamCounts"].value(mine.topic, 0ull), n) << mine.topic;
  }
  EXPECT_EQ(j["statistics"]["messageCount"].get<uint64_t>(), r.message_count);
  EXPECT_EQ(j["chunkIndexes"].get<uint64_t>(), r.chunk_count);
  EXPECT_EQ(j["counts"]["foresight/joint_state"], 8001);
}

TEST_F(RecordedRun, ExportWritesOneCsvPerTopicWithAHeaderRow) {
  const fs::path out = dir() / "csv";
  ASSERT_EQ(sh(std::string(FORESIGHT_BIN) + " export " + mcap() + " --csv " + out.string() + " >/dev/null"), 0);
  const std::string truth = slurp(out / "plant_truth.csv");
  const std::string header = truth.substr(0, truth.find('\n'));
  EXPECT_EQ(header.rfind("log_time_ns,robot_id,seq,stamp_ns,q_rad_0,q_rad_1,", 0), 0u) << header;
  EXPECT_NE(header.find("contact_force_n_0"), std::string::npos);
  EXPECT_EQ(std::count(truth.begin(), truth.end(), '\n'), 8002);
  for (const char* f : {"joint_state.csv", "joint_torque_command.csv", "reference.csv", "controller_status.csv",
                        "raw_wrench.csv", "health.csv"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
}

TEST_F(RecordedRun, PlotDrawsTheThesisFiguresWithGnuplot) {
  if (!have_program("gnuplot")) GTEST_SKIP() << "gnuplot is not installed (Debian: gnuplot-nox)";
  const fs::path out = dir() / "plots";
  ASSERT_EQ(sh(std::string(FORESIGHT_BIN) + " plot " + mcap() + " --out " + out.string() + " >/dev/null"), 0);
  for (const char* f : {"tracking_x.png", "tracking_y.png", "force.png", "torques.png", "compute_time.png"}) {
    int w = 0, h = 0;
    const long ink = png_non_background_pixels(slurp(out / f), &w, &h);
    EXPECT_EQ(w, 1000) << f;
    EXPECT_GT(ink, 5000) << f << ": nearly blank";
  }
  EXPECT_TRUE(fs::exists(out / "plots.gp"));
}

TEST_F(RecordedRun, TheViewPageRendersTheArmInHeadlessChromium) {
  const fs::path out = dir() / "view";
  ASSERT_EQ(sh(std::string(FORESIGHT_BIN) + " view " + mcap() + " --out " + out.string() + " >/dev/null"), 0);
  const std::string html = slurp(out / "index.html");
  EXPECT_EQ(html.find("http://"), std::string::npos) << "the page must be self-contained";
  EXPECT_EQ(html.find("https://"), std::string::npos) << "the page must be self-contained";
  std::string chromium;
  for (const char* c : {"chromium", "chromium-browser"})
    if (have_program(c)) chromium = c;
  if (chromium.empty()) GTEST_SKIP() << "chromium is not installed (Debian: chromium)";
  const fs::path shot = out / "shot.png";
  const fs::path profile = out / "chromium-profile";
  // Frame 600 (3 s): the tip at the wall.
  const std::string cmd = "timeout 120 " + chromium +
                          " --headless --no-sandbox --disable-gpu --disable-background-networking"
                          " --disable-component-update --disable-sync --no-first-run --user-data-dir=" +
                          profile.string() + " --window-size=1000,800 --virtual-time-budget=3000 --screenshot=" +
                          shot.string() + " 'file://" + (out / "index.html").string() + "?frame=600' >/dev/null 2>&1";
  ASSERT_EQ(sh(cmd), 0) << cmd;
  int w = 0, h = 0;
  const long ink = png_non_background_pixels(slurp(shot), &w, &h);
  EXPECT_EQ(w, 1000);
  EXPECT_EQ(h, 800);
  EXPECT_GT(ink, 20000) << "the screenshot is nearly blank";
}

TEST_F(RecordedRun, ATruncatedCopyKeepsItsCompletedChunksAndRecovers) {
  const std::string cut = (dir() / "cut.mcap").string();
  const auto size = fs::file_size(mcap());
  fs::copy_file(mcap(), cut, fs::copy_options::overwrite_existing);
  fs::resize_file(cut, size / 2);
  const mcap::ScanResult r = mcap::scan(cut);
  EXPECT_TRUE(r.truncated);
  EXPECT_GT(r.chunk_count, 5u);
  const std::string fixed = (dir() / "cut.recovered.mcap").string();
  std::string out;
  ASSERT_EQ(sh(std::string(FORESIGHT_BIN) + " recover " + cut + " --out " + fixed, &out), 0) << out;
  EXPECT_EQ(mcap::verify_indexes(fixed), r.message_count);
  const rec::Recording rr = rec::read_recording(fixed);
  EXPECT_TRUE(rr.scan.has_footer);
  // The configuration is at the start of the file, so it survives any cut after it.
  EXPECT_TRUE(rr.metadata(rec::kConfigMetadata).count("controller"));
}

TEST_F(RecordedRun, ADamagedChunkLosesOnlyItselfInEveryTool) {
  // Issue 14: one flipped byte in a chunk of the middle of the run used to end every reader there.
  const std::string hurt = (dir() / "hurt.mcap").string();
  fs::copy_file(mcap(), hurt, fs::copy_options::overwrite_existing);
  const mcap::Summary s = mcap::read_summary(mcap());
  ASSERT_GE(s.chunk_indexes.size(), 10u);
  const size_t bad = s.chunk_indexes.size() / 2;
  const auto& ci = s.chunk_indexes[bad];
  {
    std::fstream f(hurt, std::ios::in | std::ios::out | std::ios::binary);
    const auto at = static_cast<std::streamoff>(ci.chunk_start_offset + ci.chunk_length / 2);
    f.seekg(at);
    const char c = static_cast<char>(f.get());
    f.seekp(at);
    f.put(static_cast<char>(c ^ 0x01));
  }
  // What replay, plot, view and measure read: every step of the plant's truth but the chunk's.
  const rec::Recording whole = rec::read_recording(mcap(), {"plant_truth"});
  const rec::Recording r = rec::read_recording(hurt, {"plant_truth"});
  ASSERT_EQ(r.scan.damage.size(), 1u);
  EXPECT_EQ(r.scan.chunk_count, s.chunk_indexes.size() - 1);
  std::set<uint32_t> kept;
  for (const auto& m : r.messages) kept.insert(m.sequence);
  uint64_t missing = 0;
  for (const auto& m : whole.messages) {
    if (kept.count(m.sequence)) continue;
    ++missing;
    EXPECT_GE(m.log_time_ns, ci.message_start_time) << "step " << m.sequence << " was not in the damaged chunk";
    EXPECT_LE(m.log_time_ns, ci.message_end_time) << "step " << m.sequence << " was not in the damaged chunk";
  }
  EXPECT_GT(missing, 0u);
  EXPECT_EQ(r.messages.size() + missing, whole.messages.size());
  EXPECT_EQ(r.messages.back().sequence, 8000u) << "the steps after the damaged chunk are read";
  std::string out;
  ASSERT_EQ(sh(std::string(FORESIGHT_BIN) + " info --json " + hurt + " 2>/dev/null", &out), 1);  // damaged: non-zero
  const auto j = nlohmann::json::parse(out);
  EXPECT_FALSE(j["complete"].get<bool>());
  EXPECT_EQ(j["damaged"][0]["chunks"], nlohmann::json::array({bad}));
  EXPECT_EQ(j["lost_messages"].get<uint64_t>(), s.statistics.message_count - j["messages"].get<uint64_t>());
}

TEST_F(RecordedRun, LockstepReplayAgainstAControllerProcessAnswersBitForBit) {
  // The recorded controller configuration, moved to a domain of its own, drives a fresh controller
  // process; the replay stands in for the plant and the planner and checks every command.
  std::string cfg;
  ASSERT_EQ(sh(std::string(FORESIGHT_BIN) + " info --config-text controller " + mcap(), &cfg), 0);
  const std::string domain = std::to_string(std::stoi(*domain_) + 1);
  ASSERT_NE(cfg.find("domain_id: " + *domain_), std::string::npos) << cfg;
  cfg = std::regex_replace(cfg, std::regex("domain_id: [0-9]+"), "domain_id: " + domain);
  std::ofstream(dir() / "replay_controller.textproto") << cfg;
  std::ofstream(dir() / "replay.textproto") << "dds { domain_id: " << domain << " }\n";
  std::ofstream(dir() / "replay.sh") << "cd '" << dir().string() << "'\n"
                                     << FORESIGHT_BIN << " controller --config replay_controller.textproto > controller.log 2>&1 &\n"
                                     << "pid=$!\n"
                                     << FORESIGHT_BIN << " replay run.mcap --lockstep --check --config replay.textproto > replay.out 2>&1\n"
                                     << "rc=$?\nwait $pid\nexit $rc\n";
  const int rc = sh("timeout 300 bash " + (dir() / "replay.sh").string());
  const std::string out = slurp(dir() / "replay.out");
  ASSERT_EQ(rc, 0) << out << slurp(dir() / "controller.log");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m, std::regex("([0-9]+) steps answered on foresight/joint_torque_command: ([0-9]+) "
                                                   "bit-identical to the recording, 0 differ, 0 not recorded")))
      << out;
  EXPECT_GE(std::stoi(m[1].str()), 8000) << out;
  EXPECT_EQ(m[1].str(), m[2].str()) << out;
}

TEST(RecorderProcess, SigtermClosesTheRecordingProperly) {
  const fs::path dir = fs::temp_directory_path() / ("foresight_recorder_term_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string domain = std::to_string(20 + getpid() % 50);
  std::ofstream(dir / "recorder.textproto") << "dds { domain_id: " << domain << " }\n";
  std::ofstream(dir / "meta.txt") << "a launch file\n";
  // The recorder writes its header and configuration at once; wait for that file, then stop it.
  std::ofstream(dir / "term.sh") << "cd '" << dir.string() << "'\n"
                                 << FORESIGHT_BIN << " recorder --config recorder.textproto --out rec.mcap --meta launch=meta.txt"
                                 << " > recorder.log 2>&1 &\npid=$!\n"
                                 << "for i in $(seq 100); do [ -s rec.mcap ] && break; sleep 0.1; done\n"
                                 << "sleep 0.5; kill -TERM $pid; wait $pid; echo $? > rc\n";
  ASSERT_EQ(sh("timeout 60 bash " + (dir / "term.sh").string()), 0);
  EXPECT_EQ(slurp(dir / "rc"), "130\n") << slurp(dir / "recorder.log");
  const rec::Recording r = rec::read_recording((dir / "rec.mcap").string());
  EXPECT_TRUE(r.scan.has_footer) << r.scan.stop_reason;
  EXPECT_EQ(r.metadata(rec::kConfigMetadata).at("launch"), "a launch file\n");
  EXPECT_EQ(r.metadata(rec::kLostMetadata).at("complete"), "false");
  EXPECT_EQ(r.scan.channels.size(), 10u);
  fs::remove_all(dir);
}
