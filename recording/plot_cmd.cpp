// `foresight plot FILE --out DIR`: PNG figures like thesis figs 6.9-6.11 drawn by gnuplot from the
// recording's data (DIR/series.dat, DIR/plots.gp are kept so the figures can be redrawn or edited).
#include <CLI/CLI.hpp>

#include <cstdio>

#include "recording/commands.h"
#include "recording_tools.h"

namespace foresight::cmd {

int plot(int argc, char** argv) {
  CLI::App app{"Plot a recording with gnuplot: tracking in x and y, normal force, torques, compute time."};
  std::string file, dir, gnuplot = "gnuplot";
  app.add_option("file", file, "MCAP recording")->required();
  app.add_option("--out", dir, "output folder")->required();
  app.add_option("--gnuplot", gnuplot, "gnuplot executable");
  CLI11_PARSE(app, argc, argv);
  const rec::Recording r = rec::read_recording_for("foresight plot", "plotting", file);
  for (const auto& f : rec::plot(r, dir, gnuplot)) std::printf("%s\n", f.c_str());
  return 0;
}

}  // namespace foresight::cmd
