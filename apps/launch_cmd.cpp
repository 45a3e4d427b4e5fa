// `foresight launch FILE [--host NAME] [--force] [--dry-run]`: every component of a launch file as
// its own process, or, for a file over several machines, the components of one of them.
#include <chrono>
#include <cstdio>
#include <filesystem>

#include <CLI/CLI.hpp>

#include "cli.h"
#include "commands.h"
#include "component_kinds.h"
#include "data_paths.h"
#include "domain_lock.h"
#include "launch_config.h"
#include "launch_results.h"
#include "launcher.h"

namespace foresight::cmd {

namespace fs = std::filesystem;

int launch(int argc, char** argv) {
  CLI::App app{"Start the components a launch file lists, each its own process; logs are prefixed with the\n"
               "component's name; all stop at the end of the run, on Ctrl-C, or when a required one fails.\n"
               "A file that names hosts runs over several machines: on each, `foresight launch FILE --host NAME`\n"
               "starts that host's components with a Cyclone configuration made for it from the file, and\n"
               "reports the other hosts' components as they appear; without --host, every component runs here.\n"
               "Paths in the file are relative to its folder (`$(dirname)` in an argument is that folder), so a\n"
               "run folder can be moved and relaunched from anywhere; a shipped example given by name (found in\n"
               "<prefix>/share/foresight/launch) reads its configurations from the current folder instead.\n"
               "With a recorder, the launch writes the run's results anew from its recording (measures.json,\n"
               "series.csv, commands.csv, run_stats.json); it refuses a folder holding an earlier run's results\n"
               "unless --force, which removes them first."};
  std::string file, host;
  bool force = false, dry_run = false;
  app.add_option("file", file, "LaunchFile textproto: a path, or a file name in <prefix>/share/foresight/launch")
      ->required();
  app.add_option("--host", host, "run only the components of this host of the file (its `host { name }`)");
  app.add_flag("--force", force, "remove an earlier run's results from the launch's folders, then launch");
  app.add_flag("--dry-run", dry_run, "check every configuration and print each component's command line; start nothing");
  CLI11_PARSE(app, argc, argv);
  const bool shipped = !fs::exists(file);  // not a path from here: a name in the program's launch folder
  file = require_data_file("launch", file);
  config::LaunchFile l = default_launch();
  const auto src = merge_file(file, &l);  // kept: a refusal of its components names their line
  validate(l, src.get());
  const std::string dir = shipped ? std::string(".") : config_dir(file);
  if (shipped) std::fprintf(stderr, "launch: %s is a shipped example; its configurations are read from the current folder\n", file.c_str());
  config::LaunchFile mine = l;
  if (!host.empty()) mine = launch_for_host(l, host);
  check_launch(mine, dir, host.empty() ? src.get() : nullptr);  // every configuration of this host's components, before any starts
  if (dry_run) {
    for (const ChildSpec& s : processes_for(mine, dir)) {
      std::string line;
      for (const auto& a : s.argv) line += (line.empty() ? "" : " ") + a;
      std::printf("%s: %s\n", s.name.c_str(), line.c_str());
    }
    return 0;
  }
  // One run per domain on this machine, as `foresight run` holds it (components/core/domain_lock.h);
  // not per host: network-namespace hosts of one machine share its lock folder.
  DomainLock lock;
  if (host.empty() && !lock.take(l.dds().domain_id())) {
    std::fprintf(stderr, "foresight launch: DDS domain %u (%s's dds.domain_id) is in use by another run (lock file %s); "
                 "nothing started: wait for that run, or give this launch file another domain_id\n",
                 l.dds().domain_id(), file.c_str(), DomainLock::path(l.dds().domain_id()).c_str());
    return 1;
  }
  const auto earlier = earlier_results(mine, l, dir);
  if (!earlier.empty()) {
    if (!force) {
      std::string list;
      for (const auto& p : earlier) list += "\n  " + p.string();
      std::fprintf(stderr, "foresight launch: the launch's folder holds an earlier run's results:%s\n"
                   "pass --force to remove them and launch, or launch a copy of the folder\n", list.c_str());
      return 2;
    }
    for (const auto& p : earlier) {
      std::error_code ec;
      fs::remove(p, ec);
      if (ec) {
        std::fprintf(stderr, "foresight launch: %s: cannot be removed (%s)\n", p.string().c_str(), ec.message().c_str());
        return 1;
      }
    }
    std::fprintf(stderr, "launch: removed %zu result files of an earlier run\n", earlier.size());
  }
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = host.empty() ? run_launch(l, dir) : run_launch_host(l, dir, host);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  try {
    if (write_launch_results(mine, l, dir, rc == 0, rc == 0 ? "" : "a component failed or the launch timed out (see the log above)", wall_s))
      std::fprintf(stderr, "launch: measures in %s\n", (fs::path(dir) / "measures.json").string().c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "foresight launch: the results could not be written: %s\n", e.what());
    return rc == 0 ? 1 : rc;
  }
  return rc;
}

}  // namespace foresight::cmd
