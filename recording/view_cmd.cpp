// `foresight view FILE --out DIR [--robot R]`: a self-contained HTML page (DIR/index.html) that
// animates the arm, the wall, the reference path and the contact-force arrow with a time slider. A
// recording of several arms gets one page per arm, DIR/armR/index.html; --robot R writes that arm's
// page alone as DIR/index.html.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>

#include "recording/commands.h"
#include "recording_tools.h"

namespace foresight::cmd {

int view(int argc, char** argv) {
  CLI::App app{"Write an HTML page animating a recorded run (open DIR/index.html in a browser)."};
  std::string file, dir;
  uint32_t robot = 0;
  app.add_option("file", file, "MCAP recording")->required();
  app.add_option("--out", dir, "output folder")->required();
  app.add_option("--robot", robot, "this arm's page only, DIR/index.html (a recording of `foresight run --arms N`); "
                 "default: every arm, each in DIR/armR/index.html when there are several")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  const rec::Recording r = rec::read_recording_for("foresight view", "showing", file);
  if (robot > 0) {
    rec::require_robot(r, robot, file);
    std::printf("%s\n", rec::view(r, dir, robot).c_str());
    return 0;
  }
  const std::vector<uint32_t> robots = rec::robots_of(r);
  if (robots.size() <= 1) {
    std::printf("%s\n", rec::view(r, dir).c_str());
    return 0;
  }
  std::fprintf(stderr, "foresight view: %s holds %zu arms (robots %s): one page per arm, %s/armR/index.html (--robot R for one)\n",
               file.c_str(), robots.size(), rec::robot_list(robots).c_str(), dir.c_str());
  for (uint32_t id : robots)
    std::printf("%s\n", rec::view(r, (std::filesystem::path(dir) / ("arm" + std::to_string(id))).string(), id).c_str());
  return 0;
}

}  // namespace foresight::cmd
