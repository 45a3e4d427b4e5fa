// `foresight group --name NAME --member NAME,KIND,CONFIG ...`: several components in one process,
// composed on the thread of the plant (or gateway) among them (components/dds/plant_driver.h,
// ComposedMember). A launch file's components with the same `process` are started so.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.h"
#include "component_kinds.h"
#include "plant_driver.h"

namespace foresight::cmd {

int group(int argc, char** argv) {
  CLI::App app{"Several components in one process (composed): the plant or gateway among them drives one thread; each\n"
               "state is offered in memory to the others, which step in order until none can; their inputs from each\n"
               "other come in memory, the rest over DDS, and every output is written to DDS as well (the recorder, the\n"
               "monitor and other hosts see what they see of separate processes). Each member has its own Health; one\n"
               "that fails (throws) fails the process, named. Usually started by `foresight launch` for the components\n"
               "of a launch file with the same `process`, or by `foresight run --compose loop|all`."};
  std::string name = "group";
  std::vector<std::string> members, extra_wait;
  app.add_option("--name", name, "the process's name (log prefix)");
  app.add_option("--member", members, "NAME,KIND,CONFIG: a component (its Health key, its kind, its configuration file), repeatable")
      ->required();
  app.add_option("--wait-for", extra_wait, "the plant also waits for these components to be ready before step 0");
  CLI11_PARSE(app, argc, argv);

  if (const char* sec = std::getenv("FORESIGHT_SECURITY_DIR"); sec && *sec)
    throw std::runtime_error("group " + name + ": DDS Security gives each component its own identity, and a process has "
                             "one: run secured components each in its own process (no `process` in the launch file, "
                             "or `run --compose none`)");
  PlantParts plant;
  std::string plant_member;
  std::vector<ComponentParts> parts;
  for (const auto& m : members) {
    const size_t a = m.find(','), b = a == std::string::npos ? a : m.find(',', a + 1);
    if (b == std::string::npos) throw std::runtime_error("--member '" + m + "': expected NAME,KIND,CONFIG");
    const std::string member = m.substr(0, a), kind = m.substr(a + 1, b - a - 1), config = m.substr(b + 1);
    const ComponentKind* k = find_component_kind(kind);
    if (k == nullptr) throw std::runtime_error("--member '" + m + "': no component kind '" + kind + "'");
    if (k->make_plant) {
      if (plant.plant) throw std::runtime_error("--member '" + m + "': a composed process holds one plant (" + plant_member + " already)");
      plant = k->make_plant(config, member, extra_wait);
      plant_member = member;
    } else if (k->make) {
      parts.push_back(k->make(config, member));
    } else {
      throw std::runtime_error("--member '" + m + "': a " + kind + " cannot be composed (it runs in a process of its own)");
    }
  }
  if (!plant.plant)
    throw std::runtime_error("group " + name + ": no plant or gateway among the members (the plant's loop drives a composed process)");
  if (!plant.dds.security_dir().empty())
    throw std::runtime_error("group " + name + ": the plant's configuration turns DDS Security on; a composed process has one "
                             "identity: run secured components each in its own process");
  for (auto& p : parts) plant.options.members.push_back({p.component.get(), p.runtime, p.dds});
  const int rc = run_plant(*plant.plant, plant.runtime, plant.dds, plant.options);
  if (plant.after) plant.after();
  for (auto& p : parts)
    if (p.after) p.after();
  return rc;
}

}  // namespace foresight::cmd
