// The Debian package: made by CPack from this build tree (cmake/make_deb.cmake), extracted into a
// scratch root, and run from there, from a folder outside any source tree: the thesis scenario
// completes with the scenario file, the configurations and the IDL the package holds.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <string>

#include "fixtures/shell.h"

namespace {

namespace fs = std::filesystem;
using foresight::fixtures::sh;
using foresight::fixtures::slurp;

class Package : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("foresight_package_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "root");
    fs::create_directories(dir_ / "cwd");
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);  // a failed run's folder stays for a look
  }
  fs::path dir_;
};

TEST_F(Package, ExtractedPackageRunsTheThesisScenarioWithoutTheSourceTree) {
  if (sh("command -v dpkg-deb >/dev/null") != 0) GTEST_SKIP() << "dpkg-deb is not installed: no Debian package to test";
  std::string log;
  ASSERT_EQ(sh(std::string(FORESIGHT_CMAKE " -DCPACK=" FORESIGHT_CPACK " -DBUILD_DIR=" FORESIGHT_BUILD_DIR " -DOUT=") +
                   (dir_ / "deb").string() + " -P " FORESIGHT_SOURCE_DIR "/cmake/make_deb.cmake",
               &log),
            0)
      << log;
  std::string deb;
  for (const auto& e : fs::directory_iterator(dir_ / "deb"))
    if (e.path().extension() == ".deb") deb = e.path().string();
  ASSERT_FALSE(deb.empty()) << "cpack made no .deb in " << (dir_ / "deb") << ":\n" << log;
  EXPECT_NE(deb.find("foresight_"), std::string::npos) << deb;

  // Its control fields: the package's name and the runtime libraries the program links.
  std::string control;
  ASSERT_EQ(sh("dpkg-deb -f " + deb + " Package Depends", &control), 0) << control;
  EXPECT_NE(control.find("Package: foresight"), std::string::npos) << control;
  for (const char* lib : {"libddsc", "ipopt", "libprotobuf"})
    EXPECT_NE(control.find(lib), std::string::npos) << "Depends names no " << lib << ":\n" << control;

  const fs::path root = dir_ / "root";
  ASSERT_EQ(sh("dpkg-deb -x " + deb + " " + root.string(), &log), 0) << log;
  const fs::path bin = root / "usr/bin/foresight", share = root / "usr/share/foresight";
  ASSERT_TRUE(fs::exists(bin)) << "the package has no usr/bin/foresight";
  // The licence, as Debian policy asks: a copyright file naming it, and its text.
  const std::string copyright = slurp(root / "usr/share/doc/foresight/copyright");
  EXPECT_NE(copyright.find("License: Apache-2.0"), std::string::npos) << "no copyright file naming the licence";
  EXPECT_TRUE(fs::exists(root / "usr/share/doc/foresight/LICENSE")) << "the package has no LICENSE";
  for (const char* f : {"scenarios/thesis.textproto", "configs/plant.textproto", "configs/controller.textproto",
                        "configs/launch.textproto", "launch/two_hosts.textproto", "launch/supervised_gateway.textproto", "idl/foresight.idl", "idl/config.proto"})
    EXPECT_TRUE(fs::exists(share / f)) << "the package has no usr/share/foresight/" << f;
  // A shipped default configuration passes the shipped program's own check.
  EXPECT_EQ(sh(bin.string() + " config --check " + (share / "configs/plant.textproto").string() + " --kind plant", &log), 0)
      << log;

  // The scenario by file name: found in the package's share/foresight/scenarios, not in this
  // folder (there is nothing in it) nor in the source tree.
  const std::string here = "cd " + (dir_ / "cwd").string() + " && ";
  ASSERT_EQ(sh(here + bin.string() + " run --scenario thesis.textproto --quiet --out run", &log), 0) << log;
  const std::string m = slurp(dir_ / "cwd/run/measures.json");
  EXPECT_NE(m.find("\"complete\": true"), std::string::npos) << m << log;
  EXPECT_TRUE(fs::exists(dir_ / "cwd/run/run.mcap")) << "the installed recorder wrote no recording";
  // The shipped launch files, given by name to the installed program in a run folder, read that
  // folder's configurations (as their headers say), each host's part checked and printed.
  ASSERT_EQ(sh(here + bin.string() + " run --scenario thesis.textproto --configs-only --quiet --out cfg", &log), 0) << log;
  const std::string in_cfg = "cd " + (dir_ / "cwd/cfg").string() + " && ";
  for (const char* h : {"robot", "control"}) {
    EXPECT_EQ(sh(in_cfg + bin.string() + " launch two_hosts.textproto --host " + h + " --dry-run", &log), 0) << h << ": " << log;
    EXPECT_NE(log.find("is a shipped example"), std::string::npos) << log;
  }
  EXPECT_NE(log.find("recorder --config ./recorder.textproto"), std::string::npos) << log;
  ASSERT_EQ(sh(here + bin.string() + " run --plant gateway --realtime --configs-only --quiet --out gw", &log), 0) << log;
  EXPECT_EQ(sh("cd " + (dir_ / "cwd/gw").string() + " && " + bin.string() + " launch supervised_gateway.textproto --dry-run", &log), 0)
      << log;
  EXPECT_NE(log.find("gateway --config ./gateway.textproto"), std::string::npos) << log;
  // An unknown name is refused with the one folder searched: the package's, never the source tree.
  EXPECT_NE(sh(here + bin.string() + " run --scenario no-such-scenario --quiet --out bad", &log), 0);
  EXPECT_NE(log.find((share / "scenarios").lexically_normal().string()), std::string::npos) << log;
  EXPECT_EQ(log.find(FORESIGHT_SOURCE_DIR), std::string::npos) << "the installed program searched the source tree: " << log;
}

}  // namespace
