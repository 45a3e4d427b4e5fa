#include "recording_tools.h"

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <regex>
#include <sstream>

#include "config.h"
#include "series.h"

namespace foresight::rec {

namespace fs = std::filesystem;

namespace {

// Decoders, one per channel, made on first use.
class Decoders {
 public:
  explicit Decoders(const Recording& r) : r_(r) {}
  // The topic of a channel (nullptr if not a Foresight topic).
  const TopicInfo* topic(uint16_t ch) {
    auto it = topics_.find(ch);
    if (it != topics_.end()) return it->second;
    const TopicInfo* t = find_topic(r_.topic_of(ch));
    topics_[ch] = t;
    return t;
  }
  // The decoded message, or nullptr if its channel is unknown or its bytes are not a sample.
  Sample* decode(const Recording::Message& m) {
    const TopicInfo* t = topic(m.channel_id);
    if (!t) return nullptr;
    auto& s = samples_[m.channel_id];
    if (!s) s = std::make_unique<Sample>(*t);
    return s->decode(m.data.data(), m.data.size()) ? s.get() : nullptr;
  }

 private:
  const Recording& r_;
  std::map<uint16_t, const TopicInfo*> topics_;
  std::map<uint16_t, std::unique_ptr<Sample>> samples_;
};

// Collects field names (first sample) and values as CSV text.
class CsvSink : public FieldSink {
 public:
  bool header_done = false;
  std::string header, row;
  void number(const char* n, double v) override {
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", v);
    add(n, b);
  }
  void integer(const char* n, int64_t v) override { add(n, std::to_string(v)); }
  void unsigned_integer(const char* n, uint64_t v) override { add(n, std::to_string(v)); }
  void text(const char* n, const char* v) override {
    std::string q = "\"";
    for (const char* c = v; *c; ++c) q += (*c == '"') ? std::string("\"\"") : std::string(1, *c);
    add(n, q + "\"");
  }

 private:
  void add(const char* n, const std::string& v) {
    if (!header_done) header += std::string(",") + n;
    row += "," + v;
  }
};

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
  if (!f) throw std::runtime_error(p.string() + ": cannot be written");
}

config::PlantConfig recorded_plant(const Recording& r) {
  config::PlantConfig p = default_plant();
  const auto cfg = r.metadata(kConfigMetadata);
  auto it = cfg.find("plant");
  if (it != cfg.end()) {
    try {
      merge_text("plant", it->second, &p);
    } catch (const std::exception&) {
      // A configuration of another version: keep the defaults for what cannot be read.
    }
  }
  return p;
}

}  // namespace

double textproto_number(const std::string& text, const std::string& name, double fallback) {
  const std::regex re("(^|[^A-Za-z0-9_])" + name + "\\s*:\\s*([-+0-9.eE]+)");
  std::smatch m;
  if (std::regex_search(text, m, re)) return std::strtod(m[2].str().c_str(), nullptr);
  return fallback;
}

Measures measure_recording(const Recording& r) {
  SeriesBuilder b;
  Decoders dec(r);
  for (const auto& m : r.messages) {
    Sample* s = dec.decode(m);
    if (!s) continue;
    const std::string name = dec.topic(m.channel_id)->short_name;
    if (name == "plant_truth") b.on_truth(s->as<foresight_msg_PlantTruth>());
    else if (name == "reference") b.on_reference(s->as<foresight_msg_Reference>());
    else if (name == "controller_status") b.on_status(s->as<foresight_msg_ControllerStatus>());
    else if (name == "joint_torque_command") b.on_command(s->as<foresight_msg_JointTorqueCommand>());
    else if (name == "joint_state") b.on_joint_state(s->as<foresight_msg_JointState>());
    else if (name == "health") b.on_health(s->as<foresight_msg_Health>());
    else if (dec.topic(m.channel_id)->step_stream) b.on_other(name, dec.topic(m.channel_id)->seq(s->get()));
  }
  return compute_measures(b.series());
}

std::vector<std::string> export_csv(const Recording& r, const std::string& dir) {
  fs::create_directories(dir);
  Decoders dec(r);
  std::map<uint16_t, std::pair<std::unique_ptr<std::ofstream>, CsvSink>> files;
  std::vector<std::string> written;
  for (const auto& m : r.messages) {
    Sample* s = dec.decode(m);
    if (!s) continue;
    const TopicInfo* t = dec.topic(m.channel_id);
    auto& [out, sink] = files[m.channel_id];
    if (!out) {
      const fs::path p = fs::path(dir) / (std::string(t->short_name) + ".csv");
      out = std::make_unique<std::ofstream>(p);
      if (!*out) throw std::runtime_error(p.string() + ": cannot be written");
      written.push_back(p.string());
    }
    sink.row = std::to_string(m.log_time_ns);
    t->fields(s->get(), sink);
    if (!sink.header_done) {
      *out << "log_time_ns" << sink.header << "\n";
      sink.header_done = true;
    }
    *out << sink.row << "\n";
  }
  for (auto& [ch, f] : files) {
    f.first->flush();
    if (!*f.first) throw std::runtime_error(dir + ": write failed");
  }
  return written;
}

std::vector<StepRow> step_rows(const Recording& r) {
  std::map<uint64_t, StepRow> rows;
  Decoders dec(r);
  auto row = [&](uint64_t seq) -> StepRow& {
    auto it = rows.find(seq);
    if (it == rows.end()) {
      StepRow z{};
      z.seq = seq;
      z.t_s = z.q1 = z.q2 = z.x = z.y = z.fx = z.fy = NAN;
      z.xd = z.yd = z.fd = z.tau1 = z.tau2 = z.step_us = NAN;
      it = rows.emplace(seq, z).first;
    }
    return it->second;
  };
  std::map<uint64_t, bool> has_truth;
  for (const auto& m : r.messages) {
    Sample* s = dec.decode(m);
    if (!s) continue;
    const std::string name = dec.topic(m.channel_id)->short_name;
    if (name == "plant_truth") {
      const auto& v = s->as<foresight_msg_PlantTruth>();
      StepRow& w = row(v.seq);
      w.t_s = static_cast<double>(v.stamp_ns) * 1e-9;
      w.q1 = v.q_rad[0];
      w.q2 = v.q_rad[1];
      w.x = v.tip_m[0];
      w.y = v.tip_m[1];
      w.fx = v.contact_force_n[0];
      w.fy = v.contact_force_n[1];
      has_truth[v.seq] = true;
    } else if (name == "reference") {
      const auto& v = s->as<foresight_msg_Reference>();
      if (v.horizon._length == 0) continue;
      StepRow& w = row(v.seq);
      w.xd = v.horizon._buffer[0].pos_m[0];
      w.yd = v.horizon._buffer[0].pos_m[1];
      w.fd = v.horizon._buffer[0].force_n;
      w.has_ref = true;
    } else if (name == "joint_torque_command") {
      const auto& v = s->as<foresight_msg_JointTorqueCommand>();
      StepRow& w = row(v.seq);
      w.tau1 = v.tau_nm[0];
      w.tau2 = v.tau_nm[1];
      w.has_cmd = true;
    } else if (name == "controller_status") {
      const auto& v = s->as<foresight_msg_ControllerStatus>();
      StepRow& w = row(v.seq);
      w.step_us = v.compute_s * 1e6;
      w.has_status = true;
      if (!w.has_cmd) {
        w.tau1 = v.tau_nm[0];
        w.tau2 = v.tau_nm[1];
      }
    }
  }
  std::vector<StepRow> out;
  for (const auto& [seq, w] : rows)
    if (has_truth.count(seq)) out.push_back(w);
  return out;
}

namespace {

// Runs `gnuplot script` in dir and checks that every named PNG came out.
std::vector<std::string> run_gnuplot(const std::string& dir, const std::string& script, const std::string& gnuplot,
                                     const std::vector<std::string>& pngs) {
  const std::string cmd = "cd '" + dir + "' && '" + gnuplot + "' " + script;
  const int rc = std::system(cmd.c_str());
  if (rc != 0)
    throw std::runtime_error("gnuplot failed (exit " + std::to_string(WIFEXITED(rc) ? WEXITSTATUS(rc) : -1) +
                             "); is gnuplot installed (Debian: gnuplot-nox)?");
  std::vector<std::string> out;
  for (const auto& f : pngs) {
    const fs::path p = fs::path(dir) / f;
    if (!fs::exists(p) || fs::file_size(p) == 0) throw std::runtime_error(p.string() + ": gnuplot wrote nothing");
    out.push_back(p.string());
  }
  return out;
}

// One step-row table per run: t x y fn xd yd fd tau1 tau2 step_us.
std::string rows_table(const std::vector<StepRow>& rows) {
  std::ostringstream d;
  d << "# t_s x_m y_m fn_n xd_m yd_m fd_n tau1_nm tau2_nm step_us\n";
  char b[256];
  auto num = [](double v) { return std::isfinite(v) ? v : NAN; };
  for (const auto& w : rows) {
    std::snprintf(b, sizeof b, "%.6f %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", w.t_s, w.x, w.y, w.fx,
                  num(w.xd), num(w.yd), num(w.fd), num(w.tau1), num(w.tau2), num(w.step_us));
    d << b;
  }
  return d.str();
}

}  // namespace

std::vector<std::string> plot(const Recording& r, const std::string& dir, const std::string& gnuplot) {
  fs::create_directories(dir);
  const auto rows = step_rows(r);
  if (rows.empty()) throw std::runtime_error("the recording has no plant_truth samples to plot");
  write_text(fs::path(dir) / "series.dat", rows_table(rows));
  // Figures in the manner of thesis figs 6.9-6.11: tracking in x and y against the reference,
  // normal force against its reference, the commanded torques, the compute time per step.
  const char* script = R"GP(# Generated by `foresight plot`: run `gnuplot plots.gp` in this folder to redraw.
set datafile missing "nan"
set terminal pngcairo size 1000,520 font "DejaVu Sans,11"
set grid
set key top right
set xlabel "t (s)"
set output "tracking_x.png"
set title "Tip position x against its reference"
set ylabel "x (m)"
plot "series.dat" using 1:5 with lines lw 2 dt 2 lc rgb "#888888" title "x_d reference", \
     "" using 1:2 with lines lw 1.5 lc rgb "#1f77b4" title "x (plant truth)"
set output "tracking_y.png"
set title "Tip position y against its reference"
set ylabel "y (m)"
plot "series.dat" using 1:6 with lines lw 2 dt 2 lc rgb "#888888" title "y_d reference", \
     "" using 1:3 with lines lw 1.5 lc rgb "#d62728" title "y (plant truth)"
set output "force.png"
set title "Normal contact force against its reference"
set ylabel "f_n (N)"
plot "series.dat" using 1:7 with lines lw 2 dt 2 lc rgb "#888888" title "f_d reference", \
     "" using 1:4 with lines lw 1.5 lc rgb "#2ca02c" title "f_n (plant truth)"
set output "torques.png"
set title "Commanded joint torques"
set ylabel "tau (N m)"
plot "series.dat" using 1:8 with lines lw 1.5 lc rgb "#1f77b4" title "tau_1", \
     "" using 1:9 with lines lw 1.5 lc rgb "#ff7f0e" title "tau_2"
set output "compute_time.png"
set title "Controller compute time per step"
set ylabel "compute time (us)"
plot "series.dat" using 1:10 with impulses lc rgb "#9467bd" title "per step"
unset output
)GP";
  write_text(fs::path(dir) / "plots.gp", script);
  return run_gnuplot(dir, "plots.gp", gnuplot,
                     {"tracking_x.png", "tracking_y.png", "force.png", "torques.png", "compute_time.png"});
}


std::vector<std::string> plot_compare(const std::vector<std::pair<std::string, Recording>>& runs,
                                      const std::string& dir, const std::string& gnuplot) {
  if (runs.empty()) throw std::runtime_error("plot_compare: no runs to compare");
  fs::create_directories(dir);
  std::vector<std::string> files;
  for (const auto& [name, r] : runs) {
    const auto rows = step_rows(r);
    if (rows.empty()) throw std::runtime_error(name + ": the recording has no plant_truth samples to plot");
    write_text(fs::path(dir) / (name + ".dat"), rows_table(rows));
    files.push_back(name + ".dat");
  }
  // One `plot` line per run for column `col` (an expression in gnuplot's using syntax).
  auto lines = [&](const std::string& col, bool with_ref, const std::string& ref_col, const std::string& ref_title) {
    std::ostringstream p;
    p << "plot ";
    if (with_ref)
      p << "\"" << files[0] << "\" using 1:" << ref_col << " with lines lw 2.5 dt 2 lc rgb \"#000000\" title \""
        << ref_title << "\", \\\n     ";
    for (size_t i = files.size(); i-- > 0;) {  // the first run drawn last, on top
      // The same colour for a run in every figure.
      static const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                                       "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
      p << "\"" << files[i] << "\" using 1:" << col << " with lines lw 1.3 lc rgb \"" << kColours[i % 10]
        << "\" title \"" << runs[i].first << "\"";
      p << (i > 0 ? ", \\\n     " : "\n");
    }
    return p.str();
  };
  std::ostringstream gp;
  gp << "# Generated by `foresight compare`: run `gnuplot compare.gp` in this folder to redraw.\n"
        "set datafile missing \"nan\"\n"
        "set terminal pngcairo size 1100,560 font \"DejaVu Sans,11\"\n"
        "set grid\nset key outside right top\nset xlabel \"t (s)\"\n";
  gp << "set output \"tracking_x.png\"\nset title \"Tip x against its reference (fig. 6.9)\"\nset ylabel \"x (m)\"\n"
     << lines("2", true, "5", "x_d reference");
  gp << "set output \"tracking_y.png\"\nset title \"Tip y against its reference (fig. 6.9)\"\nset ylabel \"y (m)\"\n"
     << lines("3", true, "6", "y_d reference");
  gp << "set output \"tracking_y_error.png\"\nset title \"Tangential error y - y_d\"\nset ylabel \"y - y_d (mm)\"\n"
     << "set yrange [-5:5]\n" << lines("(1000*($3-$6))", false, "", "") << "set autoscale y\n";
  gp << "set output \"force.png\"\nset title \"Normal contact force against its reference (fig. 6.10)\"\n"
        "set ylabel \"f_n (N)\"\n"
     << lines("4", true, "7", "f_d reference");
  gp << "set output \"impact_force.png\"\nset title \"The impact and the force step\"\nset ylabel \"f_n (N)\"\n"
        "set xrange [2.8:3.6]\n"
     << lines("4", true, "7", "f_d reference") << "set autoscale x\n";
  gp << "set output \"torques.png\"\nset title \"Commanded torque of joint 1\"\nset ylabel \"tau_1 (N m)\"\n"
     << lines("8", false, "", "");
  gp << "set output \"torques_2.png\"\nset title \"Commanded torque of joint 2\"\nset ylabel \"tau_2 (N m)\"\n"
     << lines("9", false, "", "");
  gp << "set output \"compute_time.png\"\nset title \"Controller compute time per step\"\n"
        "set ylabel \"compute time (us)\"\nset logscale y\n"
     << lines("10", false, "", "") << "unset logscale y\nunset output\n";
  write_text(fs::path(dir) / "compare.gp", gp.str());
  return run_gnuplot(dir, "compare.gp", gnuplot,
                     {"tracking_x.png", "tracking_y.png", "tracking_y_error.png", "force.png", "impact_force.png",
                      "torques.png", "torques_2.png", "compute_time.png"});
}

std::string view(const Recording& r, const std::string& dir) {
  fs::create_directories(dir);
  const auto rows = step_rows(r);
  if (rows.empty()) throw std::runtime_error("the recording has no plant_truth samples to view");
  const config::PlantConfig plant = recorded_plant(r);
  const double l1 = plant.arm().l1_m() > 0 ? plant.arm().l1_m() : 0.2195;
  const double l2 = plant.arm().l2_m() > 0 ? plant.arm().l2_m() : 0.271;
  const double wall = plant.environment().wall_x_m();
  const double radius = plant.environment().tip_radius_m();
  const bool contact = !plant.contact_off();
  // Frames every 5 ms of sim time keep the page small; the reference path is drawn whole.
  std::ostringstream js;
  js << "{\"l1\":" << l1 << ",\"l2\":" << l2 << ",\"wall\":" << (contact ? wall : 1e9) << ",\"radius\":" << radius
     << ",\"frames\":[";
  char b[256];
  bool first = true;
  double last_t = -1.0;
  for (size_t i = 0; i < rows.size(); ++i) {
    const auto& w = rows[i];
    if (i + 1 < rows.size() && w.t_s - last_t < 0.005 - 1e-9) continue;
    last_t = w.t_s;
    auto z = [](double v) { return std::isfinite(v) ? v : 0.0; };
    std::snprintf(b, sizeof b, "%s[%.4f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.3f,%.3f]", first ? "" : ",", w.t_s, z(w.q1),
                  z(w.q2), w.has_ref ? z(w.xd) : 0.0, w.has_ref ? z(w.yd) : 0.0, z(w.fx), z(w.fy),
                  w.has_ref ? z(w.fd) : 0.0, z(w.step_us));
    js << b;
    first = false;
  }
  js << "]}";
  const std::string head = R"HTML(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>Foresight run</title>
<style>
body{font-family:sans-serif;margin:12px;background:#fafafa;color:#222}
#c{background:#fff;border:1px solid #ccc}
#bar{margin:8px 0;display:flex;gap:10px;align-items:center}
#t{width:600px}
.k{display:inline-block;width:12px;height:3px;margin-right:4px;vertical-align:middle}
</style></head><body>
<h3>Foresight run: arm, wall, reference path and contact force</h3>
<canvas id="c" width="900" height="620"></canvas>
<div id="bar"><button id="play">pause</button>
<input id="t" type="range" min="0" max="0" value="0" step="1">
<span id="info"></span></div>
<div><span class="k" style="background:#1f77b4"></span>arm
 <span class="k" style="background:#aaa"></span>reference path
 <span class="k" style="background:#e377c2"></span>reference now
 <span class="k" style="background:#2ca02c"></span>contact force (to the wall)
 <span class="k" style="background:#444"></span>wall</div>
<script>
const D = )HTML";
  const std::string tail = R"HTML(;
const cv = document.getElementById("c"), g = cv.getContext("2d");
const slider = document.getElementById("t"), info = document.getElementById("info"), btn = document.getElementById("play");
const F = D.frames; slider.max = F.length - 1;
const reach = D.l1 + D.l2;
// World (m) to canvas: base at the left middle, +x right, +y up.
const xmin = -0.1, xmax = Math.max(reach, Math.min(D.wall, 1)) + 0.12, ymin = -reach - 0.05, ymax = reach + 0.05;
const s = Math.min(cv.width / (xmax - xmin), cv.height / (ymax - ymin));
const X = (x) => (x - xmin) * s, Y = (y) => cv.height - (y - ymin) * s;
function tip(f) { const c1 = Math.cos(f[1]), s1 = Math.sin(f[1]), c12 = Math.cos(f[1] + f[2]), s12 = Math.sin(f[1] + f[2]);
  return [[D.l1 * c1, D.l1 * s1], [D.l1 * c1 + D.l2 * c12, D.l1 * s1 + D.l2 * s12]]; }
function draw(i) {
  const f = F[i]; g.clearRect(0, 0, cv.width, cv.height);
  if (D.wall < 10) { g.fillStyle = "#ddd"; g.fillRect(X(D.wall), 0, cv.width - X(D.wall), cv.height);
    g.strokeStyle = "#444"; g.lineWidth = 3; g.beginPath(); g.moveTo(X(D.wall), 0); g.lineTo(X(D.wall), cv.height); g.stroke(); }
  g.strokeStyle = "#aaa"; g.lineWidth = 1.5; g.setLineDash([5, 4]); g.beginPath();
  let started = false;
  for (const q of F) { if (q[3] === 0 && q[4] === 0) continue; if (!started) { g.moveTo(X(q[3]), Y(q[4])); started = true; } else g.lineTo(X(q[3]), Y(q[4])); }
  g.stroke(); g.setLineDash([]);
  const [e, p] = tip(f);
  g.strokeStyle = "#1f77b4"; g.lineWidth = 8; g.lineCap = "round"; g.beginPath();
  g.moveTo(X(0), Y(0)); g.lineTo(X(e[0]), Y(e[1])); g.lineTo(X(p[0]), Y(p[1])); g.stroke();
  g.fillStyle = "#333"; for (const pt of [[0, 0], e]) { g.beginPath(); g.arc(X(pt[0]), Y(pt[1]), 6, 0, 7); g.fill(); }
  g.strokeStyle = "#1f77b4"; g.lineWidth = 2; g.beginPath(); g.arc(X(p[0]), Y(p[1]), Math.max(3, D.radius * s), 0, 7); g.stroke();
  g.fillStyle = "#e377c2"; g.beginPath(); g.arc(X(f[3]), Y(f[4]), 5, 0, 7); g.fill();
  const fl = Math.hypot(f[5], f[6]);
  if (fl > 1e-3) { const k = 6; const ax = X(p[0]), ay = Y(p[1]), bx = ax + f[5] * k, by = ay - f[6] * k;
    g.strokeStyle = "#2ca02c"; g.fillStyle = "#2ca02c"; g.lineWidth = 3; g.beginPath(); g.moveTo(ax, ay); g.lineTo(bx, by); g.stroke();
    const a = Math.atan2(by - ay, bx - ax); g.beginPath(); g.moveTo(bx, by);
    g.lineTo(bx - 10 * Math.cos(a - 0.4), by - 10 * Math.sin(a - 0.4)); g.lineTo(bx - 10 * Math.cos(a + 0.4), by - 10 * Math.sin(a + 0.4)); g.fill(); }
  info.textContent = `t = ${f[0].toFixed(3)} s   tip = (${p[0].toFixed(4)}, ${p[1].toFixed(4)}) m   f = (${f[5].toFixed(2)}, ${f[6].toFixed(2)}) N   f_d = ${f[7].toFixed(1)} N   compute ${f[8].toFixed(1)} us`;
}
let i = 0, playing = true;
slider.oninput = () => { i = +slider.value; draw(i); };
btn.onclick = () => { playing = !playing; btn.textContent = playing ? "pause" : "play"; };
function tick() { if (playing) { i = (i + 1) % F.length; slider.value = i; draw(i); } requestAnimationFrame(tick); }
const q = new URLSearchParams(location.search);
if (q.has("frame")) { playing = false; btn.textContent = "play"; i = Math.min(F.length - 1, +q.get("frame")); slider.value = i; }
draw(i); requestAnimationFrame(tick);
</script></body></html>
)HTML";
  const fs::path p = fs::path(dir) / "index.html";
  write_text(p, head + js.str() + tail);
  return p.string();
}

}  // namespace foresight::rec
