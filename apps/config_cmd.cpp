// `foresight config`: print any component's full default configuration, or check a file.
#include <CLI/CLI.hpp>

#include <cstdio>

#include "cli.h"
#include "commands.h"
#include "config.h"
#include "component_kinds.h"
#include "launch_config.h"
#include "mpc/controller_config.h"
#include "planner/planner_config.h"
#include "plant/plant_config.h"
#include "recorder_config.h"

namespace foresight::cmd {

int config(int argc, char** argv) {
  CLI::App app{"Configuration files: print a component's full default, or check a file against its schema."};
  std::string kinds;
  for (const auto& k : config_kinds()) kinds += (kinds.empty() ? "" : ", ") + k;
  std::string print_kind, check_kind, check_file;
  app.add_option("--print-default", print_kind, "print the full default configuration of: " + kinds);
  auto* chk = app.add_option("--check", check_file, "check a configuration file (with --kind)");
  app.add_option("--kind", check_kind, "kind of the file given to --check")->needs(chk);
  CLI11_PARSE(app, argc, argv);
  if (!print_kind.empty()) {
    auto m = default_for(print_kind);
    std::printf("# foresight %s configuration (defaults)\n%s", print_kind.c_str(), to_text(*m).c_str());
    return 0;
  }
  if (!check_file.empty()) {
    if (check_kind.empty()) throw ConfigError("--check needs --kind (one of: " + kinds + ")");
    foresight::check_file(check_kind, check_file);
    std::printf("%s: ok\n", check_file.c_str());
    return 0;
  }
  std::fprintf(stderr, "%s", app.help().c_str());
  return 2;
}

}  // namespace foresight::cmd
