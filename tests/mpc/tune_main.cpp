// `mpc_tune`: a developer's tool for tuning a controller in the in-process
// closed loop (tests/fixtures/closed_loop.h): runs the thesis scenario under
// every variant of issue 4 (nominal, wall +0.5/+1 mm, contact stiffness ×4 and
// ÷5) for each plant seed, prints each run's measures and their mean / max over
// the seeds; `--trace FILE` writes the last run's series as CSV (t, x, y, f,
// x_d, y_d, f_d, τ1, τ2, wall, measured f, stiffness estimate).
// `--variant custom` with --wall-mm / --k-scale, and --mu-scale, --restitution, --force, --raw run
// one cell of the robustness grid. Tune on seeds 1-20; the closed-loop tests judge on 21-40.
// Example: mpc_tune --controller empi --seeds 1 2 3 4 5 6 7 8 --set 'empi {
// gap_cost_n: 3 }'
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "fixtures/closed_loop.h"

int main(int argc, char** argv) {
  CLI::App app{
      "Run a controller through the in-process closed loop under the "
      "issue-4 variants; print measures."};
  std::string kind = "empi", overrides, trace, only;
  app.add_option("--controller", kind, "controller kind")->capture_default_str();
  app.add_option("--set", overrides, "ControllerConfig text merged over the default");
  app.add_option("--variant", only, "only this variant: nominal, wall+0.5mm, wall+1mm, kx4, kdiv5, custom (--wall-mm, --k-scale)");
  app.add_option("--trace", trace, "write the (last) run's series to this CSV file");
  bool know_k = false, raw = false;
  double wall_mm = 0, k_scale = 1, mu_scale = 1, restitution = -1, force_n = 0;
  app.add_option("--wall-mm", wall_mm, "custom variant: true wall this far beyond the belief, mm");
  app.add_option("--k-scale", k_scale, "custom variant: true stiffness × this");
  app.add_option("--mu-scale", mu_scale, "true surface friction × this (every variant)");
  app.add_option("--restitution", restitution, "true restitution (every variant; < 0: the belief)");
  app.add_option("--force", force_n, "force requested, N (every variant; 0: the scenario's 10 N)");
  double uncertainty_mm = 0;
  app.add_option("--uncertainty-mm", uncertainty_mm, "the scenario's wall_uncertainty_m, mm (every variant; 0: none)");
  app.add_flag("--raw", raw, "raw sensor force (bias included), no force estimator");
  std::vector<uint64_t> seeds;
  app.add_option("--seeds", seeds, "plant noise seeds to run (default: the plant's own)");
  app.add_flag("--know-k", know_k, "the controller's model has the true contact stiffness of each variant");
  CLI11_PARSE(app, argc, argv);
  struct V {
    const char* name;
    double wall_m, k_scale;
  };
  std::vector<V> vs = {
      {"nominal", 0, 1}, {"wall+0.5mm", 5e-4, 1}, {"wall+1mm", 1e-3, 1}, {"kx4", 0, 4}, {"kdiv5", 0, 0.2}};
  if (only == "custom") vs = {{"custom", 1e-3 * wall_mm, k_scale}};
  try {
    if (seeds.empty()) seeds.push_back(foresight::default_plant().seed());
    std::string summary;
    for (const V& v : vs) {
      if (!only.empty() && only != v.name) continue;
      std::vector<foresight::Measures> ms;
      for (const uint64_t seed : seeds) {
        foresight::fixtures::ClosedLoopOptions o;
        o.controller = foresight::fixtures::controller_config(kind, overrides);
        o.plant.set_seed(seed);
        o.wall_offset_m = v.wall_m;
        o.stiffness_scale = v.k_scale;
        o.friction_scale = mu_scale;
        o.restitution = restitution;
        o.force_level_n = force_n;
        o.scenario.set_wall_uncertainty_m(1e-3 * uncertainty_mm);
        o.use_force_estimator = !raw;
        if (know_k) {
          auto* env = o.scenario.mutable_environment();
          env->set_stiffness_n_m(env->stiffness_n_m() * v.k_scale);
          o.stiffness_scale = 1.0;
        }
        const auto r = foresight::fixtures::run_closed_loop(o);
        ms.push_back(r.measures);
        std::printf("%-11s s%-3llu %s%s\n", v.name, static_cast<unsigned long long>(seed),
                    foresight::fixtures::measures_line(r.measures).c_str(), r.finite ? "" : " NONFINITE");
        if (!trace.empty()) {  // the last run of the loop
          std::ofstream f(trace);
          f << "t,x,y,f,xd,yd,fd,tau1,tau2,wall,fmeas,k\n";
          const auto& s = r.series;
          for (size_t i = 0; i < s.t_s.size(); ++i)
            f << s.t_s[i] << ',' << s.x_m[i] << ',' << s.y_m[i] << ',' << s.fn_n[i] << ',' << s.xd_m[i] << ','
              << s.yd_m[i] << ',' << s.fd_n[i] << ',' << r.tau1_nm[i] << ',' << r.tau2_nm[i] << ',' << r.wall_x_m[i]
              << ',' << r.force_meas_n[i] << ',' << r.stiffness_n_m[i] << '\n';
        }
      }
      // Mean and max over the seeds of the measures issue 4 sets goals on.
      auto stat = [&](double foresight::Measures::*f) {
        double sum = 0, mx = -1e300;
        for (const auto& m : ms) {
          sum += m.*f;
          mx = std::max(mx, m.*f);
        }
        char b[48];
        std::snprintf(b, sizeof b, "%7.3f %7.3f", sum / static_cast<double>(ms.size()), mx);
        return std::string(b);
      };
      int bmax = 0;
      double bsum = 0;
      for (const auto& m : ms) {
        bmax = std::max(bmax, m.bounces);
        bsum += m.bounces;
      }
      char b[64];
      std::snprintf(b, sizeof b, "%5.2f %3d", bsum / static_cast<double>(ms.size()), bmax);
      summary += std::string(v.name) + std::string(12 - std::min<size_t>(11, std::strlen(v.name)), ' ') +
                 stat(&foresight::Measures::free_rms_mm) + " | " + stat(&foresight::Measures::impact_peak_n) + " | " +
                 stat(&foresight::Measures::impact_slip_mm) + " | " + b + " | " +
                 stat(&foresight::Measures::hold_force_rms_n) + " | " + stat(&foresight::Measures::slide_force_rms_n) +
                 " | " + stat(&foresight::Measures::slide_track_rms_mm) + " | " +
                 stat(&foresight::Measures::step_overshoot_pct) + " | " + stat(&foresight::Measures::slide_start_err_n) +
                 " | " + stat(&foresight::Measures::max_force_n) + " | " + stat(&foresight::Measures::contact_lost_s) +
                 " | " + stat(&foresight::Measures::retreat_rms_mm) + " | " + stat(&foresight::Measures::retreat_lag_s) +
                 " | " + stat(&foresight::Measures::max_torque_step_nm) + "\n";
    }
    if (seeds.size() > 1)
      std::printf(
          "\nmean / max over %zu seeds:\n%-11s %15s | %15s | %15s | "
          "%9s | %15s | %15s | %15s | %15s | %15s | %15s | %15s | %15s | %15s | %15s\n%s",
          seeds.size(), "variant", "free_rms_mm", "impact_peak_n", "impact_slip_mm", "bounces", "hold_force_rms_n",
          "slide_force_rms_n", "slide_track_mm", "overshoot_pct", "slide_start_n", "max_force_n", "contact_lost_s",
          "retreat_rms_mm", "retreat_lag_s", "max_dtau_nm", summary.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mpc_tune: %s\n", e.what());
    return 1;
  }
  return 0;
}
