// `foresight view FILE --out DIR`: a self-contained HTML page (DIR/index.html) that animates the
// arm, the wall, the reference path and the contact-force arrow with a time slider.
#include <CLI/CLI.hpp>

#include <cstdio>

#include "recording/commands.h"
#include "recording_tools.h"

namespace foresight::cmd {

int view(int argc, char** argv) {
  CLI::App app{"Write an HTML page animating a recorded run (open DIR/index.html in a browser)."};
  std::string file, dir;
  app.add_option("file", file, "MCAP recording")->required();
  app.add_option("--out", dir, "output folder")->required();
  CLI11_PARSE(app, argc, argv);
  std::printf("%s\n", rec::view(rec::read_recording_for("foresight view", "showing", file), dir).c_str());
  return 0;
}

}  // namespace foresight::cmd
