// A run that fails says what happened, where and what to do (issue 25, item 8): a full disk names
// the file it could not write, after the component that failed for it.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <string>

#include "fixtures/shell.h"

namespace {

namespace fs = std::filesystem;

using foresight::fixtures::sh;
using foresight::fixtures::slurp;

const std::string kBin = FORESIGHT_BIN;

TEST(RunReasons, AFullDiskNamesTheFileThatCouldNotBeWritten) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root to mount a small tmpfs";
  const fs::path mnt = fs::temp_directory_path() / ("foresight_full_" + std::to_string(getpid()));
  fs::create_directories(mnt);
  // 64 KiB: the configurations fit, the recording and the results do not.
  if (sh("mount -t tmpfs -o size=64k tmpfs " + mnt.string()) != 0) GTEST_SKIP() << "cannot mount a tmpfs here";
  std::string log;
  const int rc = sh(kBin + " run --scenario thesis --quiet --plant-set 'runtime { duration_s: 2 }' --out " + (mnt / "run").string(), &log);
  const std::string m = slurp(mnt / "run" / "measures.json");
  sh("umount " + mnt.string());
  fs::remove(mnt);
  EXPECT_NE(rc, 0) << log;
  // The recorder fails first (its file), and the run says so, with the reason of the disk.
  EXPECT_NE(log.find("foresight run: recorder exited with code 1 after "), std::string::npos) << log;
  EXPECT_NE(log.find((mnt / "run" / "run.mcap").string() + ": write failed at offset "), std::string::npos) << log;
  EXPECT_NE(log.find("No space left on device"), std::string::npos) << log;
  EXPECT_EQ(log.find("a component failed or the run timed out"), std::string::npos) << log;
  if (!m.empty()) EXPECT_NE(m.find("\"complete\": false"), std::string::npos) << m;
}

}  // namespace
