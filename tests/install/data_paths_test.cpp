// Where the program of a build tree finds its data (components/core/data_paths.h): its build tree's
// share/foresight (the generated defaults), then the source tree; a path given as it stands first.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "config.h"
#include "data_paths.h"

namespace {

namespace fs = std::filesystem;
using foresight::data_dirs;
using foresight::find_data_file;

TEST(DataPaths, BuildTreeFindsTheSourceTreesScenarioByNameWithOrWithoutItsExtension) {
  const std::string want = fs::canonical(fs::path(FORESIGHT_SOURCE_DIR) / "planner/scenarios/thesis.textproto").string();
  for (const char* name : {"thesis", "thesis.textproto"}) {
    const std::string got = find_data_file("scenarios", name);
    ASSERT_FALSE(got.empty()) << name << " not found in any of the scenarios folders";
    EXPECT_EQ(fs::canonical(got).string(), want) << name;
  }
}

TEST(DataPaths, BuildTreeFindsItsGeneratedDefaultsBesideItsBinFolder) {
  const auto dirs = data_dirs("configs");
  ASSERT_FALSE(dirs.empty()) << "no configs folder beside " << foresight::self_exe();
  EXPECT_TRUE(fs::equivalent(dirs.front(), fs::path(FORESIGHT_BUILD_DIR) / "share/foresight/configs")) << dirs.front();
  EXPECT_FALSE(find_data_file("configs", "plant").empty());
}

TEST(DataPaths, AGivenPathComesFirstAndAMissingNameIsRefusedWithTheFoldersSearched) {
  const fs::path d = fs::temp_directory_path() / ("foresight_data_paths_" + std::to_string(getpid()));
  fs::create_directories(d);
  const fs::path own = d / "thesis.textproto";
  { std::ofstream(own) << "name: \"mine\"\n"; }
  EXPECT_EQ(find_data_file("scenarios", own.string()), own.string());  // not the shipped one
  EXPECT_EQ(find_data_file("scenarios", (d / "absent.textproto").string()), "");  // an absolute path is never searched
  EXPECT_EQ(find_data_file("scenarios", "no-such-scenario"), "");
  try {
    foresight::require_data_file("scenarios", "no-such-scenario");
    FAIL() << "a missing scenario was accepted";
  } catch (const foresight::ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("no-such-scenario"), std::string::npos) << m;
    EXPECT_NE(m.find("planner/scenarios"), std::string::npos) << "the message does not name the folders searched: " << m;
  }
  fs::remove_all(d);
}

}  // namespace
