#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <tuple>
#include <thread>
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "component_kinds.h"
#include "config.h"
#include "cyclone.h"
#include "data_paths.h"
#include "estimator/estimator_config.h"
#include "gateway/gateway_config.h"
#include "launch_config.h"
#include "launcher.h"
#include "mpc/controller.h"
#include "mpc/controller_config.h"
#include "planner/planner_config.h"
#include "recording/recording_tools.h"
#include "plant/plant_config.h"
#include "progress.h"
#include "recorder_config.h"
#include "run.h"
#include "runtime.h"
#include "security.h"
#include "series.h"

namespace foresight {

namespace fs = std::filesystem;

namespace {

void write_file(const fs::path& p, const std::string& text) {
  std::ofstream f(p);
  if (!f) throw std::runtime_error(p.string() + ": cannot be written");
  f << text;
}

config::Scenario scenario_named(const std::string& s, const config::ArmConfig& arm) {
  if (s == "thesis") return thesis_scenario();
  // A path, or a name in the scenarios folder of the installed program (or of the source tree).
  return load_scenario(require_data_file("scenarios", s), arm);
}

// Holds an exclusive lock on one DDS domain id for the life of a run, so that runs on one machine
// never share a domain: one lock file per id, under $XDG_RUNTIME_DIR or /tmp. The kernel drops the
// lock when the process dies, however it dies.
class DomainLock {
 public:
  DomainLock() = default;
  DomainLock(const DomainLock&) = delete;
  DomainLock& operator=(const DomainLock&) = delete;
  ~DomainLock() {
    if (fd_ >= 0) close(fd_);
  }
  // Takes id if free; false if another run holds it.
  bool take(uint32_t id) {
    const int fd = open(path(id).c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) return false;
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
      close(fd);
      return false;
    }
    if (fd_ >= 0) close(fd_);
    fd_ = fd;
    return true;
  }
  // The first free id of [lo, hi], starting from a point that depends on the pid (fewer collisions
  // between runs started together); throws when every one is taken.
  uint32_t take_free(uint32_t lo, uint32_t hi) {
    const uint32_t n = hi - lo + 1;
    const uint32_t start = static_cast<uint32_t>(getpid()) % n;
    for (uint32_t k = 0; k < n; ++k) {
      const uint32_t id = lo + (start + k) % n;
      if (take(id)) return id;
    }
    throw std::runtime_error("no free DDS domain: every id in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                             "] is held by another run (lock files " + path(lo) + " ...); pass --domain N");
  }
  static std::string path(uint32_t id) {
    const char* x = std::getenv("XDG_RUNTIME_DIR");
    const std::string dir = (x && *x && fs::is_directory(x)) ? std::string(x) : std::string("/tmp");
    return dir + "/foresight-dds-domain-" + std::to_string(id) + ".lock";
  }

 private:
  int fd_ = -1;
};

// How often run's monitor drains its readers (only Health wakes it sooner).
constexpr int64_t kDrainPeriod = DDS_MSECS(10);

// measures.json with whether the run is complete and, if not, why; a real-time run's latency.
std::string measures_file(const Measures& m, bool complete, const std::string& reason, const LatencyStats& lat = {}) {
  nlohmann::ordered_json j;
  j["complete"] = complete;
  if (!complete) j["reason"] = reason;
  const auto parsed = nlohmann::ordered_json::parse(measures_json(m));
  for (auto it = parsed.begin(); it != parsed.end(); ++it) j[it.key()] = it.value();
  if (lat.samples > 0) {
    const auto l = nlohmann::ordered_json::parse(latency_json(lat));
    for (auto it = l.begin(); it != l.end(); ++it) j[it.key()] = it.value();
  }
  return j.dump(2) + "\n";
}

// measures.json of a run of several arms: whether the run is complete, the run-level sums, and each
// arm's measures (as a one-arm run's measures.json has them) with its robot id.
std::string arms_measures_file(const RunResult& r, bool complete, const std::string& reason) {
  nlohmann::ordered_json j;
  j["complete"] = complete;
  if (!complete) j["reason"] = reason;
  uint64_t lost = 0, misses = 0;
  for (const auto& a : r.arms) {
    lost += a.measures.lost_samples;
    misses += a.measures.deadline_misses;
  }
  j["arm_count"] = r.arms.size();
  j["deadline_misses"] = std::max(misses, r.series_deadline_misses);
  j["lost_samples"] = lost;
  j["arms"] = nlohmann::ordered_json::array();
  for (const auto& a : r.arms) {
    nlohmann::ordered_json arm;
    arm["robot_id"] = a.robot_id;
    const auto m = nlohmann::ordered_json::parse(measures_file(a.measures, a.ok && complete, a.ok ? "" : reason, a.latency));
    for (auto it = m.begin(); it != m.end(); ++it) arm[it.key()] = it.value();
    j["arms"].push_back(arm);
  }
  return j.dump(2) + "\n";
}

// The latency file a real-time plant wrote (components/core/realtime.h); empty stats if none.
LatencyStats read_latency(const fs::path& p) {
  LatencyStats s;
  std::ifstream f(p);
  if (!f) return s;
  try {
    const auto j = nlohmann::json::parse(f);
    s.samples = j.at("latency_samples").get<uint64_t>();
    s.p50_us = j.at("latency_us_p50").get<double>();
    s.p99_us = j.at("latency_us_p99").get<double>();
    s.max_us = j.at("latency_us_max").get<double>();
    s.late = j.value("latency_late", uint64_t{0});
    s.unanswered = j.value("latency_unanswered", uint64_t{0});
  } catch (const std::exception& e) {
    std::fprintf(stderr, "foresight run: %s is not a latency file (%s); no latency reported\n", p.string().c_str(), e.what());
    return {};
  }
  return s;
}

bool has_command(const std::string& name);

}  // namespace

namespace {

// One arm as the monitor sees it: its series, commands and estimate, from samples of its robot id.
struct ArmWatch {
  explicit ArmWatch(SeriesBuilder::TipOf tip) : sb(std::move(tip)) {}
  uint32_t robot = 1;
  fs::path dir;  // its files: the run's folder for one arm, DIR/armR for several
  SeriesBuilder sb;
  std::ofstream cmds;
  uint64_t commands = 0, truth_seen = 0;
  int64_t first_ns = 0, last_ns = 0;  // when the plant wrote the first and the last step seen (source timestamps)
  bool done = false;                  // its plant, controller (and rls) have finished
  bool has_estimate = false;
  double theta[5] = {0, 0, 0, 0, 0};
  double covariance[25] = {};
  uint64_t estimate_updates = 0;
};

// The JSON of one arm's latency file for run_stats.json ({} if none).
nlohmann::ordered_json latency_object(const LatencyStats& l) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  if (l.samples > 0) j = nlohmann::ordered_json::parse(latency_json(l));
  return j;
}

}  // namespace

RunResult run_scenario(const RunOptions& o) {
  RunResult res;
  fs::path dir;
  bool started = false;  // components were started: a measures.json is written whatever happens
  DomainLock domain_lock;
  const uint32_t n_arms = o.arms;
  try {
    install_stop_handlers();
    if (n_arms < 1 || n_arms > kMaxArms)
      throw std::invalid_argument("--arms must be in [1, " + std::to_string(kMaxArms) + "] (got " + std::to_string(n_arms) + ")");
    // The security folder's permissions grant the default partition only, which robot 1 alone uses.
    if (n_arms > 1 && !o.security_dir.empty())
      throw std::invalid_argument("--security with --arms " + std::to_string(n_arms) +
                                  ": the permissions grant the default DDS partition only (robot 1's); one arm a secured run");
    dir = fs::path(o.out_dir);
    fs::create_directories(dir);
    const config::Scenario sc = scenario_named(o.scenario, default_arm());
    validate(sc, default_arm(), nullptr);
    double duration = sc.segment(sc.segment_size() - 1).t_end_s();

    config::DdsConfig dds;
    if (o.auto_domain) {
      res.domain_id = domain_lock.take_free(1, 230);
    } else {
      res.domain_id = o.domain_id;
      if (!domain_lock.take(o.domain_id))
        std::fprintf(stderr, "foresight run: warning: DDS domain %u is in use by another run (--domain forces it)\n",
                     o.domain_id);
    }
    dds.set_domain_id(res.domain_id);
    if (!o.security_dir.empty()) {
      dds.set_security_dir(fs::absolute(o.security_dir).string());
      security::cyclone_security_element(dds.security_dir(), "plant");  // refuses a folder init did not make, now
    }

    // Plant: the scenario's environment, made "true" by the offsets under test.
    config::PlantConfig plant = default_plant();
    *plant.mutable_dds() = dds;
    if (o.realtime) plant.mutable_runtime()->set_clock(config::REALTIME);
    plant.mutable_runtime()->set_duration_s(duration);
    *plant.mutable_environment() = sc.environment();
    plant.mutable_environment()->set_wall_x_m(sc.environment().wall_x_m() + o.wall_offset_m);
    plant.mutable_environment()->set_stiffness_n_m(sc.environment().stiffness_n_m() * o.stiffness_scale);
    for (int i = 0; i < 2; ++i)
      plant.mutable_friction()->set_static_nm(i, sc.static_friction_ratio() * plant.friction().kinetic_nm(i));
    plant.clear_start_tip_m();
    plant.add_start_tip_m(sc.start_m(0));
    plant.add_start_tip_m(sc.start_m(1));
    plant.clear_q0_rad();
    plant.clear_wait_for();
    // The run's own monitor is awaited through a command-line argument only (below), so that
    // `foresight launch DIR/launch.textproto` replays the run without it.
    for (const char* c : {"planner", "controller"}) plant.add_wait_for(c);
    const bool record = o.record && has_command("recorder");
    if (record) plant.add_wait_for("recorder");
    if (o.with_estimators) plant.add_wait_for("force");
    const bool with_rls = o.with_rls || o.with_estimators;  // both estimators run beside the loop
    if (with_rls) plant.add_wait_for("rls");
    if (o.with_nlp) plant.add_wait_for("nlp");
    ConfigSource plant_src("--plant-set", o.plant_overrides);
    if (!o.plant_overrides.empty()) merge_text("--plant-set", o.plant_overrides, &plant, &plant_src);
    validate(plant, o.plant_overrides.empty() ? nullptr : &plant_src);
    validate(sc, plant.arm(), nullptr);  // the arm a --plant-set gives must reach the scenario too
    duration = plant.runtime().duration_s();  // a --plant-set may change the run's length
    // Several arms start one after another (below), and each plant waits until all have.
    if (n_arms > 1) plant.mutable_runtime()->set_start_timeout_s(std::max(plant.runtime().start_timeout_s(), 10.0 * n_arms));
    // Every component knows the run's length: the RLS leaves the plant's final state out.
    auto same_run = [&](config::RuntimeConfig* rt) {
      rt->set_duration_s(duration);
      if (o.realtime) rt->set_clock(config::REALTIME);
    };

    config::PlannerConfig planner = default_planner();
    *planner.mutable_dds() = dds;
    planner.mutable_runtime()->set_duration_s(duration);
    if (o.realtime) planner.mutable_runtime()->set_clock(config::REALTIME);
    planner.clear_scenario();
    planner.set_scenario_file("scenario.textproto");
    ConfigSource planner_src("--planner-set", o.planner_overrides);
    if (!o.planner_overrides.empty()) merge_text("--planner-set", o.planner_overrides, &planner, &planner_src);
    validate(planner, o.planner_overrides.empty() ? nullptr : &planner_src);

    config::ControllerConfig ctrl = default_controller(o.controller);
    *ctrl.mutable_dds() = dds;
    if (o.realtime) ctrl.mutable_runtime()->set_clock(config::REALTIME);
    ctrl.mutable_runtime()->set_duration_s(duration);
    *ctrl.mutable_model_environment() = sc.environment();
    ctrl.set_use_filtered_force(o.with_estimators);
    ConfigSource ctrl_src("--controller-set", o.controller_overrides);
    if (!o.controller_overrides.empty()) merge_text("--controller-set", o.controller_overrides, &ctrl, &ctrl_src);
    validate(ctrl, o.controller_overrides.empty() ? nullptr : &ctrl_src);

    config::ForceEstimatorConfig fe = default_force_estimator();
    *fe.mutable_dds() = dds;
    same_run(fe.mutable_runtime());
    config::RlsConfig rls = default_rls();
    if (with_rls) {
      ConfigSource rls_src("rls settings", o.rls_overrides);
      if (!o.rls_overrides.empty()) merge_text("rls settings", o.rls_overrides, &rls, &rls_src);
      validate(rls, o.rls_overrides.empty() ? nullptr : &rls_src);
      *rls.mutable_dds() = dds;
      same_run(rls.mutable_runtime());
    }

    config::LaunchFile launch = default_launch();
    *launch.mutable_dds() = dds;
    launch.set_timeout_s(std::max(120.0, 60.0 * duration) * n_arms);
    const bool gateway = o.plant_kind == "gateway";
    if (o.plant_kind != "plant" && !gateway) throw std::invalid_argument("--plant must be plant or gateway (got '" + o.plant_kind + "')");

    // One arm: every component's configuration for robot `robot` in its folder; one arm's run keeps
    // them beside launch.textproto, several have one folder each (armR/), and every component is
    // named ROLE@R in the launch file (arm_component_name) with ROLE its Health key.
    std::vector<std::string> arm_dirs;  // relative to dir: "" or "armR/"
    auto add_arm = [&](uint32_t robot) {
      const std::string rel = n_arms == 1 ? std::string() : "arm" + std::to_string(robot) + "/";
      arm_dirs.push_back(rel);
      const fs::path adir = dir / rel;
      fs::create_directories(adir);
      auto add = [&](const char* kind, const std::string& file, const char* role) {
        auto* c = launch.add_component();
        c->set_kind(kind);
        c->set_config(rel + file);
        if (n_arms > 1) c->set_name(arm_component_name(role, robot));
        if (o.realtime && o.realtime_settings) *c->mutable_realtime() = realtime_plan(kind);
      };
      auto mine = [&](auto cfg) {  // the arm's copy of a configuration
        cfg.mutable_runtime()->set_robot_id(robot);
        return cfg;
      };
      const config::PlantConfig p = mine(plant);
      if (gateway) {
        // The emulated robot runs the plant's physics behind the wire protocol; the gateway is the plant.
        const uint32_t port = 20000 + 2 * o.domain_id + 500 * (robot - 1);
        config::EmulatorConfig emu = default_emulator();
        *emu.mutable_plant() = p;
        emu.mutable_plant()->clear_wait_for();
        emu.set_listen_port(port);
        emu.set_lockstep(!o.realtime);
        emu.set_idle_exit_s(1.0);
        config::GatewayConfig gw = default_gateway();
        *gw.mutable_runtime() = p.runtime();
        *gw.mutable_dds() = dds;
        gw.set_robot_address("127.0.0.1:" + std::to_string(port));
        gw.set_listen_port(port + 1);
        *gw.mutable_wait_for() = p.wait_for();
        write_file(adir / "emulator.textproto", to_text(emu));
        write_file(adir / "gateway.textproto", to_text(gw));
        add("emulator", "emulator.textproto", "emulator");
        add("gateway", "gateway.textproto", "plant");
      } else {
        add("plant", "plant.textproto", "plant");
      }
      add("planner", "planner.textproto", "planner");
      add("controller", "controller.textproto", "controller");
      if (o.with_estimators) {
        write_file(adir / "force.textproto", to_text(mine(fe)));
        add("force", "force.textproto", "force");
      }
      if (with_rls) {
        write_file(adir / "rls.textproto", to_text(mine(rls)));
        add("rls", "rls.textproto", "rls");
      }
      if (o.with_nlp) {
        // The NLP reads the controller's model and wall (its own nlp block), out of the loop.
        config::ControllerConfig nlp = mine(ctrl);
        nlp.set_use_filtered_force(true);
        write_file(adir / "nlp.textproto", to_text(nlp));
        add("nlp", "nlp.textproto", "nlp");
      }
      write_file(adir / "scenario.textproto", to_text(sc));
      write_file(adir / "plant.textproto", to_text(p));
      write_file(adir / "planner.textproto", to_text(mine(planner)));
      write_file(adir / "controller.textproto", to_text(mine(ctrl)));
    };
    for (uint32_t r = 1; r <= n_arms; ++r) add_arm(r);
    if (record) {
      // One recorder for every arm: it records every topic and ends when every arm's plant has.
      config::RecorderConfig rec = default_recorder();
      *rec.mutable_dds() = dds;
      same_run(rec.mutable_runtime());  // its clock goes into the recording's metadata
      rec.set_out_file("run.mcap");
      write_file(dir / "recorder.textproto", to_text(rec));
      auto* c = launch.add_component();
      c->set_kind("recorder");
      c->set_config("recorder.textproto");
      if (o.realtime && o.realtime_settings) *c->mutable_realtime() = realtime_plan("recorder");
      for (const char* f : {"launch", "plant", "planner", "controller", "scenario"}) {
        const fs::path file = std::string(f) == "launch" ? dir / "launch.textproto" : dir / arm_dirs[0] / (std::string(f) + ".textproto");
        c->add_args("--meta");
        c->add_args(std::string(f) + "=" + file.string());
      }
      if (n_arms > 1) {
        std::string robots;
        for (uint32_t r = 1; r <= n_arms; ++r) robots += (r == 1 ? "" : ",") + std::to_string(r);
        c->add_args("--robots");
        c->add_args(robots);
      }
      c->add_args("--out");
      c->add_args((dir / "run.mcap").string());
    }
    if (launch.component_size() + 1 > kMaxParticipantsPerHost)
      throw std::invalid_argument("--arms " + std::to_string(n_arms) + " makes " + std::to_string(launch.component_size() + 1) +
                                  " processes on one DDS domain; at most " + std::to_string(kMaxParticipantsPerHost) +
                                  " fit on one host (fewer arms, or --no-record / --no-estimators)");
    if (n_arms > 1) write_file(dir / "scenario.textproto", to_text(sc));
    write_file(dir / "launch.textproto", to_text(launch));
    if (launch.component_size() > kLaunchComponentsMax)
      std::fprintf(stderr, "foresight run: warning: launch.textproto lists %d components; `foresight launch` takes "
                   "at most %d, so this run cannot be replayed from it\n", launch.component_size(), kLaunchComponentsMax);
    if (o.configs_only) {
      res.ok = true;
      return res;
    }

    // The monitor joins the run as a component of every arm: each plant waits for it, so it misses nothing.
    Node mon("monitor", plant.runtime(), dds);
    std::vector<uint32_t> robots;
    for (uint32_t r = 1; r <= n_arms; ++r) robots.push_back(r);
    mon.serve_robots(robots);
    const auto& p = mon.participant();
    dds::Reader<foresight_msg_PlantTruth> tr_r(p);
    dds::Reader<foresight_msg_Reference> ref_r(p);
    dds::Reader<foresight_msg_ControllerStatus> st_r(p);
    dds::Reader<foresight_msg_JointTorqueCommand> cmd_r(p);
    dds::Reader<foresight_msg_ParameterEstimate> est_r(p);
    // Without truth (the gateway), the series comes from the measured joints and force; with it,
    // those readers would only cost every step two more datagrams and wakeups.
    const bool truth = o.plant_kind != "gateway";
    std::optional<dds::Reader<foresight_msg_JointState>> js_r;
    std::optional<dds::Reader<foresight_msg_RawWrench>> raw_r;
    std::optional<dds::Reader<foresight_msg_FilteredWrench>> filt_r;  // measured force: filtered, else raw
    if (!truth) {
      js_r.emplace(p);
      raw_r.emplace(p);
      if (o.with_estimators) filt_r.emplace(p);
    }
    // Its one-writer checks run when a reader's matched writers change.
    std::atomic<bool> cmd_changed{false}, tr_changed{false}, ref_changed{false};
    cmd_r.watch_writers(&cmd_changed);
    tr_r.watch_writers(&tr_changed);
    ref_r.watch_writers(&ref_changed);
    // Only Health wakes the monitor; it drains its data readers every kDrainPeriod instead of
    // waking for each of the ~7 samples a step brings (it is off the loop's critical path, and
    // the readers keep every sample; docs/design.md §1.5).
    dds::WaitSet ws(p);
    ws.attach(mon.health_reader());
    StopWake wake(&ws);

    const SeriesBuilder::TipOf tip = rec::arm_tip(plant.arm());
    std::vector<std::unique_ptr<ArmWatch>> arms;
    for (uint32_t r = 1; r <= n_arms; ++r) {
      arms.push_back(std::make_unique<ArmWatch>(tip));
      ArmWatch& a = *arms.back();
      a.robot = r;
      a.dir = dir / arm_dirs[r - 1];
      fs::remove(a.dir / "latency.json");
      a.cmds.open(a.dir / "commands.csv");
      a.cmds << "seq,tau1_nm,tau2_nm\n";
    }
    // The arm a sample belongs to; nullptr for a robot id that is no arm of this run (ignored).
    auto arm_of = [&](uint32_t robot) -> ArmWatch* {
      return robot >= 1 && robot <= n_arms ? arms[robot - 1].get() : nullptr;
    };

    ProcessGroup group(launch_env(dds));
    started = true;
    // Until the run ends and says otherwise, the folder says it is not complete (even if killed).
    write_file(dir / "measures.json", "{\n  \"complete\": false,\n  \"reason\": \"the run was killed before it ended\"\n}\n");
    auto start = [&](const config::ComponentLaunch& c) {
      ChildSpec spec = child_for(launch, c, dir.string());
      if (c.kind() == "plant" || c.kind() == "gateway") {
        spec.argv.insert(spec.argv.end(), {"--wait-for", "monitor"});  // discovery of the monitor
        const fs::path cfg_dir = fs::path(c.config()).parent_path();
        spec.env[kLatencyFileEnv] = (dir / cfg_dir / "latency.json").string();
      }
      group.start(spec);
    };
    if (n_arms == 1) {
      for (const auto& c : launch.component()) start(c);
    } else {
      // Several arms start one after another, each once the previous one's processes are READY, so
      // that discovery meets a few new participants at a time: 81 processes started at once on 2
      // cores left writers blocked (dds_write timed out) on readers that had not yet discovered them.
      for (const auto& c : launch.component())
        if (component_name(c).find('@') == std::string::npos) start(c);  // the recorder
      dds::WaitSet ready_ws(p);
      ready_ws.attach(mon.health_reader());
      StopWake ready_wake(&ready_ws);
      for (uint32_t r = 1; r <= n_arms && !stop_requested(); ++r) {
        const std::string tag = "@" + std::to_string(r);
        std::vector<std::string> roles;
        for (const auto& c : launch.component()) {
          const std::string name = component_name(c);
          if (name.size() <= tag.size() || name.compare(name.size() - tag.size(), tag.size(), tag) != 0) continue;
          start(c);
          if (c.kind() != "emulator") roles.push_back(name.substr(0, name.size() - tag.size()));  // no Health
        }
        const int64_t until = steady_now_ns() + static_cast<int64_t>(plant.runtime().start_timeout_s() * 1e9);
        auto all_ready = [&] {
          for (const auto& role : roles)
            if (mon.state_of(role, r) < LifeState::kReady) return false;
          return true;
        };
        while (r < n_arms && !all_ready() && steady_now_ns() < until && !stop_requested()) ready_ws.wait(DDS_MSECS(50));
      }
    }
    // Every plant waits for the monitor: with several arms, they all take their first step together.
    mon.publish_health(LifeState::kReady);

    std::string conflict;  // set by the watcher: a second writer of a single-writer topic
    std::atomic<bool> group_done{false};
    const uint64_t total = static_cast<uint64_t>(std::llround(duration / plant.runtime().control_period_s()));
    auto on_command = [&](const foresight_msg_JointTorqueCommand& s) {
      ArmWatch* a = arm_of(s.robot_id);
      if (!a) return;
      a->sb.on_command(s);
      // An answer to the plant's final state moves nothing; whether it is sent at all is a race.
      if (s.seq >= total) return;
      char line[128];
      std::snprintf(line, sizeof line, "%llu,%a,%a\n", static_cast<unsigned long long>(s.seq), s.tau_nm[0], s.tau_nm[1]);
      a->cmds << line;  // hex floats: the exact bits, for bit-identical comparisons
      ++a->commands;
    };
    auto on_estimate = [&](const foresight_msg_ParameterEstimate& e) {
      ArmWatch* a = arm_of(e.robot_id);
      if (!a) return;
      a->has_estimate = true;
      std::copy_n(e.theta, 5, a->theta);
      std::copy_n(e.covariance, 25, a->covariance);
      a->estimate_updates = e.updates;
    };
    // The rate comes from the plant's own write times (the samples' source timestamps), not from
    // when the monitor took them: a monitor behind many arms takes in bursts.
    auto on_truth = [&](const foresight_msg_PlantTruth& s, const dds_sample_info_t& info) {
      ArmWatch* a = arm_of(s.robot_id);
      if (!a || !info.valid_data) return;
      a->sb.on_truth(s);
      a->truth_seen = std::max(a->truth_seen, s.seq);
      a->first_ns = a->first_ns == 0 ? info.source_timestamp : std::min(a->first_ns, info.source_timestamp);
      a->last_ns = std::max(a->last_ns, info.source_timestamp);
    };
    auto drain = [&] {
      tr_r.take_each_with_info(on_truth);
      ref_r.take_each([&](const foresight_msg_Reference& s) { if (ArmWatch* a = arm_of(s.robot_id)) a->sb.on_reference(s); });
      st_r.take_each([&](const foresight_msg_ControllerStatus& s) { if (ArmWatch* a = arm_of(s.robot_id)) a->sb.on_status(s); });
      if (js_r) js_r->take_each([&](const foresight_msg_JointState& s) { if (ArmWatch* a = arm_of(s.robot_id)) a->sb.on_joint_state(s); });
      if (raw_r) raw_r->take_each([&](const foresight_msg_RawWrench& s) { if (ArmWatch* a = arm_of(s.robot_id)) a->sb.on_raw_wrench(s); });
      if (filt_r) filt_r->take_each([&](const foresight_msg_FilteredWrench& s) { if (ArmWatch* a = arm_of(s.robot_id)) a->sb.on_filtered_wrench(s); });
      cmd_r.take_each(on_command);
      est_r.take_each(on_estimate);
    };
    std::thread watcher([&] {
      Progress bar("run " + o.controller + (n_arms > 1 ? " x" + std::to_string(n_arms) + " arms" : ""),
                   static_cast<double>(total * n_arms), o.progress);
      while (!group_done.load() && !stop_requested()) {
        ws.wait(kDrainPeriod);
        drain();
        mon.drain_health();
        // A second controller, plant or planner of an arm on the domain corrupts the run: stop it at
        // once. (The components check their own inputs too; this covers the topics the monitor reads.)
        for (auto [reader, changed, topic] : {std::tuple{cmd_r.get(), &cmd_changed, "foresight/joint_torque_command"},
                                              std::tuple{tr_r.get(), &tr_changed, "foresight/plant_truth"},
                                              std::tuple{ref_r.get(), &ref_changed, "foresight/reference"}}) {
          if (!changed->exchange(false) || !conflict.empty()) continue;
          for (uint32_t r = 1; r <= n_arms && conflict.empty(); ++r) {
            const std::string why = dds::second_writer(reader, topic, r);
            if (why.empty()) continue;
            conflict = why;
            std::fprintf(stderr, "foresight run: %s; stopping the run\n", why.c_str());
            kill(getpid(), SIGTERM);  // the launcher stops every component on a stop request
          }
        }
        if (!conflict.empty()) break;
        uint64_t seen = 0;
        bool any_failed = false, all_done = true;
        for (auto& a : arms) {
          seen += a->truth_seen;
          const LifeState ps = mon.state_of("plant", a->robot);
          any_failed = any_failed || ps == LifeState::kFailed;
          // Done when the plant's last step is in and the controller has published its last status.
          // With the RLS running, its final estimate (written before its FINISHED) is part of the run.
          a->done = ps == LifeState::kFinished && a->truth_seen >= mon.last_seq_of("plant", a->robot) &&
                    mon.state_of("controller", a->robot) >= LifeState::kFinished &&
                    (!with_rls || mon.state_of("rls", a->robot) >= LifeState::kFinished);
          all_done = all_done && a->done;
        }
        bar.update(static_cast<double>(seen));
        if (any_failed || all_done) break;
      }
      // Samples written just before a FINISHED may still be in flight on other writers.
      for (int i = 0; i < 3; ++i) {
        ws.wait(DDS_MSECS(50));
        drain();
      }
      bar.finish();
      mon.publish_health(LifeState::kFinished);
    });
    const bool ok = group.wait_all(launch.timeout_s());
    group_done.store(true);
    watcher.join();
    {
      // What a step costs: CPU per step of every process (the loop's budget is one period per core).
      rusage self{};
      getrusage(RUSAGE_SELF, &self);
      const double steps = static_cast<double>(std::max<uint64_t>(1, total * n_arms));
      double sum_s = static_cast<double>(self.ru_utime.tv_sec + self.ru_stime.tv_sec) +
                     1e-6 * static_cast<double>(self.ru_utime.tv_usec + self.ru_stime.tv_usec);
      std::string line = "monitor " + std::to_string(static_cast<int>(sum_s / steps * 1e6)) + " us";
      std::map<std::string, double> by_role;  // several arms: summed over the arms, per arm step
      for (const auto& r : group.results()) {
        sum_s += r.cpu_s;
        by_role[n_arms > 1 ? r.name.substr(0, r.name.rfind('@')) : r.name] += r.cpu_s;
      }
      for (const auto& [role, cpu_s] : by_role) line += ", " + role + " " + std::to_string(static_cast<int>(cpu_s / steps * 1e6)) + " us";
      std::fprintf(stderr, "foresight run: CPU per %sstep: %s; sum %.2f ms\n", n_arms > 1 ? "arm " : "", line.c_str(),
                   sum_s / steps * 1e3);
    }

    // Each arm's series, measures and files; the run's first arm is the run's result.
    std::string first_failed = mon.first_failure();
    nlohmann::ordered_json stats;
    nlohmann::ordered_json arm_stats = nlohmann::ordered_json::array();
    int64_t t0 = 0, t1 = 0;
    uint64_t steps_all = 0;
    for (auto& ap : arms) {
      ArmWatch& a = *ap;
      a.cmds.close();
      ArmResult ar;
      ar.robot_id = a.robot;
      ar.series = a.sb.series();
      ar.series.deadline_misses = mon.deadline_misses_seen(a.robot);
      ar.commands = a.commands;
      ar.has_estimate = a.has_estimate;
      std::copy_n(a.theta, 5, ar.theta);
      std::copy_n(a.covariance, 25, ar.covariance);
      ar.estimate_updates = a.estimate_updates;
      if (a.last_ns > a.first_ns && a.truth_seen > 0)
        ar.steps_per_s = static_cast<double>(a.truth_seen) / (static_cast<double>(a.last_ns - a.first_ns) * 1e-9);
      if (a.first_ns > 0) {
        t0 = t0 == 0 ? a.first_ns : std::min(t0, a.first_ns);
        t1 = std::max(t1, a.last_ns);
        steps_all += a.truth_seen;
      }
      ar.latency = read_latency(a.dir / "latency.json");
      ar.ok = ok && (o.realtime ? ar.series.size() > 0 : ar.series.size() >= total);
      res.arms.push_back(std::move(ar));
    }
    res.series_deadline_misses = mon.deadline_misses_seen();
    for (auto& ar : res.arms) {
      ar.measures = compute_measures(ar.series);
      if (!o.realtime) ar.lockstep_latency = ar.latency, ar.latency = {};  // lockstep: a figure of run_stats only
      nlohmann::ordered_json j;
      j["robot_id"] = ar.robot_id;
      j["steps"] = ar.series.size();
      j["lockstep_steps_per_s"] = ar.steps_per_s;
      j["loop_latency"] = latency_object(o.realtime ? ar.latency : ar.lockstep_latency);
      arm_stats.push_back(j);
    }
    const ArmResult& first = res.arms.front();
    res.series = first.series;
    res.measures = first.measures;
    res.commands = first.commands;
    res.steps_per_s = first.steps_per_s;
    res.has_estimate = first.has_estimate;
    std::copy_n(first.theta, 5, res.theta);
    std::copy_n(first.covariance, 25, res.covariance);
    res.estimate_updates = first.estimate_updates;
    res.latency = first.latency;
    if (t1 > t0) res.steps_per_s_total = static_cast<double>(steps_all) / (static_cast<double>(t1 - t0) * 1e-9);
    stats["steps"] = res.series.size();
    stats["lockstep_steps_per_s"] = res.steps_per_s;
    if (n_arms > 1) {
      stats["arms"] = n_arms;
      stats["lockstep_steps_per_s_total"] = res.steps_per_s_total;
      stats["per_arm"] = arm_stats;
    } else {
      stats["loop_latency"] = arm_stats[0]["loop_latency"];
    }
    write_file(dir / "run_stats.json", stats.dump(2) + "\n");
    auto write_series = [](const fs::path& path, const RunSeries& s) {
      std::ofstream f(path);
      f << "t_s,x_m,y_m,fn_n,xd_m,yd_m,fd_n,step_us\n";
      for (size_t i = 0; i < s.size(); ++i) {
        f << s.t_s[i] << ',' << s.x_m[i] << ',' << s.y_m[i] << ',' << s.fn_n[i] << ',' << s.xd_m[i] << ','
          << s.yd_m[i] << ',' << s.fd_n[i] << ',' << (i < s.step_us.size() ? s.step_us[i] : 0.0) << '\n';
      }
    };
    for (size_t i = 0; i < res.arms.size(); ++i) write_series(arms[i]->dir / "series.csv", res.arms[i].series);
    // Real time may drop steps that no controller answered in time; lockstep must have them all.
    res.ok = ok && std::all_of(res.arms.begin(), res.arms.end(), [](const ArmResult& a) { return a.ok; });
    if (!conflict.empty()) {
      res.ok = false;
      res.error = conflict;
    } else if (!ok) {
      res.error = stop_requested()       ? "the run was stopped"
                  : !first_failed.empty() ? first_failed
                                          : "a component failed or the run timed out (see the log above)";
    } else if (!res.ok) {
      for (const auto& a : res.arms)
        if (!a.ok) {
          res.error = (n_arms > 1 ? "arm " + std::to_string(a.robot_id) + ": " : std::string()) + "the run ended with " +
                      std::to_string(a.series.size()) + " of " + std::to_string(total) + " steps";
          break;
        }
    }
    if (n_arms == 1) {
      write_file(dir / "measures.json", measures_file(res.measures, res.ok, res.error, res.latency));
    } else {
      for (const auto& a : res.arms) {
        const std::string why = a.ok ? "" : res.error.empty() ? "the arm's run is incomplete" : res.error;
        write_file(dir / arm_dirs[a.robot_id - 1] / "measures.json", measures_file(a.measures, a.ok && res.ok, why, a.latency));
      }
      write_file(dir / "measures.json", arms_measures_file(res, res.ok, res.error));
    }
  } catch (const std::exception& e) {
    res.ok = false;
    res.error = e.what();
    // A run that got as far as starting components leaves a record saying it is not complete.
    if (started) {
      try {
        write_file(dir / "measures.json", measures_file(res.measures, false, res.error));
      } catch (const std::exception&) {
      }
    }
  }
  return res;
}

namespace cmd {

int run(int argc, char** argv) {
  CLI::App app{"Run a scenario in lockstep with every component its own process; writes DIR/measures.json."};
  RunOptions o;
  o.out_dir = "";
  app.add_option("--scenario", o.scenario, "built-in scenario name (thesis), or a Scenario textproto: a path, or a file name\n"
                 "in the program's scenarios folder (<prefix>/share/foresight/scenarios)")->capture_default_str();
  std::string kinds;
  for (const auto& k : mpc::controller_kind_names()) kinds += (kinds.empty() ? "" : ", ") + k;
  app.add_option("--controller", o.controller, "controller kind: " + kinds)->capture_default_str();
  app.footer("Controller kinds:\n" + mpc::controller_kinds_help());
  app.add_option("--out", o.out_dir, "output folder")->required();
  auto* domain = app.add_option("--domain", o.domain_id, "DDS domain id (0-230); default: a free one, held by a lock file")
                     ->check(CLI::Range(0, 230));
  app.add_option("--wall-offset", o.wall_offset_m, "true wall this far beyond the controller's belief, m");
  app.add_option("--stiffness-scale", o.stiffness_scale, "true contact stiffness as a multiple of the scenario's");
  app.add_option("--plant-set", o.plant_overrides, "PlantConfig text merged over the generated plant config");
  app.add_option("--controller-set", o.controller_overrides, "ControllerConfig text merged over the generated one");
  app.add_flag("--realtime", o.realtime,
               "real-time clock instead of lockstep (deadline misses and the sensor -> command latency are measured); "
               "the loop runs SCHED_FIFO with memory locked (launch.textproto lists each component's settings)");
  bool no_rt_settings = false;
  app.add_flag("--no-realtime-settings", no_rt_settings,
               "with --realtime: every component under the normal scheduler, any CPU, no mlockall");
  bool no_estimators = false, estimators = false;
  app.add_flag("--estimators", estimators, "run the force and RLS estimators (the default); the controller reads the filtered force");
  app.add_flag("--no-estimators", no_estimators,
               "no force or RLS estimator: the controller reads the raw, biased force (empi refuses it)");
  app.add_option("--security", o.security_dir, "DDS Security on, with the folder `foresight security init` made");
  app.add_flag("--nlp", o.with_nlp, "run the full-horizon NLP (foresight nlp) beside the loop; it publishes NlpSolution");
  app.add_option("--arms", o.arms, "independent arms on the one DDS domain (robot ids 1..N), each with its own plant, "
                 "planner, estimators and controller processes; DIR/armR/ holds each arm's files")
      ->check(CLI::Range(1u, kMaxArms));
  app.add_option("--plant", o.plant_kind, "plant: the sim plant; gateway: the emulated robot behind the gateway")
      ->capture_default_str();
  bool no_record = false, quiet = false;
  app.add_flag("--no-record", no_record, "do not record the topics to DIR/run.mcap");
  app.add_flag("--quiet", quiet, "no progress bar");
  app.add_flag("--configs-only", o.configs_only,
               "write DIR's configurations and launch.textproto and start nothing (`foresight launch` runs them)");
  CLI11_PARSE(app, argc, argv);
  o.record = !no_record;
  o.realtime_settings = !no_rt_settings;
  o.with_estimators = !no_estimators;
  o.progress = !quiet;
  o.auto_domain = domain->count() == 0;
  if (o.realtime && !o.configs_only)
    for (const std::string& n : realtime_host_notes()) std::fprintf(stderr, "foresight run: real time: note: %s\n", n.c_str());
  const RunResult r = run_scenario(o);
  if (o.configs_only) {
    if (!r.ok) {
      std::fprintf(stderr, "foresight run: %s\n", r.error.c_str());
      return 1;
    }
    std::fprintf(stderr, "foresight run: wrote %s; start it with `foresight launch %s/launch.textproto`\n",
                 o.out_dir.c_str(), o.out_dir.c_str());
    return 0;
  }
  std::printf("%s", o.arms > 1 && !r.arms.empty() ? arms_measures_file(r, r.ok, r.error).c_str()
                                                  : measures_file(r.measures, r.ok, r.error, r.latency).c_str());
  if (!r.ok) {
    std::fprintf(stderr, "foresight run: %s\n", r.error.c_str());
    return 1;
  }
  if (o.arms > 1)
    std::fprintf(stderr, "foresight run: %u arms of %zu steps, %.0f steps/s in all (%.0f per arm); measures in %s/measures.json\n",
                 o.arms, r.series.size(), r.steps_per_s_total, r.steps_per_s_total / o.arms, o.out_dir.c_str());
  else
    std::fprintf(stderr, "foresight run: %zu steps; measures in %s/measures.json\n", r.series.size(), o.out_dir.c_str());
  if (o.realtime)
    std::fprintf(stderr,
                 "foresight run: real time: %llu deadline misses of %zu steps (%.2f %%); sensor -> command latency "
                 "p50 %.1f us, p99 %.1f us, max %.1f us (late answers included: %llu; never answered: %llu)\n",
                 static_cast<unsigned long long>(r.measures.deadline_misses), r.series.size(),
                 r.series.size() ? 100.0 * static_cast<double>(r.measures.deadline_misses) / static_cast<double>(r.series.size()) : 0.0,
                 r.latency.p50_us, r.latency.p99_us, r.latency.max_us, static_cast<unsigned long long>(r.latency.late),
                 static_cast<unsigned long long>(r.latency.unanswered));
  return 0;
}

}  // namespace cmd

namespace {
bool has_command(const std::string& name) { return cmd::has(name); }
}  // namespace

}  // namespace foresight
