#include "run_report.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <sys/resource.h>

#include <nlohmann/json.hpp>

#include "config.h"
#include "estimator/estimator_config.h"
#include "estimator/rls.h"
#include "runtime.h"
#include "series.h"

namespace foresight {

namespace fs = std::filesystem;

void write_run_file(const fs::path& p, const std::string& text) {
  errno = 0;
  std::ofstream f(p);
  if (f) f << text;
  if (f) f.close();
  if (!f) {
    const int e = errno;
    throw std::runtime_error(p.string() + ": cannot be written" + (e ? std::string(" (") + std::strerror(e) + ")" : std::string()) +
                             (e == ENOSPC ? ": the disk is full; free space or choose another --out" : ""));
  }
}

std::string measures_file(const Measures& m, bool complete, const std::string& reason, const LatencyStats& lat) {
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

namespace {

// Writes a file of the report; a failure is noted in *failure (the first only) instead of thrown, so
// that a run whose files cannot be written still says why it failed first, then which file is missing.
void write_file(const fs::path& p, const std::string& text, std::string* failure) {
  try {
    write_run_file(p, text);
  } catch (const std::exception& e) {
    if (failure->empty()) *failure = e.what();
  }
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
    s.watchdog_held = j.value("watchdog_held_periods", int64_t{-1});  // a gateway's (gateway/gateway_node.cpp)
    s.watchdog_zeroed = j.value("watchdog_zeroed_periods", int64_t{-1});
    s.watchdog_longest_gap = j.value("watchdog_longest_gap_periods", int64_t{-1});
  } catch (const std::exception& e) {
    std::fprintf(stderr, "foresight run: %s is not a latency file (%s); no latency reported\n", p.string().c_str(), e.what());
    return {};
  }
  return s;
}

// The JSON of one arm's latency file for run_stats.json ({} if none).
nlohmann::ordered_json latency_object(const LatencyStats& l) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  if (l.samples > 0) j = nlohmann::ordered_json::parse(latency_json(l));
  return j;
}

// What a step costs: CPU per step of every process (the loop's budget is one period per core), on stderr.
void report_cpu(const RunWatch& w, uint64_t steps_per_arm, uint32_t n_arms) {
  rusage self{};
  getrusage(RUSAGE_SELF, &self);
  const double steps = static_cast<double>(std::max<uint64_t>(1, steps_per_arm * n_arms));
  double sum_s = static_cast<double>(self.ru_utime.tv_sec + self.ru_stime.tv_sec) +
                 1e-6 * static_cast<double>(self.ru_utime.tv_usec + self.ru_stime.tv_usec);
  std::string line = "monitor " + std::to_string(static_cast<int>(sum_s / steps * 1e6)) + " us";
  std::map<std::string, double> by_role;  // several arms: summed over the arms, per arm step
  for (const auto& r : w.processes) {
    sum_s += r.cpu_s;
    by_role[n_arms > 1 ? r.name.substr(0, r.name.rfind('@')) : r.name] += r.cpu_s;
  }
  for (const auto& [role, cpu_s] : by_role) line += ", " + role + " " + std::to_string(static_cast<int>(cpu_s / steps * 1e6)) + " us";
  std::fprintf(stderr, "foresight run: CPU per %sstep: %s; sum %.2f ms\n", n_arms > 1 ? "arm " : "", line.c_str(),
               sum_s / steps * 1e3);
}


// Each arm's final RLS estimate and its status (estimator/rls.h rls_convergence, the rule the
// estimator's own Health message states), on stderr: a run never ends on an estimate that has not
// converged without a word.
void report_estimates(const RunPlan& plan, const RunResult& res) {
  config::RlsConfig rls = default_rls();
  for (const auto& [path, text] : plan.files)
    if (path == plan.arm_dirs[0] + "rls.textproto") merge_text(path, text, &rls);
  const estimator::RlsModel m = estimator::make_rls_model(rls);
  for (const auto& a : res.arms) {
    if (!a.has_estimate) continue;
    estimator::Vec5 theta;
    estimator::Mat5 p;
    for (int i = 0; i < 5; ++i) {
      theta[i] = a.theta[i];
      for (int j = 0; j < 5; ++j) p(i, j) = a.covariance[5 * i + j];
    }
    const std::string arm = res.arms.size() > 1 ? "arm " + std::to_string(a.robot_id) + ": " : "";
    std::fprintf(stderr, "foresight run: %sRLS estimate theta = %.4g %.4g %.4g %.4g %.4g after %llu updates: %s\n",
                 arm.c_str(), a.theta[0], a.theta[1], a.theta[2], a.theta[3], a.theta[4],
                 static_cast<unsigned long long>(a.estimate_updates),
                 estimator::rls_convergence(m, theta, p, a.estimate_updates).detail.c_str());
  }
}

}  // namespace

RunResult report_run(const RunPlan& plan, const RunOptions& o, const fs::path& dir, RunWatch w) {
  const uint32_t n_arms = o.arms;
  const uint64_t total = plan.steps;
  const bool ok = w.ok;
  std::string write_failure = w.write_error;
  report_cpu(w, total, n_arms);

  // Each arm's series, measures and files; the run's first arm is the run's result.
  RunResult res;
  nlohmann::ordered_json stats;
  nlohmann::ordered_json arm_stats = nlohmann::ordered_json::array();
  int64_t t0 = 0, t1 = 0;
  uint64_t steps_all = 0;
  for (ArmSeen& a : w.arms) {
    ArmResult ar;
    ar.robot_id = a.robot_id;
    ar.series = std::move(a.series);
    ar.series.deadline_misses = a.deadline_misses;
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
    ar.latency = read_latency(dir / plan.arm_dirs[a.robot_id - 1] / "latency.json");
    // Every step of the plant is a row: a series that ends short of the last one (a monitor that
    // stopped early) lost its tail, counted, and the arm's run is not complete.
    const uint64_t tail = ok ? tail_lost(ar.series, total, plan.plant.runtime().control_period_s()) : 0;
    ar.series.lost_samples += tail;
    ar.tail_lost = tail;
    ar.ok = ok && tail == 0 && (o.realtime ? ar.series.size() > 0 : ar.series.size() >= total);
    res.arms.push_back(std::move(ar));
  }
  res.series_deadline_misses = w.deadline_misses;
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
  write_file(dir / "run_stats.json", stats.dump(2) + "\n", &write_failure);
  for (const auto& a : res.arms)
    write_file(dir / plan.arm_dirs[a.robot_id - 1] / "series.csv", series_csv(a.series), &write_failure);
  // Real time may drop steps that no controller answered in time; lockstep must have them all.
  res.ok = ok && std::all_of(res.arms.begin(), res.arms.end(), [](const ArmResult& a) { return a.ok; });
  if (!w.conflict.empty()) {
    res.ok = false;
    res.error = w.conflict;
  } else if (!ok) {
    const std::string why = run_failure(w);
    res.error = stop_requested() ? "the run was stopped"
                : !why.empty()   ? why
                                 : "a component failed or the run timed out (see the log above)";
  } else if (!res.ok) {
    for (const auto& a : res.arms)
      if (!a.ok) {
        res.error = (n_arms > 1 ? "arm " + std::to_string(a.robot_id) + ": " : std::string()) + "the run ended with " +
                    std::to_string(a.series.size()) + " of " + std::to_string(total + 1) + " steps";
        if (a.tail_lost > 0 && !a.series.t_s.empty())
          res.error += "; the monitor's series ends at " + std::to_string(a.series.t_s.back()) + " s, the last " +
                       std::to_string(a.tail_lost) + " steps lost (counted in lost_samples)";
        break;
      }
  }
  // A file that could not be written (a full disk) fails the run, after the reason it failed for.
  if (!write_failure.empty()) {
    res.ok = false;
    res.error = res.error.empty() ? write_failure : res.error + "; and " + write_failure;
  }
  if (n_arms == 1) {
    write_run_file(dir / "measures.json", measures_file(res.measures, res.ok, res.error, res.latency));
  } else {
    const std::string before = write_failure;
    for (const auto& a : res.arms) {
      const std::string why = a.ok ? "" : res.error.empty() ? "the arm's run is incomplete" : res.error;
      write_file(dir / plan.arm_dirs[a.robot_id - 1] / "measures.json", measures_file(a.measures, a.ok && res.ok, why, a.latency),
                 &write_failure);
    }
    if (write_failure != before) {  // an arm's measures.json
      res.ok = false;
      res.error += (res.error.empty() ? "" : "; and ") + write_failure;
    }
    write_run_file(dir / "measures.json", arms_measures_file(res, res.ok, res.error));
  }
  report_estimates(plan, res);
  return res;
}

}  // namespace foresight
