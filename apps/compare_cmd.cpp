// `foresight compare`: the thesis scenario in lockstep once per controller (every component its own
// process, apps/run.h), then with the wall off and the contact stiffness changed; writes
// DIR/compare.md (every measure of DESIGN.md §6 per controller and variant),
// DIR/<controller>[-variant]/measures.json, and for the nominal runs their recordings
// (DIR/<controller>/run.mcap), each run's plots (DIR/<controller>/plots/) and figures comparing the
// controllers like thesis figs 6.9-6.10 (DIR/plots/).
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "recording.h"
#include "recording_tools.h"
#include "measures.h"
#include "run.h"

namespace foresight::cmd {

namespace {

std::string num(double v, int prec) {
  if (!std::isfinite(v)) return "–";
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

std::string row(const std::string& name, const RunResult& r) {
  const Measures& m = r.measures;
  std::ostringstream s;
  s << "| " << name << " | ";
  if (!r.ok) {
    s << "failed: " << r.error << " |||||||||||\n";
    return s.str();
  }
  s << num(m.free_rms_mm, 3) << " | " << num(m.impact_peak_n, 2) << " | " << num(m.impact_slip_mm, 2) << " | "
    << m.bounces << " | " << num(m.hold_force_rms_n, 3) << " | " << num(m.slide_force_rms_n, 3) << " | "
    << num(m.slide_track_rms_mm, 3) << " | " << num(m.step_us_p50, 2) << " | " << num(m.step_us_p99, 2) << " | "
    << m.deadline_misses << " | " << m.lost_samples << " |\n";
  return s.str();
}

const char* kHeader =
    "| controller | free_rms_mm | impact_peak_n | impact_slip_mm | bounces | hold_force_rms_n | "
    "slide_force_rms_n | slide_track_rms_mm | step_us_p50 | step_us_p99 | deadline_misses | lost_samples |\n"
    "|---|---|---|---|---|---|---|---|---|---|---|---|\n";

}  // namespace

int compare(int argc, char** argv) {
  CLI::App app{"Run a scenario once per controller (lockstep, separate processes) and tabulate the measures."};
  std::string scenario = "thesis", out;
  uint32_t domain = 40;
  std::vector<std::string> kinds = {"empi", "empi-thesis", "pi", "joint-sd", "bfgs", "stiffness", "impedance", "hybrid", "reduced"};
  bool no_variants = false, quiet = false, no_plots = false;
  std::string gnuplot = "gnuplot";
  app.add_option("--scenario", scenario, "built-in scenario name (thesis) or a Scenario textproto")->capture_default_str();
  app.add_option("--out", out, "output folder")->required();
  app.add_option("--controllers", kinds, "controller kinds to compare")->capture_default_str();
  app.add_option("--domain", domain, "first DDS domain id (one per run, counting up)")->capture_default_str();
  app.add_flag("--no-variants", no_variants, "only the nominal scenario (no wall offsets, no stiffness changes)");
  app.add_flag("--quiet", quiet, "no progress bars");
  app.add_flag("--no-plots", no_plots, "no recordings and no figures (the tables only)");
  app.add_option("--gnuplot", gnuplot, "gnuplot executable")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  struct Variant {
    const char* suffix;
    const char* title;
    double wall_offset_m, stiffness_scale;
  };
  std::vector<Variant> variants = {{"", "nominal", 0.0, 1.0}};
  if (!no_variants) {
    variants.push_back({"-wall+0.5mm", "wall 0.5 mm beyond the controller's belief", 0.0005, 1.0});
    variants.push_back({"-wall+1mm", "wall 1 mm beyond the controller's belief", 0.001, 1.0});
    variants.push_back({"-kx4", "contact stiffness ×4", 0.0, 4.0});
    variants.push_back({"-kdiv5", "contact stiffness ÷5", 0.0, 0.2});
  }
  std::filesystem::create_directories(out);
  std::ostringstream md;
  md << "# Controllers compared on the `" << scenario << "` scenario\n\n"
     << "Lockstep runs, every component its own process, force estimator on (`foresight run --estimators`); "
        "sim plant with the nominal parameters, controllers with the identified ones, every sensor and "
        "actuator effect on. Measures of DESIGN.md §6 from plant truth.\n";
  int failures = 0;
  uint32_t dom = domain;
  for (const auto& v : variants) {
    md << "\n## " << v.title << "\n\n" << kHeader;
    for (const auto& k : kinds) {
      RunOptions o;
      o.scenario = scenario;
      o.controller = k;
      o.out_dir = (std::filesystem::path(out) / (k + v.suffix)).string();
      o.domain_id = dom++;
      if (dom > 230) dom = domain;
      o.wall_offset_m = v.wall_offset_m;
      o.stiffness_scale = v.stiffness_scale;
      o.with_estimators = true;
      o.record = !no_plots && v.wall_offset_m == 0.0 && v.stiffness_scale == 1.0;  // nominal runs
      o.progress = !quiet;
      std::fprintf(stderr, "foresight compare: %s (%s)\n", k.c_str(), v.title);
      const RunResult r = run_scenario(o);
      if (!r.ok) ++failures;
      std::ofstream(std::filesystem::path(o.out_dir) / "measures.json") << measures_json(r.measures);
      md << row(k, r);
    }
  }
  if (!no_plots) {
    // Figures: every nominal run's own plots, and the controllers against each other.
    std::vector<std::pair<std::string, rec::Recording>> runs;
    md << "\n## Figures\n\nNominal runs, plant truth against the reference (thesis figs 6.9-6.10):\n\n";
    try {
      for (const auto& k : kinds) {
        const auto dir = std::filesystem::path(out) / k;
        if (!std::filesystem::exists(dir / "run.mcap")) continue;
        runs.emplace_back(k, rec::read_recording((dir / "run.mcap").string()));
        rec::plot(runs.back().second, (dir / "plots").string(), gnuplot);
      }
      for (const auto& f : rec::plot_compare(runs, (std::filesystem::path(out) / "plots").string(), gnuplot)) {
        const std::string name = std::filesystem::path(f).filename().string();
        md << "![" << name << "](plots/" << name << ")\n";
      }
      md << "\nEach controller's own figures: `<controller>/plots/`; its recording: `<controller>/run.mcap`.\n";
    } catch (const std::exception& e) {
      std::fprintf(stderr, "foresight compare: figures: %s\n", e.what());
      ++failures;
    }
  }
  std::ofstream(std::filesystem::path(out) / "compare.md") << md.str();
  std::printf("%s", md.str().c_str());
  std::fprintf(stderr, "foresight compare: %s/compare.md written%s\n", out.c_str(),
               failures ? (" (" + std::to_string(failures) + " runs failed)").c_str() : "");
  return failures ? 1 : 0;
}

}  // namespace foresight::cmd
