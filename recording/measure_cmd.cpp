// `foresight measure FILE [--robot R] [--out measures.json]`: the measures of docs/design.md §6 computed from a
// recording by the same function as the live run.
#include <CLI/CLI.hpp>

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
                 "default: every sample");
  CLI11_PARSE(app, argc, argv);
  const rec::Recording r = rec::read_recording_for("foresight measure", "measuring", file);
  const std::string j = measures_json(rec::measure_recording(r, robot));
  std::printf("%s\n", j.c_str());
  if (!out.empty()) {
    std::ofstream f(out);
    f << j << "\n";
    if (!f) throw std::runtime_error(out + ": cannot be written");
  }
  return 0;
}

}  // namespace foresight::cmd
