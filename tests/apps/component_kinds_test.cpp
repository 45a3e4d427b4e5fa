// The one table of component kinds (apps/component_kinds.h): every configuration kind has a default
// that passes its checks and prints to text that parses back to itself; every kind's ports are the
// ports its component declares (over every configuration); the DDS Security grants are derived from
// those ports (every grant a port, every port its grant, and permissions.xml says exactly that); the
// launcher names each kind by its Health key; run's real-time plan follows the table.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "component_kinds.h"
#include "config.h"
#include "estimator/estimator_components.h"
#include "estimator/estimator_config.h"
#include "launch_config.h"
#include "mpc/controller.h"
#include "mpc/controller_component.h"
#include "mpc/controller_config.h"
#include "mpc/nlp.h"
#include "mpc/nlp_component.h"
#include "planner/planner_component.h"
#include "planner/planner_config.h"
#include "plant/plant_config.h"
#include "plant_interface.h"
#include "recorder_config.h"
#include "recording/recording.h"
#include "topic_list.h"

namespace foresight {
namespace {

using Topics = std::set<std::string>;

TEST(ConfigKinds, EveryDefaultIsValid) {
  EXPECT_NO_THROW(validate(default_plant(), nullptr));
  EXPECT_NO_THROW(validate(default_planner(), nullptr));
  for (const auto& k : mpc::controller_kind_names()) EXPECT_NO_THROW(validate(default_controller(k), nullptr)) << k;
  EXPECT_NO_THROW(validate(thesis_scenario(), nullptr));
  EXPECT_NO_THROW(validate(default_force_estimator(), nullptr));
  EXPECT_NO_THROW(validate(default_rls(), nullptr));
  EXPECT_NO_THROW(validate(default_recorder(), nullptr));
  for (const auto& k : config_kinds()) EXPECT_NE(default_for(k), nullptr) << k;
}

TEST(ConfigKinds, EveryPrintedDefaultParsesBackToTheSameAndPassesItsCheck) {
  const auto dir = std::filesystem::temp_directory_path() / ("foresight_kinds_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  for (const auto& k : config_kinds()) {
    const auto m = default_for(k);
    auto back = default_for(k);
    back->Clear();
    merge_text(k, to_text(*m), back.get());
    EXPECT_EQ(to_text(*back), to_text(*m)) << k;
    if (k == "launch") continue;  // the default launch file has no component: refused, as it should be
    const auto file = dir / (k + ".textproto");
    std::ofstream(file) << to_text(*m);
    EXPECT_NO_THROW(check_file(k, file.string())) << k;
  }
  std::filesystem::remove_all(dir);
}

TEST(ConfigKinds, UnknownKindNamesTheKnownOnes) {
  try {
    default_for("no-such-kind");
    FAIL() << "an unknown kind was accepted";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    for (const auto& k : config_kinds()) EXPECT_NE(m.find(" " + k), std::string::npos) << m;
  }
}

TEST(ComponentKinds, EveryKindHasAnEntryPointAndAConfigurationKind) {
  const auto names = config_kinds();
  std::set<std::string> seen;
  for (const auto& k : component_kinds()) {
    EXPECT_TRUE(seen.insert(k.name).second) << k.name << " is in the table twice";
    EXPECT_NE(k.main, nullptr) << k.name;
    EXPECT_NE(std::find(names.begin(), names.end(), k.config_kind), names.end()) << k.name << ": " << k.config_kind;
    EXPECT_EQ(find_component_kind(k.name), &k);
  }
  EXPECT_EQ(find_component_kind("no-such-kind"), nullptr);
  // A component kind's configuration is what --print-default prints for it.
  EXPECT_EQ(to_text(*default_for("nlp")), to_text(default_controller("empi")));
}

// The topics of a component's ports.
void add_ports(const Component& c, Topics* pub, Topics* sub) {
  for (const OutputBase* o : c.outputs()) pub->insert(o->topic());
  for (const InputBase* i : c.inputs()) sub->insert(i->topic());
}

Topics as_set(const std::vector<std::string>& v) { return Topics(v.begin(), v.end()); }

// Every topic of topic_list.h but Health (which every process reads and writes).
Topics every_topic() {
  Topics t;
#define FORESIGHT_TEST_TOPIC(Type, Short, Prof) t.insert(Short);
  FORESIGHT_TOPICS(FORESIGHT_TEST_TOPIC)
#undef FORESIGHT_TEST_TOPIC
  t.erase("health");
  return t;
}

TEST(ComponentKinds, EachKindsPortsAreWhatItsComponentDeclaresOverEveryConfiguration) {
  std::map<std::string, std::pair<Topics, Topics>> declared;  // kind -> (publish, subscribe)
  {
    auto& [pub, sub] = declared["planner"];
    planner::PlannerComponent c("planner", default_planner(), thesis_scenario());
    add_ports(c, &pub, &sub);
  }
  for (bool filtered : {false, true})
    for (bool live : {false, true}) {
      auto& [pub, sub] = declared["controller"];
      config::ControllerConfig cfg = default_controller("stiffness");  // empi refuses the raw force
      cfg.set_use_filtered_force(filtered);
      cfg.mutable_model()->set_use_live_estimate(live);
      mpc::ControllerComponent c("controller", cfg);
      add_ports(c, &pub, &sub);
    }
  {
    auto& [pub, sub] = declared["nlp"];
    const config::ControllerConfig cfg = default_controller("empi");
    mpc::NlpComponent c("nlp", cfg, mpc::nlp_model(cfg));
    add_ports(c, &pub, &sub);
  }
  {
    auto& [pub, sub] = declared["force"];
    estimator::ForceComponent c("force", default_force_estimator());
    add_ports(c, &pub, &sub);
  }
  for (bool skip : {false, true}) {
    auto& [pub, sub] = declared["rls"];
    config::RlsConfig cfg = default_rls();
    cfg.set_skip_in_contact(skip);
    estimator::RlsComponent c("rls", cfg);
    add_ports(c, &pub, &sub);
  }
  // The plant seam's ports (the plant driver's): with truth for the sim, without for the gateway.
  for (const auto& [kind, truth] : {std::pair{"plant", true}, std::pair{"gateway", false}}) {
    auto& [pub, sub] = declared[kind];
    PlantPorts c("plant", 1, truth);
    add_ports(c, &pub, &sub);
  }
  {
    auto& [pub, sub] = declared["recorder"];
    for (const auto& t : rec::topics()) sub.insert(t.short_name);
  }
  declared["emulator"];  // no DDS: it talks UDP to the gateway only

  for (auto& [kind, ports] : declared) ports.second.erase("health");  // the runtime's, not a port of the kind
  for (const auto& k : component_kinds()) {
    ASSERT_TRUE(declared.count(k.name)) << k.name << ": a kind this test does not know; add its component above";
    EXPECT_EQ(as_set(k.publish), declared[k.name].first) << k.name << " publishes";
    EXPECT_EQ(as_set(k.subscribe), declared[k.name].second) << k.name << " subscribes";
  }
  EXPECT_EQ(declared.size(), component_kinds().size());
}

// The grants read back from a permissions.xml: identity -> (publish, subscribe), Health included.
std::map<std::string, std::pair<Topics, Topics>> read_permissions(const std::string& xml) {
  std::map<std::string, std::pair<Topics, Topics>> out;
  const std::regex grant_re("<grant name=\"([^\"]+)\">([\\s\\S]*?)</grant>");
  const std::regex part_re("<(publish|subscribe)>([\\s\\S]*?)</\\1>");
  const std::regex topic_re("<topic>foresight/([^<]+)</topic>");
  for (auto g = std::sregex_iterator(xml.begin(), xml.end(), grant_re); g != std::sregex_iterator(); ++g) {
    auto& [pub, sub] = out[(*g)[1].str()];
    const std::string body = (*g)[2].str();
    for (auto p = std::sregex_iterator(body.begin(), body.end(), part_re); p != std::sregex_iterator(); ++p) {
      const std::string topics = (*p)[2].str();
      Topics& into = (*p)[1].str() == "publish" ? pub : sub;
      for (auto t = std::sregex_iterator(topics.begin(), topics.end(), topic_re); t != std::sregex_iterator(); ++t)
        into.insert((*t)[1].str());
    }
  }
  return out;
}

TEST(ComponentKinds, EveryGrantIsAPortAndEveryPortHasItsGrantInThePermissionsWritten) {
  const auto grants = security_grants();
  std::map<std::string, std::pair<Topics, Topics>> want;  // identity -> ports of the kinds it names
  for (const auto& k : component_kinds()) {
    if (!k.has_health) continue;
    want[k.health_key].first.merge(as_set(k.publish));
    want[k.health_key].second.merge(as_set(k.subscribe));
  }
  want[kMonitorIdentity].second = every_topic();
  ASSERT_EQ(grants.size(), want.size());
  for (const auto& g : grants) {
    ASSERT_TRUE(want.count(g.identity)) << g.identity << ": a grant for no kind's Health key";
    EXPECT_EQ(as_set(g.publish), want[g.identity].first) << g.identity;
    EXPECT_EQ(as_set(g.subscribe), want[g.identity].second) << g.identity;
  }
  // What `foresight security init` writes says exactly that (plus Health for everyone, and an extra
  // identity that gets Health only).
  const auto dir = std::filesystem::temp_directory_path() / ("foresight_grants_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  security::InitOptions o;
  o.dir = dir.string();
  o.grants = grants;
  o.extra_identities = {"intruder"};
  o.validity_days = 1;
  EXPECT_EQ(security::init(o), grants.size() + 1);
  std::ifstream f(dir / "permissions.xml");
  std::stringstream xml;
  xml << f.rdbuf();
  auto written = read_permissions(xml.str());
  want["intruder"];
  ASSERT_EQ(written.size(), want.size()) << xml.str();
  for (auto& [id, ports] : want) {
    ports.first.insert("health");
    ports.second.insert("health");
    EXPECT_EQ(written[id].first, ports.first) << id << " may publish";
    EXPECT_EQ(written[id].second, ports.second) << id << " may subscribe";
  }
  // The grant that had drifted from the ports: the controller never reads the NLP's solutions.
  EXPECT_FALSE(written["controller"].second.count("nlp_solution")) << xml.str();
  EXPECT_TRUE(written["controller"].first.count("joint_torque_command"));
  for (const auto& [id, ports] : written) {
    if (id != "controller") {
      EXPECT_FALSE(ports.first.count("joint_torque_command")) << id << " may command torque";
    }
  }
  std::filesystem::remove_all(dir);
}

TEST(ComponentKinds, TheLauncherNamesEachKindByItsHealthKey) {
  for (const auto& k : component_kinds()) {
    config::ComponentLaunch c;
    c.set_kind(k.name);
    EXPECT_EQ(component_name(c), k.health_key) << k.name;
  }
}

TEST(ComponentKinds, RunsRealtimePlanPutsTheRobotsClockFirstAndTheLoopBelowTheKernelsInterrupts) {
  auto prio = [](const char* kind) { return realtime_plan(kind).fifo_priority(); };
  // The robot's clock, then the plant seam, then what the step-k join waits for, in that order.
  EXPECT_GT(prio("emulator"), prio("plant"));
  EXPECT_EQ(prio("plant"), prio("gateway"));
  EXPECT_GT(prio("plant"), prio("controller"));
  EXPECT_GT(prio("controller"), prio("force"));
  EXPECT_GT(prio("force"), prio("planner"));
  for (const auto& k : component_kinds()) {
    const config::RealtimeSettings s = realtime_plan(k.name);
    EXPECT_LT(s.fifo_priority(), 50u) << k.name << ": at or above the kernel's threaded interrupts";
    EXPECT_EQ(s.mlockall(), k.fifo_priority > 0) << k.name;
    EXPECT_EQ(s.fifo_priority(), k.fifo_priority) << k.name;
  }
  // Out of the loop: the normal scheduler.
  for (const char* kind : {"rls", "nlp", "recorder", "no-such-kind"}) {
    EXPECT_EQ(prio(kind), 0u) << kind;
    EXPECT_FALSE(realtime_plan(kind).mlockall()) << kind;
  }
}

}  // namespace
}  // namespace foresight
