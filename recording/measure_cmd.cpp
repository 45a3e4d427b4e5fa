// `foresight measure FILE [--robot R] [--out measures.json]`: the measures of docs/design.md §6 computed from a
// recording by the same function as the live run. A recording of several arms is measured arm by arm
// (`{"arm_count": N, "arms": [{"robot_id": R, ...}, ...]}`, the layout of `foresight run --arms`'s
// measures.json); --robot R gives that arm's measures alone.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>

#include "recording/commands.h"
#include "recording_tools.h"

namespace foresight::cmd {

int measure(int argc, char** argv) {
  CLI::App app{"Compute a run's measures (measures.json keys) from its recording."};
  std::string file, out;
  app.add_option("file", file, "MCAP recording")->required();
  app.add_option("--out", out, "also write the JSON here");
  uint32_t robot = 0;
  app.add_option("--robot", robot, "the measures of this arm's samples only (a recording of `foresight run --arms N`); "
                 "default: every arm's apart when there are several")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  const rec::Recording r = rec::read_recording_for("foresight measure", "measuring", file);
  std::string j;
  const std::vector<uint32_t> robots = rec::robots_of(r);
  if (robot > 0) {
    rec::require_robot(r, robot, file);
    j = measures_json(rec::measure_recording(r, robot));
  } else if (robots.size() <= 1) {
    j = measures_json(rec::measure_recording(r));
  } else {
    nlohmann::ordered_json all;
    all["arm_count"] = robots.size();
    all["arms"] = nlohmann::ordered_json::array();
    for (uint32_t id : robots) {
      nlohmann::ordered_json arm;
      arm["robot_id"] = id;
      const auto m = nlohmann::ordered_json::parse(measures_json(rec::measure_recording(r, id)));
      for (auto it = m.begin(); it != m.end(); ++it) arm[it.key()] = it.value();
      all["arms"].push_back(arm);
    }
    j = all.dump(2) + "\n";
  }
  std::printf("%s\n", j.c_str());
  if (!out.empty()) {
    std::ofstream f(out);
    f << j << "\n";
    if (!f) throw std::runtime_error(out + ": cannot be written");
  }
  return 0;
}

}  // namespace foresight::cmd
