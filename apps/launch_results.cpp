#include "launch_results.h"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "cli.h"
#include "config.h"
#include "gateway/gateway_config.h"
#include "launch_config.h"
#include "launcher.h"
#include "plant/plant_config.h"
#include "recorder_config.h"
#include "recording.h"
#include "recording_tools.h"
#include "run_report.h"
#include "series.h"

namespace foresight {

namespace fs = std::filesystem;

namespace {

// One arm of a launch: its robot id, its folder and its step count, from its plant's (or gateway's)
// configuration.
struct LaunchArm {
  uint32_t robot_id;
  fs::path dir;
  uint64_t steps;
};

std::vector<LaunchArm> launch_arms(const config::LaunchFile& l, const fs::path& launch_dir) {
  std::vector<LaunchArm> arms;
  for (const auto& c : l.component()) {
    if (!is_plant_kind(c.kind())) continue;
    const std::string path = resolve_path(launch_dir.string(), c.config());
    const config::RuntimeConfig rt =
        c.kind() == "plant" ? load_config(path, default_plant()).runtime() : load_config(path, default_gateway()).runtime();
    const uint64_t steps = static_cast<uint64_t>(std::llround(rt.duration_s() / rt.control_period_s()));
    arms.push_back({rt.robot_id(), fs::path(path).parent_path(), steps});
  }
  std::sort(arms.begin(), arms.end(), [](const LaunchArm& a, const LaunchArm& b) { return a.robot_id < b.robot_id; });
  return arms;
}

// The recorder's output file: its --out argument, else its configuration's out_file (relative to
// the configuration's folder); empty without a recorder.
fs::path recording_of(const config::LaunchFile& l, const fs::path& launch_dir) {
  for (const auto& c : l.component()) {
    if (c.kind() != "recorder") continue;
    for (int i = 0; i + 1 < c.args_size(); ++i)
      if (c.args(i) == "--out") return substitute_dirname(c.args(i + 1), launch_dir.string());
    const std::string cfg = resolve_path(launch_dir.string(), c.config());
    return resolve_path(config_dir(cfg), load_config(cfg, default_recorder()).out_file());
  }
  return {};
}

}  // namespace

std::vector<fs::path> earlier_results(const config::LaunchFile& here, const config::LaunchFile& whole,
                                      const fs::path& launch_dir) {
  const fs::path out = recording_of(here, launch_dir);
  if (out.empty()) return {};  // this launch writes no result
  std::vector<fs::path> dirs = {launch_dir};
  for (const auto& a : launch_arms(whole, launch_dir))
    if (std::find(dirs.begin(), dirs.end(), a.dir) == dirs.end()) dirs.push_back(a.dir);
  std::vector<fs::path> found;
  auto add = [&](const fs::path& p) {
    std::error_code ec;
    if (fs::exists(p, ec) && std::find(found.begin(), found.end(), p) == found.end()) found.push_back(p);
  };
  add(out);
  for (const auto& d : dirs)
    for (const char* f : {"measures.json", "series.csv", "commands.csv", "run_stats.json", "latency.json"}) add(d / f);
  return found;
}

bool write_launch_results(const config::LaunchFile& here, const config::LaunchFile& whole, const fs::path& launch_dir,
                          bool ok, const std::string& reason, double wall_s) {
  const fs::path file = recording_of(here, launch_dir);
  std::error_code ec;
  if (file.empty() || !fs::exists(file, ec)) return false;
  const rec::Recording r = rec::read_recording(file.string());
  const auto lost = r.metadata(rec::kLostMetadata);
  const auto complete_it = lost.find("complete");
  const bool recorded_whole = complete_it != lost.end() && complete_it->second == "true";
  const std::string why = !ok ? reason : recorded_whole ? std::string() : "the recording is incomplete (" + file.string() + ")";
  const bool complete = ok && recorded_whole;

  const std::vector<LaunchArm> arms = launch_arms(whole, launch_dir);
  RunResult res;  // what the recording says of each arm, for run's own measures.json writers
  uint64_t steps = 0;
  std::string run_why = why;  // the launch's, else the first short arm's
  for (const auto& a : arms) {
    ArmResult ar;
    ar.robot_id = a.robot_id;
    ar.series = rec::run_series(r, a.robot_id);
    ar.measures = compute_measures(ar.series);
    ar.ok = complete && ar.series.size() >= a.steps;
    const std::string arm_why = ar.ok ? "" : !why.empty() ? why
                                           : "the recording has " + std::to_string(ar.series.size()) + " of " +
                                                 std::to_string(a.steps) + " steps";
    if (run_why.empty()) run_why = arm_why;
    write_run_file(a.dir / "measures.json", measures_file(ar.measures, ar.ok, arm_why));
    write_run_file(a.dir / "series.csv", series_csv(ar.series));
    write_run_file(a.dir / "commands.csv", rec::commands_csv(r, a.robot_id, a.steps));
    steps = std::max<uint64_t>(steps, ar.series.size());
    res.arms.push_back(std::move(ar));
  }
  if (arms.size() > 1) write_run_file(launch_dir / "measures.json", arms_measures_file(res, run_why.empty(), run_why));
  nlohmann::ordered_json stats;
  stats["steps"] = steps;
  stats["wall_s"] = wall_s;  // the whole launch, process start-up included
  stats["written_by"] = "foresight launch";
  write_run_file(launch_dir / "run_stats.json", stats.dump(2) + "\n");
  return true;
}

}  // namespace foresight
