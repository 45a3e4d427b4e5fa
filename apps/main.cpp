// `foresight`: one program, one subcommand per component kind (apps/component_kinds.h) or tool.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "commands.h"
#include "component_kinds.h"
#include "plant/commands.h"
#include "recording/commands.h"

namespace {

struct Tool {
  const char* name;
  int (*fn)(int, char**);
  const char* help;
};

// The tools (every component kind is a subcommand too: the table of apps/component_kinds.cpp).
const Tool kTools[] = {
    {"run", foresight::cmd::run, "run a scenario in lockstep, every component its own process; writes measures"},
    {"compare", foresight::cmd::compare, "run a scenario once per controller (and with the wall off); writes compare.md"},
    {"launch", foresight::cmd::launch, "start the components of a launch file as separate processes"},
    {"group", foresight::cmd::group, "several components composed in one process (a launch file's `process`)"},
    {"security", foresight::cmd::security, "DDS Security: make a domain's authority, identities, governance and permissions"},
    {"config", foresight::cmd::config, "print default configurations, check configuration files"},
    {"sim", foresight::cmd::sim, "open-loop plant simulation: torques CSV in, state CSV out"},
    {"identify", foresight::cmd::identify, "identification experiment (stiffness + random reference + RLS); writes θ"},
    {"info", foresight::cmd::info, "what a recording holds: topics, counts, rates, lost samples, configuration"},
    {"recover", foresight::cmd::recover, "rewrite a truncated or damaged recording as an indexed MCAP file saying what was lost"},
    {"measure", foresight::cmd::measure, "compute a run's measures (measures.json) from its recording"},
    {"export", foresight::cmd::export_csv, "export a recording as one CSV file per topic"},
    {"replay", foresight::cmd::replay, "publish a recording's samples, at a rate or in lockstep with a component"},
    {"plot", foresight::cmd::plot, "PNG figures of a recording (tracking, force, torques, compute time) via gnuplot"},
    {"optimality", foresight::cmd::optimality, "the optimality gap of a recorded run: its commands against the full-horizon NLP, per phase"},
    {"view", foresight::cmd::view, "HTML page animating a recorded run (arm, wall, reference, contact force)"},
};

void usage(FILE* out) {
  std::fprintf(out,
               "foresight: model predictive force and motion control of a robot arm in contact\n\n"
               "usage: foresight <command> [options]   (foresight <command> --help for each)\n\ncommands:\n");
  for (const auto& t : kTools) std::fprintf(out, "  %-12s %s\n", t.name, t.help);
  std::fprintf(out, "\ncomponents (each its own process; a launch file's `component { kind }`):\n");
  for (const auto& k : foresight::component_kinds()) std::fprintf(out, "  %-12s %s\n", k.name, k.help);
}

// The entry point of subcommand `name`, or nullptr.
int (*entry(const std::string& name))(int, char**) {
  for (const auto& t : kTools)
    if (name == t.name) return t.fn;
  if (const auto* k = foresight::find_component_kind(name)) return k->main;
  return nullptr;
}

}  // namespace

bool foresight::cmd::has(const std::string& name) { return entry(name) != nullptr; }

int main(int argc, char** argv) {
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    usage(stdout);
    return 0;
  }
  if (name == "--version") {
    std::printf("foresight %s\n", FORESIGHT_VERSION_STRING);
    return 0;
  }
  if (auto* fn = entry(name)) {
    try {
      return fn(argc - 1, argv + 1);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "foresight %s: error: %s\n", name.c_str(), e.what());
      return 1;
    }
  }
  std::fprintf(stderr, "foresight: unknown command '%s'\n\n", name.c_str());
  usage(stderr);
  return 2;
}
