// What the recording commands compute from a recording (no DDS): the run's measures (the same
// SeriesBuilder + compute_measures as the live run) and the step rows (recording_tools.cpp), CSV
// export (csv_export.cpp), the gnuplot figures (plots.cpp) and the self-contained HTML viewer
// (viewer.cpp).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "config.pb.h"
#include "measures.h"
#include "recording.h"
#include "series.h"

namespace foresight::rec {

// The robot ids of a recording's step-stream samples (the arms it holds, `foresight run --arms N`:
// 1..N), ascending.
std::vector<uint32_t> robots_of(const Recording& r);

// The arm message m of r belongs to (0 if it is not a Foresight sample).
uint32_t message_robot(const Recording& r, const Recording::Message& m);

// "1, 2": robot ids for a message.
std::string robot_list(const std::vector<uint32_t>& robots);

// Checks that robot `robot` has samples in r; throws naming the file and the robots it does hold if not.
void require_robot(const Recording& r, uint32_t robot, const std::string& file);

// The measures of docs/design.md §6 from a recording's PlantTruth, Reference and ControllerStatus,
// or without truth (a gateway run) from its JointState and filtered (else raw) wrench, as the live
// run measures (lost samples counted by sequence number over every step stream); with `robot_id`
// (> 0), of that arm's samples only (a recording of several arms), else of every sample.
Measures measure_recording(const Recording& r, uint32_t robot_id = 0);

// The series measure_recording measures (the same samples, the same SeriesBuilder).
RunSeries run_series(const Recording& r, uint32_t robot_id = 0);

// commands.csv of a recording, as `foresight run`'s monitor writes it: `seq,tau1_nm,tau2_nm` with
// the torques (N·m) as hex floats (the exact bits), one line per step below `steps`, in step order;
// of robot `robot_id`'s commands only when it is > 0.
std::string commands_csv(const Recording& r, uint32_t robot_id, uint64_t steps);

// The plant configuration a recording carries (its "plant" configuration over the defaults).
config::PlantConfig recorded_plant(const Recording& r);

// The tip position (m) of joint angles (rad) through `arm`'s forward kinematics: how a run without
// truth is measured (the live run's monitor and the recording tools).
SeriesBuilder::TipOf arm_tip(const config::ArmConfig& arm);

// Writes one CSV per topic into dir (created): `<short_name>.csv`, a header row of field names
// (log_time_ns first, arrays as name_0, name_1), one row per sample. Returns the files written.
std::vector<std::string> export_csv(const Recording& r, const std::string& dir);

// The run joined by step: t, joint angles, tip, reference, force, commanded torques and compute
// time (the data of the plots and the viewer). One row per step that has plant truth; a recording
// without truth (a gateway run) gives one per measured joint state instead, the tip through the
// recorded arm's kinematics and the force the force estimator's (else the raw sensor's).
struct StepRow {
  uint64_t seq;
  double t_s, q1, q2, x, y, fx, fy, xd, yd, fd, tau1, tau2, step_us;
  bool has_ref, has_cmd, has_status;
  bool from_truth;  // position and force are the plant's truth, not measured
};
// With robot_id > 0, of that arm's samples only (several arms share sequence numbers).
std::vector<StepRow> step_rows(const Recording& r, uint32_t robot_id = 0);

// Writes DIR/series.dat and DIR/plots.gp and runs gnuplot on it, giving tracking_x.png,
// tracking_y.png, force.png, torques.png, compute_time.png. Returns the PNG files written; throws
// if gnuplot is missing or fails. With robot_id > 0, of that arm only.
std::vector<std::string> plot(const Recording& r, const std::string& dir, const std::string& gnuplot = "gnuplot",
                              uint32_t robot_id = 0);

// Figures comparing runs (thesis figs 6.9-6.10, one line per run): writes DIR/<name>.dat per run
// and DIR/compare.gp, runs gnuplot, giving tracking_x.png, tracking_y.png, force.png,
// impact_force.png (the impact and the force step, 2.8-3.6 s), tracking_y_error.png, torques.png
// and compute_time.png. Returns the PNG files written; throws if gnuplot is missing or fails.
std::vector<std::string> plot_compare(const std::vector<std::pair<std::string, Recording>>& runs,
                                      const std::string& dir, const std::string& gnuplot = "gnuplot");

// Writes DIR/index.html: the arm, the wall, the reference path and the contact-force arrow,
// animated with a time slider (link lengths and wall from the recorded configuration, or the
// thesis defaults). Returns the file written. With robot_id > 0, of that arm only.
std::string view(const Recording& r, const std::string& dir, uint32_t robot_id = 0);

// A number field `name: value` from a recorded textproto (first match), or fallback.
double textproto_number(const std::string& text, const std::string& name, double fallback);

}  // namespace foresight::rec
