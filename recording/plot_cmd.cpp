// `foresight plot FILE --out DIR [--robot R]`: PNG figures like thesis figs 6.9-6.11 drawn by gnuplot
// from the recording's data (DIR/series.dat, DIR/plots.gp are kept so the figures can be redrawn or
// edited). A recording of several arms gets one folder per arm, DIR/armR/, as `foresight run --arms`
// lays out its files; --robot R draws that arm alone into DIR.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>

#include "recording/commands.h"
#include "recording_tools.h"

namespace foresight::cmd {

int plot(int argc, char** argv) {
  CLI::App app{"Plot a recording with gnuplot: tracking in x and y, normal force, torques, compute time."};
  std::string file, dir, gnuplot = "gnuplot";
  uint32_t robot = 0;
  app.add_option("file", file, "MCAP recording")->required();
  app.add_option("--out", dir, "output folder")->required();
  app.add_option("--gnuplot", gnuplot, "gnuplot executable");
  app.add_option("--robot", robot, "this arm's figures only, into DIR (a recording of `foresight run --arms N`); "
                 "default: every arm, each in DIR/armR/ when there are several")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  const rec::Recording r = rec::read_recording_for("foresight plot", "plotting", file);
  if (robot > 0) {
    rec::require_robot(r, robot, file);
    for (const auto& f : rec::plot(r, dir, gnuplot, robot)) std::printf("%s\n", f.c_str());
    return 0;
  }
  const std::vector<uint32_t> robots = rec::robots_of(r);
  if (robots.size() <= 1) {
    for (const auto& f : rec::plot(r, dir, gnuplot)) std::printf("%s\n", f.c_str());
    return 0;
  }
  std::fprintf(stderr, "foresight plot: %s holds %zu arms (robots %s): each arm's figures in %s/armR/ (--robot R for one)\n",
               file.c_str(), robots.size(), rec::robot_list(robots).c_str(), dir.c_str());
  for (uint32_t id : robots)
    for (const auto& f : rec::plot(r, (std::filesystem::path(dir) / ("arm" + std::to_string(id))).string(), gnuplot, id))
      std::printf("%s\n", f.c_str());
  return 0;
}

}  // namespace foresight::cmd
