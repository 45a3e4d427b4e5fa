#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "commands.h"
#include "component_kinds.h"
#include "config.h"
#include "data_paths.h"
#include "domain_lock.h"
#include "mpc/controller.h"
#include "planner/planner_config.h"
#include "plant/plant_config.h"
#include "realtime.h"
#include "run.h"
#include "run_monitor.h"
#include "run_plan.h"
#include "run_report.h"
#include "runtime.h"
#include "security.h"

namespace foresight {

namespace fs = std::filesystem;

namespace {

void write_file(const fs::path& p, const std::string& text) { write_run_file(p, text); }

config::Scenario scenario_named(const std::string& s, const config::ArmConfig& arm) {
  if (s == "thesis") return thesis_scenario();
  // A path, or a name in the scenarios folder of the installed program (or of the source tree).
  return load_scenario(require_data_file("scenarios", s), arm);
}

// Adds the bare thread's figures beside the run's in a plant's latency file (nothing if it wrote none).
void add_calibration(const fs::path& path, const WakeupCalibration& c) {
  std::ifstream in(path);
  if (!in) return;
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(in, nullptr, false);
  if (!j.is_object()) return;
  j["bare_thread_periods"] = c.periods;
  j["bare_thread_late_periods"] = c.late_full_period;
  j["bare_thread_wakeup_us_p99"] = c.p99_us;
  j["bare_thread_wakeup_us_max"] = c.max_us;
  write_run_file(path, j.dump(2) + "\n");
}

}  // namespace

RunResult run_scenario(const RunOptions& o) {
  RunResult res;
  fs::path dir;
  bool started = false;  // components were started: a measures.json is written whatever happens
  DomainLock domain_lock;
  try {
    install_stop_handlers();
    check_run_options(o);
    dir = fs::path(o.out_dir);
    fs::create_directories(dir);
    const config::Scenario sc = scenario_named(o.scenario, default_arm());
    validate(sc, default_arm(), nullptr);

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
      // A folder init did not make, or one changed since, is refused now, naming the file.
      for (const char* identity : {"plant", kMonitorIdentity}) security::verify_folder(dds.security_dir(), identity);
    }

    // 1. The plan: every configuration and the launch file, written into the run's folder.
    const RunPlan plan = plan_run(o, sc, dds);
    for (const auto& rel : plan.arm_dirs) fs::create_directories(dir / rel);
    for (const auto& [path, text] : plan.files) write_file(dir / path, text);
    if (plan.launch.component_size() > kLaunchComponentsMax)
      std::fprintf(stderr, "foresight run: warning: launch.textproto lists %d components; `foresight launch` takes "
                   "at most %d, so this run cannot be replayed from it\n", plan.launch.component_size(), kLaunchComponentsMax);
    if (o.configs_only) {
      res.ok = true;
      return res;
    }
    // The host's floor, measured in the same invocation: a bare thread at the plant's priority.
    WakeupCalibration cal;
    if (o.realtime && o.calibrate_s > 0) {
      const int64_t period_ns = static_cast<int64_t>(plan.plant.runtime().control_period_s() * 1e9 + 0.5);
      const uint32_t prio = o.realtime_settings ? realtime_plan("plant").fifo_priority() : 0;
      if (o.progress)
        std::fprintf(stderr, "foresight run: real time: calibrating: a bare thread (%s) woken every period for %.1f s\n",
                     prio > 0 ? ("SCHED_FIFO " + std::to_string(prio)).c_str() : "normal scheduler", o.calibrate_s);
      cal = calibrate_wakeups(period_ns, o.calibrate_s, prio);
      if (!cal.refused.empty()) std::fprintf(stderr, "foresight run: real time: calibration: %s\n", cal.refused.c_str());
    }
    // 2. The launch and the monitor; 3. the report.
    const uint32_t domain_id = res.domain_id;
    res = report_run(plan, o, dir, launch_and_watch(plan, o, dir, &started));
    res.domain_id = domain_id;
    res.calibration = cal;
    if (cal.periods > 0)
      for (const auto& rel : plan.arm_dirs) add_calibration(dir / rel / "latency.json", cal);
  } catch (const std::exception& e) {
    res.ok = false;
    res.error = e.what();
    // A run refused or failed leaves a record saying it is not complete, and why (a refused one too).
    if (!o.configs_only && !o.out_dir.empty()) {
      try {
        if (!started) fs::create_directories(o.out_dir);
        write_file(fs::path(o.out_dir) / "measures.json", measures_file(Measures{}, false, res.error));
      } catch (const std::exception& w) {
        res.error += std::string("; and ") + w.what();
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
  app.add_option("--calibrate-s", o.calibrate_s,
                 "with --realtime: first wake a bare SCHED_FIFO thread every period this long, s, and report its late "
                 "wakeups beside the run's misses (latency.json; 0: skip)")
      ->capture_default_str();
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
  app.add_option("--compose", o.compose,
                 "none: every component its own process (the default); loop: plant or gateway, force and controller "
                 "in one process (per arm); all: the planner and rls in it too. Every topic stays on DDS")
      ->capture_default_str();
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
  if (o.realtime && r.calibration.periods > 0)
    std::fprintf(stderr,
                 "foresight run: real time: beside those misses, a bare thread just before the run was woken a full "
                 "period late %llu times in %llu (%.2f %%; wakeup p99 %.1f us, max %.1f us)\n",
                 static_cast<unsigned long long>(r.calibration.late_full_period), static_cast<unsigned long long>(r.calibration.periods),
                 100.0 * static_cast<double>(r.calibration.late_full_period) / static_cast<double>(r.calibration.periods),
                 r.calibration.p99_us, r.calibration.max_us);
  return 0;
}

}  // namespace cmd

}  // namespace foresight
