// A run folder is self-contained: copied elsewhere and relaunched from another working folder with
// `foresight launch`, it refuses to leave the earlier results beside new ones, and with --force
// writes every result file anew, the commands bit-identical to the first run's.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <sstream>
#include <string>

#include "fixtures/shell.h"

namespace {

namespace fs = std::filesystem;

using foresight::fixtures::sh;
using foresight::fixtures::slurp;

const std::string kBin = FORESIGHT_BIN;

TEST(Relaunch, ACopiedRunFolderRelaunchedFromElsewhereRewritesEveryResult) {
  const fs::path root = fs::temp_directory_path() / ("foresight_relaunch_" + std::to_string(getpid()));
  fs::remove_all(root);
  fs::create_directories(root / "elsewhere");
  const fs::path first = root / "first", moved = root / "moved";
  std::string log;
  // The README's run (estimators, recorder), lockstep.
  ASSERT_EQ(sh(kBin + " run --scenario thesis --controller empi --quiet --domain 83 --out " + first.string(), &log), 0) << log;
  fs::copy(first, moved, fs::copy_options::recursive);
  const auto copied = fs::last_write_time(moved / "measures.json");

  // From another folder: refused while the earlier results are there, naming them and --force.
  const std::string from = "cd " + (root / "elsewhere").string() + " && " + kBin + " launch ../moved/launch.textproto";
  EXPECT_EQ(sh(from, &log), 2) << log;  // refused: nothing started
  EXPECT_NE(log.find("earlier run's results"), std::string::npos) << log;
  EXPECT_NE(log.find("measures.json"), std::string::npos) << log;
  EXPECT_NE(log.find("--force"), std::string::npos) << log;
  EXPECT_TRUE(fs::exists(moved / "run.mcap")) << "a refused launch removed a result";

  ASSERT_EQ(sh(from + " --force", &log), 0) << log;
  for (const char* f : {"run.mcap", "measures.json", "series.csv", "commands.csv", "run_stats.json"}) {
    ASSERT_TRUE(fs::exists(moved / f)) << f << " was not written anew:\n" << log;
    EXPECT_GT(fs::last_write_time(moved / f), copied) << f << " is the earlier run's";
  }
  EXPECT_FALSE(fs::exists(root / "elsewhere" / "run.mcap")) << "a result went to the working folder";
  // The same loop, the same commands, bit for bit; the series and measures from the recording are
  // the ones the run's monitor computed live (but for the compute times, which are the host's).
  EXPECT_EQ(slurp(moved / "commands.csv"), slurp(first / "commands.csv"));
  auto without_compute_time = [](std::string text, bool json) {
    std::istringstream in(text);
    std::string line, out;
    while (std::getline(in, line)) {
      if (json && line.find("\"step_us_") != std::string::npos) continue;
      if (!json && line.rfind(',') != std::string::npos) line = line.substr(0, line.rfind(','));  // step_us, the last column
      out += line + "\n";
    }
    return out;
  };
  EXPECT_EQ(without_compute_time(slurp(moved / "series.csv"), false), without_compute_time(slurp(first / "series.csv"), false));
  EXPECT_EQ(without_compute_time(slurp(moved / "measures.json"), true), without_compute_time(slurp(first / "measures.json"), true));
  EXPECT_NE(slurp(moved / "measures.json").find("\"complete\": true"), std::string::npos) << slurp(moved / "measures.json");
  if (!HasFailure()) fs::remove_all(root);
}

TEST(Relaunch, ADryRunPrintsTheCommandsWithTheFoldersPathsAndStartsNothing) {
  const fs::path d = fs::temp_directory_path() / ("foresight_dryrun_" + std::to_string(getpid()));
  fs::remove_all(d);
  std::string log;
  ASSERT_EQ(sh(kBin + " run --scenario thesis --configs-only --quiet --domain 84 --out " + d.string(), &log), 0) << log;
  ASSERT_EQ(sh("cd / && " + kBin + " launch " + (d / "launch.textproto").string() + " --dry-run", &log), 0) << log;
  // The recorder's --meta paths are the launch file's folder, made absolute ($(dirname)).
  EXPECT_NE(log.find("launch=" + fs::canonical(d).string() + "/launch.textproto"), std::string::npos) << log;
  EXPECT_EQ(log.find("$(dirname)"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(d / "run.mcap"));
  fs::remove_all(d);
}

}  // namespace
