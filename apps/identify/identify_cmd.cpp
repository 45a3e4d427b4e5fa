// `foresight identify`: the identification experiment of thesis §6.2.2 end to end, in one process
// (plant, stiffness controller, excitation, RLS: apps/identify/identify.h). Writes the identified θ in
// the controllers' format (ModelParams textproto: ControllerConfig.model.parameter_file), the
// convergence history θ(t) as CSV (over processes, from the run's recording of every estimate), and a
// gnuplot PNG of it; says whether the estimate converged (estimator/rls.h rls_convergence).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "apps/identify/identify.h"
#include "apps/run.h"
#include "config.h"
#include "plant/arm.h"
#include "recording.h"

namespace foresight::cmd {

namespace {

void write_file(const std::string& path, const std::string& text) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);  // --out may name a folder not made yet
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot be written");
  f << text;
  if (!f) throw std::runtime_error(path + ": write failed");
}

std::string csv(const estimator::IdentifyResult& r) {
  std::string s = "t_s,theta1,theta2,theta3,theta4,theta5,trace_p,updates\n";
  char line[256];
  for (const auto& h : r.history) {
    std::snprintf(line, sizeof line, "%.4f,%.8g,%.8g,%.8g,%.8g,%.8g,%.6g,%llu\n", h.t_s, h.theta[0], h.theta[1],
                  h.theta[2], h.theta[3], h.theta[4], h.trace_p, static_cast<unsigned long long>(h.updates));
    s += line;
  }
  return s;
}

// gnuplot script: θi(t)/truth, one panel per parameter, time on a log axis (the first second
// holds most of the convergence).
std::string gnuplot_script(const estimator::IdentifyResult& r, const std::string& csv_path, const std::string& png,
                           const std::string& title) {
  std::string s;
  s += "set terminal pngcairo size 1000,1100 font ',10'\nset output '" + png + "'\n";
  s += "set datafile separator ','\nset multiplot layout 5,1 title '" + title + "'\n";
  s += "set logscale x\nset xrange [0.01:*]\nset grid\nset key bottom right\n";
  const char* names[] = {"θ1 (kg·m²)", "θ2 (kg·m²)", "θ3 (kg·m²)", "θ4 (N·m)", "θ5 (N·m)"};
  for (int i = 0; i < 5; ++i) {
    char buf[512];
    const double t = r.truth[i];
    std::snprintf(buf, sizeof buf,
                  "set ylabel '%s'\nset yrange [%g:%g]\n%splot '%s' every ::1 using 1:%d with lines lw 2 title 'RLS', "
                  "%g with lines dt 2 lc rgb 'black' title 'plant truth', %g with lines dt 3 lc rgb 'red' title '±%s'"
                  ", %g with lines dt 3 lc rgb 'red' notitle\n",
                  names[i], t * (i == 4 ? 0.0 : 0.9), t * (i == 4 ? 2.0 : 1.1), i == 4 ? "set xlabel 'time (s)'\n" : "",
                  csv_path.c_str(), i + 2, t, t * (i == 4 ? 1.3 : 1.03), i == 4 ? "30 %" : "3 %",
                  t * (i == 4 ? 0.7 : 0.97));
    s += buf;
  }
  s += "unset multiplot\n";
  return s;
}

// θ(t) of a run over processes from its recording: every estimate the RLS published on a step of
// the log period (log_period_s), and the last one recorded.
std::vector<estimator::IdentifyRow> estimate_history(const std::string& mcap, const config::IdentifyConfig& cfg) {
  const rec::Recording rec = rec::read_recording_for("foresight identify", "reading", mcap, {"parameter_estimate"});
  const double period_s = cfg.plant().runtime().control_period_s();
  const uint64_t every = std::max<uint64_t>(1, static_cast<uint64_t>(std::llround(cfg.log_period_s() / period_s)));
  const rec::TopicInfo* topic = rec::find_topic("parameter_estimate");
  rec::Sample s(*topic);
  std::vector<estimator::IdentifyRow> rows;
  const foresight_msg_ParameterEstimate* last = nullptr;
  foresight_msg_ParameterEstimate final_est{};
  for (const auto& m : rec.messages) {
    if (rec.topic_of(m.channel_id) != topic->topic || !s.decode(m.data.data(), m.data.size())) continue;
    const auto& e = s.as<foresight_msg_ParameterEstimate>();
    final_est = e;
    last = &final_est;
    if (e.seq % every != 0 || (!rows.empty() && static_cast<double>(e.seq) * period_s <= rows.back().t_s)) continue;
    estimator::IdentifyRow row;
    row.t_s = static_cast<double>(e.seq) * period_s;
    for (int i = 0; i < 5; ++i) row.theta[i] = e.theta[i];
    for (int i = 0; i < 5; ++i) row.trace_p += e.covariance[6 * i];
    row.updates = e.updates;
    rows.push_back(row);
  }
  // The last estimate recorded closes the recorded history.
  if (last && (rows.empty() || static_cast<double>(last->seq) * period_s > rows.back().t_s)) {
    estimator::IdentifyRow row;
    row.t_s = static_cast<double>(last->seq) * period_s;
    for (int i = 0; i < 5; ++i) row.theta[i] = last->theta[i];
    for (int i = 0; i < 5; ++i) row.trace_p += last->covariance[6 * i];
    row.updates = last->updates;
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

int identify(int argc, char** argv) {
  CLI::App app{"Identification experiment (thesis §6.2.2, figure 6.4): the stiffness controller tracks a random "
               "Cartesian reference, RLS identifies θ1..θ5; writes them as a ModelParams textproto."};
  std::string out, config_path, csv_path, png_path;
  double duration_s = 0.0;
  int64_t seed = -1;
  bool no_effects = false;
  app.add_option("--out", out, "identified parameters (ModelParams textproto)")->required();
  app.add_option("--config", config_path, "IdentifyConfig textproto (default: 60 s, thesis plant, no wall)");
  app.add_option("--duration", duration_s, "excitation time, s (default 60)");
  app.add_option("--seed", seed, "seed of the excitation and of the plant's noise");
  app.add_option("--csv", csv_path, "θ(t) history (default: OUT.csv)");
  app.add_option("--png", png_path, "gnuplot figure of θ(t) (default: OUT.png; needs gnuplot)");
  app.add_flag("--no-sensor-effects", no_effects, "exact encoders, no amplifier, no force sensor");
  bool in_process = false;
  std::string run_dir;
  uint32_t domain = 0;
  app.add_flag("--in-process", in_process, "run plant, controller, excitation and RLS in this process (fast)");
  app.add_option("--run-dir", run_dir, "with processes: folder of the run's configs and logs (default: OUT.run)");
  app.add_option("--domain", domain, "with processes: DDS domain id");
  CLI11_PARSE(app, argc, argv);

  config::IdentifyConfig cfg = estimator::default_identify();
  if (!config_path.empty()) merge_file(config_path, &cfg);
  if (no_effects) cfg = estimator::without_sensor_effects(cfg);
  if (duration_s > 0) cfg.set_duration_s(duration_s);
  if (seed >= 0) {
    cfg.mutable_excitation()->set_seed(static_cast<uint64_t>(seed));
    cfg.mutable_plant()->set_seed(static_cast<uint64_t>(seed));
  }
  estimator::validate_identify(cfg);
  if (csv_path.empty()) csv_path = out + ".csv";
  if (png_path.empty()) png_path = out + ".png";

  estimator::IdentifyResult r;
  if (in_process) {
    r = estimator::run_identify(cfg);
  } else {
    // The experiment end to end: sim plant, planner (excitation), stiffness controller, the force
    // estimator and the RLS estimator, each its own process, in lockstep over DDS.
    RunOptions o;
    o.controller = "stiffness";
    o.out_dir = run_dir.empty() ? out + ".run" : run_dir;
    o.domain_id = domain;
    o.record = true;  // the recording holds every estimate: the θ(t) history
    o.with_estimators = true;  // force (contact trigger) and RLS processes, as in the thesis's set-up
    config::PlantConfig pc = cfg.plant();
    pc.mutable_runtime()->set_duration_s(cfg.duration_s());
    pc.clear_wait_for();
    pc.mutable_dds()->set_domain_id(domain);
    o.plant_overrides = to_text(pc);
    config::ControllerConfig cc = cfg.controller();
    cc.mutable_dds()->set_domain_id(domain);
    o.controller_overrides = to_text(cc);
    config::ExcitationConfig ex = cfg.excitation();
    ex.set_enabled(true);
    o.planner_overrides = "horizon_samples: 1\nexcitation {\n" + to_text(ex) + "}\n";
    o.rls_overrides = to_text(cfg.rls());
    const RunResult rr = run_scenario(o);
    if (!rr.ok) throw std::runtime_error("identification run failed: " + rr.error);
    if (!rr.has_estimate) throw std::runtime_error("identification run ended without a ParameterEstimate");
    for (int i = 0; i < 5; ++i) {
      r.theta[i] = rr.theta[i];
      for (int j = 0; j < 5; ++j) r.covariance(i, j) = rr.covariance[5 * i + j];
    }
    const plant::ArmParams truth = plant::arm_params(cfg.plant().arm());
    r.truth << truth.theta1_kgm2, truth.theta2_kgm2, truth.theta3_kgm2, cfg.plant().friction().kinetic_nm(0),
        cfg.plant().friction().kinetic_nm(1);
    r.updates = rr.estimate_updates;
    r.steps = rr.series.size();
    r.history = estimate_history(o.out_dir + "/run.mcap", cfg);
    if (r.history.empty()) throw std::runtime_error(o.out_dir + "/run.mcap: no ParameterEstimate recorded (the θ(t) history)");
    // The final estimate (the RLS publishes it as it finishes, after the recorder may have closed)
    // is the monitor's: it closes the history at the run's end, as in process.
    if (r.history.back().updates != r.updates && cfg.duration_s() > r.history.back().t_s)
      r.history.push_back({cfg.duration_s(), r.theta, r.covariance.trace(), r.updates});
    r.tip_min_m = {1e9, 1e9};
    r.tip_max_m = {-1e9, -1e9};
    double acc = 0;
    for (size_t i = 0; i < rr.series.size(); ++i) {
      const Eigen::Vector2d tip(rr.series.x_m[i], rr.series.y_m[i]);
      r.tip_min_m = r.tip_min_m.cwiseMin(tip);
      r.tip_max_m = r.tip_max_m.cwiseMax(tip);
      acc += (tip - Eigen::Vector2d(rr.series.xd_m[i], rr.series.yd_m[i])).squaredNorm();
      r.contact = r.contact || rr.series.fn_n[i] > 0;
    }
    r.tracking_rms_m = rr.series.size() ? std::sqrt(acc / static_cast<double>(rr.series.size())) : 0.0;
    r.convergence = estimator::rls_convergence(estimator::make_rls_model(cfg.rls()), r.theta, r.covariance, r.updates);
  }
  char how[256];
  std::snprintf(how, sizeof how, "foresight identify: %.1f s of excitation, seed %llu, sensor and actuator effects %s.",
                cfg.duration_s(), static_cast<unsigned long long>(cfg.excitation().seed()), no_effects ? "off" : "on");
  write_file(out, estimator::model_params_text(r, std::string(how) + " Estimator status: " + r.convergence.detail + "."));
  write_file(csv_path, csv(r));
  std::printf("identified after %.1f s (%llu updates of %llu steps; tracking RMS %.1f mm; tip x %.3f..%.3f m, y %.3f..%.3f m)\n",
              cfg.duration_s(), static_cast<unsigned long long>(r.updates), static_cast<unsigned long long>(r.steps),
              1e3 * r.tracking_rms_m, r.tip_min_m[0], r.tip_max_m[0], r.tip_min_m[1], r.tip_max_m[1]);
  for (int i = 0; i < 5; ++i)
    std::printf("  theta%d = %.6g   truth %.6g   error %+.2f %%\n", i + 1, r.theta[i], r.truth[i], r.error_pct(i));
  const std::string gp = png_path + ".gp", gp_log = png_path + ".log";
  write_file(gp, gnuplot_script(r, csv_path, png_path, std::string("RLS identification (") + how + ")"));
  std::filesystem::remove(png_path);
  const std::string cmdline = "gnuplot '" + gp + "' > '" + gp_log + "' 2>&1";
  const int rc = std::system(cmdline.c_str());
  const bool drawn = rc == 0 && std::filesystem::exists(png_path) && std::filesystem::file_size(png_path) > 0;
  std::printf("wrote %s, %s%s\n", out.c_str(), csv_path.c_str(), drawn ? (", " + png_path).c_str() : "");
  std::printf("estimate %s\n", r.convergence.detail.c_str());
  std::fflush(stdout);
  if (!drawn)
    std::fprintf(stderr, "foresight identify: %s not drawn: gnuplot %s (its messages: %s; Debian: gnuplot-nox)\n",
                 png_path.c_str(), rc == 0 ? "wrote nothing" : "failed or is missing", gp_log.c_str());
  if (r.contact) std::fprintf(stderr, "warning: the tip touched the wall; the regressor does not hold in contact\n");
  if (!r.convergence.converged)
    std::fprintf(stderr, "warning: the estimate is %s; %s holds it all the same (a longer --duration excites more)\n",
                 r.convergence.detail.c_str(), out.c_str());
  return 0;
}

}  // namespace foresight::cmd
