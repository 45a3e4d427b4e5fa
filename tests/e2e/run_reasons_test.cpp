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
  if (!m.empty()) {
    EXPECT_NE(m.find("\"complete\": false"), std::string::npos) << m;
  }
}

// An unknown controller kind is refused before anything starts, and the measures it never
// computed are null in measures.json and "–" in compare's table (issue 26, item 8).
TEST(RunReasons, AnUnknownControllerIsRefusedAndItsMeasuresAreNullNotZero) {
  const fs::path d = fs::temp_directory_path() / ("foresight_reasons_foo_" + std::to_string(getpid()));
  fs::remove_all(d);
  std::string log;
  EXPECT_NE(sh(kBin + " run --quiet --no-record --controller foo --out " + (d / "run").string(), &log), 0);
  EXPECT_NE(log.find("--controller foo: no such controller kind (one of "), std::string::npos) << log;
  EXPECT_EQ(log.find("[plant]"), std::string::npos) << "a component started: " << log;
  for (const fs::path& m : {d / "run" / "measures.json", d / "cmp" / "foo" / "measures.json"}) {
    if (m.parent_path().filename() == "foo") {
      EXPECT_NE(sh(kBin + " compare --quiet --controllers foo --no-variants --no-plots --out " + (d / "cmp").string(), &log), 0);
    }
    const std::string j = slurp(m);
    EXPECT_NE(j.find("\"complete\": false"), std::string::npos) << m << ": " << j;
    EXPECT_NE(j.find("no such controller kind"), std::string::npos) << j;
    for (const char* key : {"free_rms_mm", "bounces", "deadline_misses", "lost_samples", "max_force_n", "torque_limit_steps"})
      EXPECT_NE(j.find(std::string("\"") + key + "\": null"), std::string::npos) << key << " in " << j;
    EXPECT_EQ(j.find(": 0"), std::string::npos) << "a number for a measure never computed: " << j;
  }
  EXPECT_NE(slurp(d / "cmp" / "compare.md").find("| foo | failed: --controller foo: no such controller kind"), std::string::npos)
      << slurp(d / "cmp" / "compare.md");
  fs::remove_all(d);
}

}  // namespace
