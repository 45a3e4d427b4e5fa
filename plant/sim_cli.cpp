// `foresight sim`: open-loop plant simulation from a torque CSV (rows t,tau1,tau2, zero-order
// hold), writing the true state and the contact force every 1 ms.
#include <CLI/CLI.hpp>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "plant/commands.h"
#include "plant_config.h"
#include "plant.h"

namespace foresight::cmd {

namespace {

struct TorqueRow {
  double t_s;
  double tau_nm[2];
};

// Splits on commas, trims blanks.
std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  std::stringstream ss(line);
  while (std::getline(ss, cur, ',')) {
    const auto b = cur.find_first_not_of(" \t\r");
    const auto e = cur.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? std::string() : cur.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

bool parse_double(const std::string& s, double* v) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return errno == 0 && end == s.c_str() + s.size();
}

// Reads the torque file; throws std::runtime_error("file:line: what") on the first bad line.
std::vector<TorqueRow> read_torques(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the torque file");
  std::vector<TorqueRow> rows;
  std::string line;
  int lineno = 0;
  bool seen_content = false;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string where = path + ":" + std::to_string(lineno) + ": ";
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[line.find_first_not_of(" \t\r")] == '#')
      continue;
    const auto f = split_csv(line);
    double v[3];
    const bool first = !seen_content;
    seen_content = true;
    if (first && !f.empty() && !parse_double(f[0], &v[0])) continue;  // header line
    if (f.size() != 3)
      throw std::runtime_error(where + "expected 3 fields t,tau1,tau2, got " + std::to_string(f.size()));
    static const char* names[3] = {"t", "tau1", "tau2"};
    for (int k = 0; k < 3; ++k) {
      if (!parse_double(f[k], &v[k])) throw std::runtime_error(where + "field '" + names[k] + "' is not a number: '" + f[k] + "'");
      if (!std::isfinite(v[k])) throw std::runtime_error(where + "field '" + names[k] + "' is not finite");
    }
    if (v[0] < 0) throw std::runtime_error(where + "time must be >= 0 (got " + f[0] + ")");
    if (!rows.empty() && !(v[0] > rows.back().t_s))
      throw std::runtime_error(where + "time " + f[0] + " s does not increase (previous row: " +
                               std::to_string(rows.back().t_s) + " s)");
    rows.push_back({v[0], {v[1], v[2]}});
  }
  if (rows.empty()) throw std::runtime_error(path + ": no torque rows");
  return rows;
}

}  // namespace

int sim(int argc, char** argv) {
  CLI::App app{"Open-loop plant simulation: reads a torque CSV (t,tau1,tau2; zero-order hold, N·m), starts at "
               "rest and writes the true state t,q1,q2,qd1,qd2,x,y,fx,fy every 1 ms (fx, fy: force of the tip "
               "on the wall, N). The run ends at the last row's time; each row's torque holds until the next row "
               "(none before the first), sampled at every plant step (integrator.step_s).",
               "sim"};
  std::string torques, out_path, q0_text, config_path;
  bool ideal = false;
  app.add_option("--torques", torques, "input CSV: rows t,tau1,tau2 (s, N·m); a header line is allowed")->required();
  app.add_option("--out", out_path, "output CSV, written with a header line")->required();
  app.add_option("--q0", q0_text, "initial joint angles Q1,Q2 in rad (default: the configuration's)");
  app.add_flag("--ideal", ideal, "switch off friction, contact and every sensor and actuator effect");
  app.add_option("--config", config_path, "plant configuration (textproto), merged over the default");
  double max_duration_s = 600.0;
  app.add_option("--max-duration", max_duration_s,
                 "longest simulated time accepted, s: a longer torque file is refused before it runs")
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    config::PlantConfig cfg = load_config(config_path, default_plant());
    if (ideal) cfg = plant::ideal_config(cfg);
    const double step_s = cfg.integrator().step_s();
    const double per_ms = 1e-3 / step_s;
    if (std::abs(per_ms - std::round(per_ms)) > 1e-9 || per_ms < 1)
      throw std::runtime_error("integrator.step_s (" + std::to_string(step_s) + " s) must divide 1 ms");
    const long out_every = std::lround(per_ms);
    cfg.mutable_runtime()->set_control_period_s(step_s);  // the CSV torque is sampled every plant step
    if (!q0_text.empty()) {
      const auto f = split_csv(q0_text);
      double q[2];
      if (f.size() != 2 || !parse_double(f[0], &q[0]) || !parse_double(f[1], &q[1]) || !std::isfinite(q[0]) ||
          !std::isfinite(q[1]))
        throw std::runtime_error("--q0: expected two numbers Q1,Q2 in rad (got '" + q0_text + "')");
      cfg.clear_q0_rad();
      cfg.add_q0_rad(q[0]);
      cfg.add_q0_rad(q[1]);
    }
    const std::vector<TorqueRow> rows = read_torques(torques);
    if (!(std::isfinite(max_duration_s) && max_duration_s > 0))
      throw std::runtime_error("--max-duration must be a finite number of seconds > 0");
    if (!(rows.back().t_s <= max_duration_s))
      throw std::runtime_error(torques + ": the last row's time " + std::to_string(rows.back().t_s) +
                               " s exceeds --max-duration " + std::to_string(max_duration_s) +
                               " s of simulated time (raise --max-duration to run it)");
    const plant::PlantModel model = plant::make_plant_model(cfg);
    plant::PlantData data;
    plant::reset(model, &data);

    std::FILE* out = std::fopen(out_path.c_str(), "w");
    if (!out) throw std::runtime_error(out_path + ": cannot open for writing");
    auto write = [&](const plant::PlantOutputs& o) {
      std::fprintf(out, "%.9f,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", o.t_s, o.q_rad[0], o.q_rad[1],
                   o.qd_rad_s[0], o.qd_rad_s[1], o.tip_m[0], o.tip_m[1], o.contact_force_n[0], o.contact_force_n[1]);
    };
    std::fprintf(out, "t,q1,q2,qd1,qd2,x,y,fx,fy\n");
    write(plant::outputs(data));
    const long n_steps = std::lround(rows.back().t_s / step_s);
    size_t row = 0;
    bool started = false;
    for (long k = 0; k < n_steps; ++k) {
      const double t = static_cast<double>(k) * step_s;
      while (row < rows.size() && rows[row].t_s <= t + 1e-9 * step_s) {
        started = true;
        ++row;
      }
      plant::Vec2 tau = plant::Vec2::Zero();  // before the first row: no torque
      if (started) tau = {rows[row - 1].tau_nm[0], rows[row - 1].tau_nm[1]};
      plant::step_control_period(model, &data, tau);
      if ((k + 1) % out_every == 0) write(plant::outputs(data));
    }
    const bool ok = std::fclose(out) == 0;
    if (!ok) throw std::runtime_error(out_path + ": write failed");
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "foresight sim: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace foresight::cmd
