// Components composed into one process (`run --compose`, a launch file's `process`): in lockstep the
// recorded commands of the three layouts are bit-identical, and a composed run's recording holds
// every topic a run of separate processes holds (every output is still written to DDS).
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "fixtures/shell.h"

namespace {

namespace fs = std::filesystem;

using foresight::fixtures::sh;
using foresight::fixtures::slurp;

const std::string kBin = FORESIGHT_BIN;

// The topics `foresight info` lists for a recording, with their message counts.
std::string topics_of(const fs::path& mcap) {
  std::string log;
  EXPECT_EQ(sh(kBin + " info " + mcap.string(), &log), 0) << log;
  std::set<std::string> lines;
  std::istringstream in(log);
  std::string line;
  while (std::getline(in, line))
    if (line.find("foresight/") != std::string::npos) lines.insert(line.substr(0, line.find_first_of(" \t", line.find("foresight/"))));
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

TEST(Compose, TheThreeLayoutsRecordTheSameCommandsAndEveryTopic) {
  const fs::path root = fs::temp_directory_path() / ("foresight_compose_" + std::to_string(getpid()));
  fs::remove_all(root);
  std::string log;
  int domain = 87;
  for (const char* layout : {"none", "loop", "all"}) {
    ASSERT_EQ(sh(kBin + " run --scenario thesis --controller empi --estimators --quiet --compose " + layout + " --domain " +
                     std::to_string(domain++) + " --out " + (root / layout).string(), &log),
              0)
        << layout << ":\n" << log;
    EXPECT_NE(slurp(root / layout / "measures.json").find("\"complete\": true"), std::string::npos) << layout;
  }
  const std::string none = slurp(root / "none" / "commands.csv");
  ASSERT_GT(none.size(), 8000u * 10);
  EXPECT_EQ(slurp(root / "loop" / "commands.csv"), none) << "--compose loop changed the commands";
  EXPECT_EQ(slurp(root / "all" / "commands.csv"), none) << "--compose all changed the commands";
  // The launch file says which components share a process.
  const std::string launch = slurp(root / "all" / "launch.textproto");
  EXPECT_NE(launch.find("process: \"loop\""), std::string::npos) << launch;
  const std::string topics = topics_of(root / "none" / "run.mcap");
  EXPECT_NE(topics.find("foresight/joint_torque_command"), std::string::npos) << topics;
  EXPECT_EQ(topics_of(root / "loop" / "run.mcap"), topics);
  EXPECT_EQ(topics_of(root / "all" / "run.mcap"), topics);
  if (!HasFailure()) fs::remove_all(root);
}

TEST(Compose, ALaunchFileRefusesWhatCannotBeComposed) {
  const fs::path d = fs::temp_directory_path() / ("foresight_compose_bad_" + std::to_string(getpid()));
  fs::remove_all(d);
  std::string log;
  ASSERT_EQ(sh(kBin + " run --scenario thesis --configs-only --quiet --domain 90 --out " + d.string(), &log), 0) << log;
  // The recorder in the loop's process: refused, naming it.
  std::string text = slurp(d / "launch.textproto");
  const std::string rec = "kind: \"recorder\"";
  ASSERT_NE(text.find(rec), std::string::npos) << text;
  const size_t at = text.find("process: \"\"", text.find(rec));  // the recorder's (the file names every field)
  ASSERT_NE(at, std::string::npos) << text;
  text.replace(at, 11, "process: \"loop\"");
  { std::ofstream(d / "bad.textproto") << text; }
  EXPECT_NE(sh(kBin + " launch " + (d / "bad.textproto").string() + " --dry-run", &log), 0) << log;
  EXPECT_NE(log.find("a recorder cannot be composed"), std::string::npos) << log;
  EXPECT_NE(sh(kBin + " run --compose sideways --configs-only --quiet --out " + (d / "x").string(), &log), 0);
  EXPECT_NE(log.find("--compose must be none, loop or all"), std::string::npos) << log;
  fs::remove_all(d);
}

}  // namespace
