// Builds a run's time series (measures.h) from topic samples, joined by step number, and counts
// samples lost by sequence number. Used by the live run and by `foresight measure` on a recording.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <vector>
#include <string>

#include "foresight.h"
#include "measures.h"

namespace foresight {

// Counts samples missing by sequence number on one stream (seq must increase by one).
class SeqCounter {
 public:
  void see(uint64_t seq);
  uint64_t lost() const { return lost_; }
  uint64_t count() const { return count_; }

 private:
  bool any_ = false;
  uint64_t last_ = 0, lost_ = 0, count_ = 0;
};

// Collects PlantTruth, Reference and ControllerStatus samples and joins them by seq. Without truth
// (a plant that has none), position comes from the measured joint state through `tip_of` and the
// normal force from the filtered wrench (else the raw one).
class SeriesBuilder {
 public:
  // Tip position (m) of measured joint angles (rad): the arm's forward kinematics.
  using TipOf = std::function<void(const double q_rad[2], double tip_m[2])>;
  SeriesBuilder() = default;
  explicit SeriesBuilder(TipOf tip_of) : tip_of_(std::move(tip_of)) {}
  void on_filtered_wrench(const foresight_msg_FilteredWrench& s);
  void on_raw_wrench(const foresight_msg_RawWrench& s);
  void on_truth(const foresight_msg_PlantTruth& s);
  void on_reference(const foresight_msg_Reference& s);
  void on_status(const foresight_msg_ControllerStatus& s);
  void on_command(const foresight_msg_JointTorqueCommand& s);
  void on_joint_state(const foresight_msg_JointState& s);
  void on_health(const foresight_msg_Health& s);
  // The joints' torque limits (N·m) that torque_limit_steps counts against (unset: not counted).
  void set_torque_limits(double joint1_nm, double joint2_nm) { limit_nm_[0] = joint1_nm; limit_nm_[1] = joint2_nm; }
  // Counts a sample of any other topic for lost-sample accounting.
  void on_other(const std::string& topic, uint64_t seq);
  // The joined series: steps that have truth (else a measured state and force) and a reference, in
  // step order; from_truth says which.
  RunSeries series() const;
  uint64_t lost_samples() const;
  uint64_t deadline_misses() const;

 private:
  struct Row {
    bool has_truth = false, has_ref = false, has_status = false, has_js = false, has_filt = false, has_raw = false;
    bool has_cmd = false;
    double t, x, y, fn, xd, yd, vyd, fd, step_us;
    double tau1, tau2;  // the command of this step, N·m
    double t_js, x_js, y_js, f_filt, f_raw;  // measured
    double f_filt_any;                      // the filtered normal force in or out of contact, N
    bool filt_contact = false;              // the force estimator's contact decision
  };
  // Moves each estimator onset back to where its force rise began (series.cpp).
  static void backdate_onsets(const std::vector<const Row*>& rows, RunSeries* out);
  TipOf tip_of_;
  double limit_nm_[2] = {0.0, 0.0};
  std::map<uint64_t, Row> rows_;
  std::map<std::string, SeqCounter> seq_;
  std::map<std::string, uint64_t> deadline_misses_;  // by component, latest
};

// series.csv of a run: `t_s,x_m,y_m,fn_n,xd_m,yd_m,fd_n,step_us`, one row per step (the live run's
// monitor and `foresight launch` of a run folder write the same text for the same series).
std::string series_csv(const RunSeries& s);

// commands.csv of a run: its header, and one command's line `seq,tau1_nm,tau2_nm` with the torques
// (N·m) as hex floats, the exact bits (written into `line`, no allocation; the live monitor and a
// recording's commands_csv write the same text).
inline constexpr const char* kCommandsCsvHeader = "seq,tau1_nm,tau2_nm\n";
void command_csv_line(const foresight_msg_JointTorqueCommand& c, char (&line)[128]);

}  // namespace foresight
