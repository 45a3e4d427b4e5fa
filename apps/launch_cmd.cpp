// `foresight launch FILE [--host NAME]`: every component of a launch file as its own process, or,
// for a file over several machines, the components of one of them.
#include <CLI/CLI.hpp>

#include <cstdio>

#include "cli.h"
#include "commands.h"
#include "component_kinds.h"
#include "data_paths.h"
#include "domain_lock.h"
#include "launch_config.h"
#include "launcher.h"

namespace foresight::cmd {

int launch(int argc, char** argv) {
  CLI::App app{"Start the components a launch file lists, each its own process; logs are prefixed with the\n"
               "component's name; all stop at the end of the run, on Ctrl-C, or when a required one fails.\n"
               "A file that names hosts runs over several machines: on each, `foresight launch FILE --host NAME`\n"
               "starts that host's components with a Cyclone configuration made for it from the file, and\n"
               "reports the other hosts' components as they appear; without --host, every component runs here."};
  std::string file, host;
  app.add_option("file", file, "LaunchFile textproto: a path, or a file name in <prefix>/share/foresight/launch")
      ->required();
  app.add_option("--host", host, "run only the components of this host of the file (its `host { name }`)");
  CLI11_PARSE(app, argc, argv);
  file = require_data_file("launch", file);  // a path, or a name in the program's launch folder
  const auto l = load_config(file, default_launch());
  if (host.empty()) {
    check_launch(l, config_dir(file));  // every component's configuration, before any starts
    // One run per domain on this machine, as `foresight run` holds it (components/core/domain_lock.h).
    DomainLock lock;
    if (!lock.take(l.dds().domain_id())) {
      std::fprintf(stderr, "foresight launch: DDS domain %u (%s's dds.domain_id) is in use by another run (lock file %s); "
                   "nothing started: wait for that run, or give this launch file another domain_id\n",
                   l.dds().domain_id(), file.c_str(), DomainLock::path(l.dds().domain_id()).c_str());
      return 1;
    }
    return run_launch(l, config_dir(file));
  }
  check_launch(launch_for_host(l, host), config_dir(file));  // this host's components' configurations
  return run_launch_host(l, config_dir(file), host);
}

}  // namespace foresight::cmd
