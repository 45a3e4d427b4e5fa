// `foresight`: one program, one subcommand per tool or component process.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "commands.h"
#include "estimator/commands.h"
#include "gateway/commands.h"
#include "mpc/commands.h"
#include "planner/commands.h"
#include "plant/commands.h"
#include "recording/commands.h"

namespace {

struct Command {
  const char* name;
  int (*fn)(int, char**);
  const char* help;
};

// The table of subcommands; add one line per command.
const Command kCommands[] = {
    {"run", foresight::cmd::run, "run a scenario in lockstep, every component its own process; writes measures"},
    {"compare", foresight::cmd::compare, "run a scenario once per controller (and with the wall off); writes compare.md"},
    {"launch", foresight::cmd::launch, "start the components of a launch file as separate processes"},
    {"security", foresight::cmd::security, "DDS Security: make a domain's authority, identities, governance and permissions"},
    {"plant", foresight::cmd::plant, "the sim plant process (arm, friction, contact, sensors, actuators)"},
    {"gateway", foresight::cmd::gateway, "the hardware gateway process: the robot over UDP as the plant, with safety rules"},
    {"emulator", foresight::cmd::emulator, "the hardware emulator: the plant model behind the gateway's UDP protocol, with faults"},
    {"planner", foresight::cmd::planner, "the reference trajectory process (scenario segments)"},
    {"controller", foresight::cmd::controller, "the controller process (stiffness, EMPI, ...)"},
    {"nlp", foresight::cmd::nlp, "the full-horizon NLP process (eq 5.34-5.36, Ipopt), out of the loop: NlpSolution"},
    {"sim", foresight::cmd::sim, "open-loop plant simulation: torques CSV in, state CSV out"},
    {"config", foresight::cmd::config, "print default configurations, check configuration files"},
    {"force", foresight::cmd::force, "the force estimator process (bias, Butterworth + notches, contact detection)"},
    {"rls", foresight::cmd::rls, "the RLS parameter estimator process (θ1..θ5 of eq 6.12, transient-local)"},
    {"identify", foresight::cmd::identify, "identification experiment (stiffness + random reference + RLS); writes θ"},
    {"recorder", foresight::cmd::recorder, "the recorder process: every topic to an MCAP file"},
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
  for (const auto& c : kCommands) std::fprintf(out, "  %-12s %s\n", c.name, c.help);
}

}  // namespace

bool foresight::cmd::has(const std::string& name) {
  for (const auto& c : kCommands)
    if (name == c.name) return true;
  return false;
}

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
  for (const auto& c : kCommands) {
    if (name == c.name) {
      try {
        return c.fn(argc - 1, argv + 1);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "foresight %s: error: %s\n", c.name, e.what());
        return 1;
      }
    }
  }
  std::fprintf(stderr, "foresight: unknown command '%s'\n\n", name.c_str());
  usage(stderr);
  return 2;
}
