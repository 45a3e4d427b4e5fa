// `foresight compare`: the thesis scenario in lockstep once per controller (every component its own
// process, apps/run.h), then with the wall off and the contact stiffness changed; writes
// DIR/compare.md (every measure of docs/design.md §6 per controller and variant),
// DIR/<controller>[-variant]/measures.json, and for the nominal runs their recordings
// (DIR/<controller>/run.mcap), each run's plots (DIR/<controller>/plots/) and figures comparing the
// controllers like thesis figs 6.9-6.10 (DIR/plots/). `--grid` adds the robustness grid of issue 13:
// the truth off the belief (wall, stiffness, surface friction, restitution) and the force level
// varied, run in process (tests/fixtures/closed_loop, the same components as the processes), its
// own table in compare.md, DIR/grid.csv and a figure (DIR/plots/grid.png).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iterator>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "domain_lock.h"
#include "recording.h"
#include "recording_tools.h"
#include "measures.h"
#include "run.h"
#include "fixtures/closed_loop.h"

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
    s << "failed: " << r.error << " |||||||||||||||\n";
    return s.str();
  }
  // A count not computed is "–" as a measure not defined is.
  auto count = [&](auto v) { return m.computed && v >= 0 ? std::to_string(v) : std::string("–"); };
  s << num(m.free_rms_mm, 3) << " | " << num(m.impact_peak_n, 2) << " | " << num(m.impact_slip_mm, 2) << " | "
    << count(m.bounces) << " | " << num(m.hold_force_rms_n, 3) << " | " << num(m.slide_force_rms_n, 3) << " | "
    << num(m.slide_track_rms_mm, 3) << " | " << num(m.step_us_p50, 2) << " | " << num(m.step_us_p99, 2) << " | "
    << count(m.deadline_misses) << " | " << count(m.lost_samples) << " | " << num(m.retreat_rms_mm, 3) << " | "
    << num(m.retreat_lag_s, 3) << " | " << (m.torque_limit_steps < 0 ? std::string("–") : std::to_string(m.torque_limit_steps))
    << " | " << num(m.max_torque_step_nm, 1) << " |\n";
  return s.str();
}

const char* kHeader =
    "| controller | free_rms_mm | impact_peak_n | impact_slip_mm | bounces | hold_force_rms_n | "
    "slide_force_rms_n | slide_track_rms_mm | step_us_p50 | step_us_p99 | deadline_misses | lost_samples | "
    "retreat_rms_mm | retreat_lag_s | torque_limit_steps | max_torque_step_nm |\n"
    "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";

// One cell of the robustness grid: the truth against the controller's belief.
struct GridCell {
  const char* name;
  double wall_mm, k_scale, mu_scale, restitution;  // restitution < 0: the belief's
};

const GridCell kGrid[] = {
    {"nominal", 0, 1, 1, -1},        {"wall −1 mm", -1, 1, 1, -1},     {"wall +0.5 mm", 0.5, 1, 1, -1},
    {"wall +1 mm", 1, 1, 1, -1},     {"wall +2 mm", 2, 1, 1, -1},      {"K ×0.1", 0, 0.1, 1, -1},
    {"K ×0.2", 0, 0.2, 1, -1},       {"K ×4", 0, 4, 1, -1},            {"K ×10", 0, 10, 1, -1},
    {"+1 mm, K ×4", 1, 4, 1, -1},    {"+1 mm, K ×10", 1, 10, 1, -1},   {"−1 mm, K ×0.1", -1, 0.1, 1, -1},
    {"μ ×0.5", 0, 1, 0.5, -1},       {"μ ×2", 0, 1, 2, -1},            {"e 0.2", 0, 1, 1, 0.2},
    {"e 0.8", 0, 1, 1, 0.8},
};

// The goals of issue 13 for `empi` in every cell: 0 bounces, 0 s of contact lost, the largest force
// at most 1.5 × the force requested, the hold error below 1.5 N RMS.
bool grid_goals_met(const Measures& m, double force_n) {
  return m.bounces == 0 && m.contact_lost_s == 0.0 && m.max_force_n <= 1.5 * force_n && m.hold_force_rms_n < 1.5;
}

// Runs the grid (every controller at 10 N, empi at every force level) for one plant seed; appends
// its tables to md, writes DIR/grid.csv and the figure. Returns the number of empi cells that miss
// a goal.
int run_grid(const std::vector<std::string>& kinds, const std::vector<double>& empi_forces, uint64_t seed,
             const std::string& out, const std::string& gnuplot, bool plots, std::ostringstream& md) {
  struct Row {
    std::string kind;
    double force_n;
    std::vector<Measures> m;
  };
  std::vector<Row> rows;
  for (const auto& k : kinds) {
    const std::vector<double> forces = k == "empi" ? empi_forces : std::vector<double>{10.0};
    for (double f : forces) {
      Row r{k, f, {}};
      for (const GridCell& c : kGrid) {
        fixtures::ClosedLoopOptions o;
        o.controller = fixtures::controller_config(k);
        o.plant.set_seed(seed);
        o.wall_offset_m = 1e-3 * c.wall_mm;
        // A wall off its belief by k mm is a wall the scenario is unsure of by k mm: the plan
        // slows through that band (planner/approach.h); K, μ and e cells keep a sure wall.
        o.scenario.set_wall_uncertainty_m(1e-3 * std::abs(c.wall_mm));
        o.stiffness_scale = c.k_scale;
        o.friction_scale = c.mu_scale;
        o.restitution = c.restitution;
        o.force_level_n = f;
        std::fprintf(stderr, "foresight compare: grid %s %.0f N %s\n", k.c_str(), f, c.name);
        r.m.push_back(fixtures::run_closed_loop(o).measures);
      }
      rows.push_back(std::move(r));
    }
  }
  std::ofstream csv(std::filesystem::path(out) / "grid.csv");
  csv << "controller,force_n,cell,bounces,contact_lost_s,max_force_n,hold_force_rms_n,step_overshoot_pct,"
         "slide_start_err_n,impact_peak_n,slide_force_rms_n,slide_track_rms_mm\n";
  // A measure not computed (NaN: no contact, no slide) is an empty cell, never a number.
  auto cell = [](double v) { return std::isfinite(v) ? (std::ostringstream() << v).str() : std::string(); };
  for (const Row& r : rows)
    for (size_t i = 0; i < r.m.size(); ++i) {
      const Measures& m = r.m[i];
      csv << r.kind << ',' << r.force_n << ",\"" << kGrid[i].name << "\"," << (m.computed ? std::to_string(m.bounces) : "")
          << ',' << cell(m.contact_lost_s) << ',' << cell(m.max_force_n) << ',' << cell(m.hold_force_rms_n) << ','
          << cell(m.step_overshoot_pct) << ',' << cell(m.slide_start_err_n) << ',' << cell(m.impact_peak_n) << ','
          << cell(m.slide_force_rms_n) << ',' << cell(m.slide_track_rms_mm) << '\n';
    }
  md << "\n## Robustness grid\n\nIn process (`tests/fixtures/closed_loop.h`: the same plant, force estimator, "
        "planner and controller code as the processes), plant seed "
     << seed
     << ", force estimator on; the truth differs from the controller's belief as the column says (wall "
        "beyond the belief: +, and the scenario's wall_uncertainty_m that far; stiffness, surface friction μ scaled; restitution e set). Each cell: hold "
        "error RMS (N) / largest force before the retreat (N); `b` a bounce, `l` contact lost while a "
        "force is requested. Goals for `empi` in every cell: 0 bounces, 0 s of contact lost, largest "
        "force ≤ 1.5 × the force requested, hold < 1.5 N; a cell that misses one is marked ✗. Every "
        "measure of every cell: `grid.csv`.\n\n| controller | f_d |";
  for (const GridCell& c : kGrid) md << ' ' << c.name << " |";
  md << "\n|---|---|";
  for (size_t i = 0; i < std::size(kGrid); ++i) md << "---|";
  md << '\n';
  int misses = 0;
  for (const Row& r : rows) {
    md << "| " << r.kind << " | " << num(r.force_n, 0) << " N |";
    for (const Measures& m : r.m) {
      md << ' ' << num(m.hold_force_rms_n, 2) << " / " << num(m.max_force_n, 1);
      if (m.bounces > 0) md << " b" << m.bounces;
      if (m.contact_lost_s > 0) md << " l" << num(m.contact_lost_s, 2);
      if (r.kind == "empi" && !grid_goals_met(m, r.force_n)) {
        md << " ✗";
        ++misses;
      }
      md << " |";
    }
    md << '\n';
  }
  md << "\n`empi` misses a goal in " << misses << " of " << std::size(kGrid) * empi_forces.size() << " cells.\n";
  if (plots) {
    // Figure: hold error per cell, one line per controller (log scale), empi at every force level.
    const auto dir = std::filesystem::path(out) / "plots";
    std::filesystem::create_directories(dir);
    std::ofstream dat(dir / "grid.dat");
    for (const Row& r : rows) {
      dat << "\"" << r.kind << " " << num(r.force_n, 0) << " N\"\n";
      for (size_t i = 0; i < r.m.size(); ++i)
        dat << i << ' ' << (std::isfinite(r.m[i].hold_force_rms_n) ? r.m[i].hold_force_rms_n : 1e3) << ' '
            << r.m[i].max_force_n / r.force_n << '\n';
      dat << "\n\n";
    }
    dat.close();  // complete on disk before gnuplot reads it
    std::ostringstream gp;
    gp << "set terminal pngcairo size 1400,900\nset output '" << (dir / "grid.png").string() << "'\n"
       << "set multiplot layout 2,1\nset logscale y\nset grid\nset key outside right\nset xtics (";
    for (size_t i = 0; i < std::size(kGrid); ++i) gp << (i ? "," : "") << "'" << kGrid[i].name << "' " << i;
    gp << ") rotate by 30 right\nset ylabel 'hold error RMS, N'\nset arrow from graph 0, first 1.5 to graph 1, "
          "first 1.5 nohead dt 2\nplot for [i=0:" << rows.size() - 1 << "] '" << (dir / "grid.dat").string()
       << "' index i using 1:2 with linespoints title columnheader(1)\nunset arrow\n"
       << "set ylabel 'largest force / requested'\nset arrow from graph 0, first 1.5 to graph 1, first 1.5 "
          "nohead dt 2\nplot for [i=0:" << rows.size() - 1 << "] '" << (dir / "grid.dat").string()
       << "' index i using 1:3 with linespoints title columnheader(1)\nunset multiplot\n";
    std::ofstream(dir / "grid.gp") << gp.str();
    const std::string cmd = gnuplot + " '" + (dir / "grid.gp").string() + "' 2>/dev/null";
    std::filesystem::remove(dir / "grid.png");
    if (std::system(cmd.c_str()) == 0 && std::filesystem::exists(dir / "grid.png"))
      md << "\n![grid.png](plots/grid.png)\n";
    else std::fprintf(stderr, "foresight compare: gnuplot failed; grid figure not drawn\n");
  }
  return misses;
}

}  // namespace

int compare(int argc, char** argv) {
  CLI::App app{"Run a scenario once per controller (lockstep, separate processes) and tabulate the measures."};
  std::string scenario = "thesis", out;
  uint32_t domain = 40;
  // nlp: the full-horizon NLP (eq 5.34-5.36, Ipopt) in the loop, re-solved every NLP step (2 control
  // periods, mpc/nlp_controller.h); lockstep waits for it, so the slowest row.
  std::vector<std::string> kinds = {"empi", "empi-thesis", "pi", "joint-sd", "bfgs", "nlp", "stiffness", "impedance", "hybrid", "reduced"};
  bool no_variants = false, quiet = false, no_plots = false;
  std::string compose = "all";
  std::string gnuplot = "gnuplot";
  app.add_option("--scenario", scenario, "built-in scenario name (thesis) or a Scenario textproto")->capture_default_str();
  app.add_option("--out", out, "output folder")->required();
  app.add_option("--controllers", kinds, "controller kinds to compare")->capture_default_str();
  auto* domain_opt = app.add_option("--domain", domain, "first DDS domain id (one per run, counting up; each must be free); "
                                    "default: each run takes a free one, as `foresight run` does")
                        ->check(CLI::Range(0, 230));
  app.add_option("--compose", compose,
                 "process layout of every run (as `run --compose`): all (the default: each run's loop, planner and rls "
                 "in one process; the commands are bit-identical to separate processes, the runs faster), loop or none")
      ->check(CLI::IsMember({"none", "loop", "all"}))
      ->capture_default_str();
  app.add_flag("--no-variants", no_variants, "only the nominal scenario (no wall offsets, no stiffness changes)");
  app.add_flag("--quiet", quiet, "no progress bars");
  app.add_flag("--no-plots", no_plots, "no recordings and no figures (the tables only)");
  app.add_option("--gnuplot", gnuplot, "gnuplot executable")->capture_default_str();
  bool grid = false, grid_only = false;
  uint64_t grid_seed = 21;
  std::vector<double> grid_forces = {5.0, 10.0, 20.0};
  app.add_flag("--grid", grid, "also the robustness grid (in process): wall, stiffness, friction, restitution off the "
                               "belief; every controller at 10 N, empi at every --grid-forces level");
  app.add_flag("--grid-only", grid_only, "the robustness grid only (no process runs)");
  app.add_option("--grid-seed", grid_seed, "plant seed of the grid runs (21: the first of the judging seeds)")
      ->capture_default_str();
  app.add_option("--grid-forces", grid_forces, "force levels empi runs the grid at, N")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (grid_only) grid = true;
  const bool nlp_variants = app.count("--controllers") > 0;

  struct Variant {
    const char* suffix;
    const char* title;
    double wall_offset_m, stiffness_scale;
    bool nominal = false;
  };
  std::vector<Variant> variants = {{"", "nominal", 0.0, 1.0, true}};
  if (!no_variants) {
    variants.push_back({"-wall+0.5mm", "wall 0.5 mm beyond the controller's belief", 0.0005, 1.0});
    variants.push_back({"-wall+1mm", "wall 1 mm beyond the controller's belief", 0.001, 1.0});
    variants.push_back({"-kx4", "contact stiffness ×4", 0.0, 4.0});
    variants.push_back({"-kdiv5", "contact stiffness ÷5", 0.0, 0.2});
  }
  // Forced domains: every one the runs will use is free before the first run starts (a busy one
  // would fail its run minutes into the comparison).
  const bool forced = domain_opt->count() > 0;
  if (forced && !grid_only) {
    uint32_t d = domain;
    for (const auto& v : variants)
      for (const auto& k : kinds) {
        if (k == "nlp" && !v.nominal && !nlp_variants) continue;
        if (DomainLock::busy(d)) {
          std::fprintf(stderr, "foresight compare: DDS domain %u is in use by another run (lock file %s); choose another "
                       "--domain, or leave it out to take free ones\n", d, DomainLock::path(d).c_str());
          return 1;
        }
        d = d + 1 > 230 ? domain : d + 1;
      }
  }
  std::filesystem::create_directories(out);
  std::ostringstream md;
  md << "# Controllers compared on the `" << scenario << "` scenario\n\n"
     << "Lockstep runs, "
     << (compose == "none" ? std::string("every component its own process")
                           : "processes composed as `foresight run --compose " + compose +
                                 "` (the commands are those of separate processes, bit for bit)")
     << ", force estimator on (`foresight run --estimators`); "
        "sim plant with the nominal parameters, controllers with the identified ones, every sensor and "
        "actuator effect on. Measures of docs/design.md §6 from plant truth.\n";
  int failures = 0;
  uint32_t dom = domain;
  for (const auto& v : variants) {
    if (grid_only) break;
    md << "\n## " << v.title << "\n\n";
    if (!v.nominal && !nlp_variants && std::count(kinds.begin(), kinds.end(), "nlp"))
      md << "`nlp` runs the nominal scenario only unless named in `--controllers` (a run takes minutes).\n\n";
    md << kHeader;
    for (const auto& k : kinds) {
      // One nlp run takes minutes here (its solves in contact, mpc/nlp_controller.h): the default
      // list runs it on the nominal scenario only; naming it in --controllers runs every variant.
      if (k == "nlp" && !v.nominal && !nlp_variants) continue;
      RunOptions o;
      o.scenario = scenario;
      o.controller = k;
      o.out_dir = (std::filesystem::path(out) / (k + v.suffix)).string();
      o.auto_domain = !forced;  // a free domain, held by the run (apps/run_cmd.cpp)
      o.domain_id = dom++;
      if (dom > 230) dom = domain;
      o.wall_offset_m = v.wall_offset_m;
      o.stiffness_scale = v.stiffness_scale;
      o.with_estimators = true;
      o.compose = compose;
      o.record = !no_plots && v.wall_offset_m == 0.0 && v.stiffness_scale == 1.0;  // nominal runs
      o.progress = !quiet;
      std::fprintf(stderr, "foresight compare: %s (%s)\n", k.c_str(), v.title);
      const RunResult r = run_scenario(o);
      if (!r.ok) ++failures;
      // Its measures.json is the run's own: complete or not, and why.
      md << row(k, r);
    }
  }
  if (grid) {
    std::vector<std::string> grid_kinds;  // nlp only if named (16 cells of minutes each)
    for (const auto& k : kinds)
      if (k != "nlp" || nlp_variants) grid_kinds.push_back(k);
    run_grid(grid_kinds, grid_forces, grid_seed, out, gnuplot, !no_plots, md);
  }
  if (!no_plots && !grid_only) {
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
