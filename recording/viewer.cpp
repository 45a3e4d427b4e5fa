// The self-contained HTML page that animates a recorded run.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "recording_tools.h"
#include "tool_support.h"

namespace foresight::rec {

namespace fs = std::filesystem;

std::string view(const Recording& r, const std::string& dir, uint32_t robot_id) {
  fs::create_directories(dir);
  const auto rows = step_rows(r, robot_id);
  if (rows.empty()) throw std::runtime_error("the recording has no plant_truth or joint_state samples to view");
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
  std::string title = head;
  if (robot_id > 0)  // one arm of several: the page says which
    for (const std::string from : {"<title>Foresight run", "<h3>Foresight run"})
      title.replace(title.find(from), from.size(), from + ", arm " + std::to_string(robot_id));
  const fs::path p = fs::path(dir) / "index.html";
  write_text(p, title + js.str() + tail);
  return p.string();
}

}  // namespace foresight::rec
