// Every command that starts components takes a DDS domain no other run holds (issue 25, item 4):
// `compare` takes a free one per run as `run` does, and refuses forced ones that are busy before it
// starts anything; `launch` refuses a launch file whose domain another run holds.
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "fixtures/shell.h"

namespace {

namespace fs = std::filesystem;

using foresight::fixtures::sh;
using foresight::fixtures::slurp;

const std::string kBin = FORESIGHT_BIN;

fs::path tmpdir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("foresight_domains_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A real-time run on `domain` for up to 60 s in the background, stopped when this ends.
class BackgroundRun {
 public:
  BackgroundRun(uint32_t domain, const fs::path& dir) : dir_(dir) {
    sh(kBin + " run --scenario thesis --quiet --no-record --realtime --no-realtime-settings --domain " + std::to_string(domain) +
       " --plant-set 'runtime { duration_s: 60 }' --out " + dir.string() + " > " + (dir / "log").string() + " 2>&1 & echo $! > " +
       (dir / "pid").string());
    pid_ = std::stoi("0" + slurp(dir / "pid"));
    // Until its components are up (its domain is locked before any starts).
    std::string kids;
    for (int i = 0; i < 100 && kids.find('\n') == std::string::npos; ++i) {
      usleep(100000);
      sh("pgrep -P " + std::to_string(pid_), &kids);
    }
  }
  ~BackgroundRun() {
    if (pid_ > 0) kill(pid_, SIGTERM);
    for (int i = 0; i < 100 && pid_ > 0 && kill(pid_, 0) == 0; ++i) usleep(100000);
  }
  bool up() const { return pid_ > 0 && kill(pid_, 0) == 0; }
  std::string log() const { return slurp(dir_ / "log"); }

 private:
  fs::path dir_;
  int pid_ = 0;
};

TEST(Domains, CompareBesideARunOnItsOldFirstDomainCompletesAndRefusesThatDomainForced) {
  const fs::path bg = tmpdir("bg"), d = tmpdir("compare"), f = tmpdir("forced");
  const BackgroundRun other(40, bg);  // 40: compare's first domain before it took free ones
  ASSERT_TRUE(other.up()) << other.log();
  std::string log;
  // Forced onto the busy domain: refused before anything starts.
  EXPECT_NE(sh(kBin + " compare --controllers stiffness --no-variants --no-plots --quiet --domain 40 --out " + f.string(), &log), 0);
  EXPECT_NE(log.find("DDS domain 40 is in use by another run"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(f / "stiffness")) << "a run started: " << log;
  // Without --domain: a free domain, and the run completes beside the other.
  ASSERT_EQ(sh(kBin + " compare --controllers stiffness --no-variants --no-plots --quiet --out " + d.string(), &log), 0) << log;
  EXPECT_NE(slurp(d / "stiffness" / "measures.json").find("\"complete\": true"), std::string::npos) << log;
  const std::string launch = slurp(d / "stiffness" / "launch.textproto");
  EXPECT_EQ(launch.find("domain_id: 40\n"), std::string::npos) << launch;
  EXPECT_TRUE(other.up()) << "the run beside it ended: " << other.log();
  EXPECT_EQ(other.log().find("writers on this domain"), std::string::npos) << other.log();
}

TEST(Domains, LaunchRefusesADomainAnotherRunHoldsBeforeStartingAnything) {
  const fs::path bg = tmpdir("bg2"), l = tmpdir("launch");
  std::string log;
  ASSERT_EQ(sh(kBin + " run --scenario thesis --quiet --no-record --domain 39 --configs-only --out " + l.string(), &log), 0) << log;
  const BackgroundRun other(39, bg);
  ASSERT_TRUE(other.up()) << other.log();
  EXPECT_NE(sh(kBin + " launch " + (l / "launch.textproto").string(), &log), 0);
  EXPECT_NE(log.find("DDS domain 39"), std::string::npos) << log;
  EXPECT_NE(log.find("in use by another run"), std::string::npos) << log;
  EXPECT_EQ(log.find("launch: starting"), std::string::npos) << "a component started: " << log;
}

}  // namespace
