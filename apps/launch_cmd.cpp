// `foresight launch FILE`: every component of a launch file as its own process.
#include <CLI/CLI.hpp>

#include "cli.h"
#include "commands.h"
#include "config_kinds.h"
#include "data_paths.h"
#include "launch_config.h"
#include "launcher.h"

namespace foresight::cmd {

int launch(int argc, char** argv) {
  CLI::App app{"Start the components a launch file lists, each its own process; logs are prefixed with the\n"
               "component's name; all stop at the end of the run, on Ctrl-C, or when a required one fails."};
  std::string file;
  app.add_option("file", file, "LaunchFile textproto: a path, or a file name in <prefix>/share/foresight/launch")->required();
  CLI11_PARSE(app, argc, argv);
  file = require_data_file("launch", file);  // a path, or a name in the program's launch folder
  const auto l = load_config(file, default_launch());
  check_launch(l, config_dir(file));  // every component's configuration, before any starts
  return run_launch(l, config_dir(file));
}

}  // namespace foresight::cmd
