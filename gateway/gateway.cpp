#include "gateway.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <sys/random.h>
#include <unistd.h>

#include <Eigen/LU>

#include "plant/plant_config.h"
#include "realtime.h"
#include "runtime.h"

namespace foresight::gateway {

namespace {

std::atomic<bool> g_estop_signal{false};
std::atomic<bool> g_reset_signal{false};
extern "C" void on_estop_signal(int) { g_estop_signal.store(true); }
extern "C" void on_reset_signal(int) { g_reset_signal.store(true); }

// The period number (from 0) of the reads_-th read, as the gateway's messages name it.
unsigned long long period_of(uint64_t reads) { return reads == 0 ? 0 : reads - 1; }

double at(const google::protobuf::RepeatedField<double>& f, int i, double dflt) {
  return f.size() > i ? f.Get(i) : dflt;
}

}  // namespace

void install_estop_signal() {
  std::signal(SIGUSR1, on_estop_signal);
  std::signal(SIGUSR2, on_reset_signal);
}

config::GatewayCalibration default_calibration() {
  const config::PlantConfig p = default_plant();
  config::GatewayCalibration c;
  for (int i = 0; i < 2; ++i) {
    c.add_counts_per_rad(p.encoders().counts_per_rev(i) / (2.0 * std::numbers::pi));
    c.add_encoder_offset_counts(0.0);
    c.add_force_n_per_count(p.force_sensor().range_n() / std::ldexp(1.0, static_cast<int>(p.force_sensor().resolution_bits()) - 1));
    c.add_force_offset_n(0.0);
    c.add_torque_nm_per_count(p.actuators().limit_nm(i) / 127.0);
  }
  c.set_velocity_filter_hz(p.encoders().velocity_filter_hz());
  c.set_torque_max_count(127);
  return c;
}

Gateway::Gateway(const config::GatewayConfig& cfg, bool realtime)
    : cfg_(cfg),
      cal_(cfg.calibration().counts_per_rad_size() > 0 ? cfg.calibration() : default_calibration()),
      realtime_(realtime),
      period_s_(cfg.runtime().control_period_s()),
      sock_(static_cast<uint16_t>(cfg.listen_port())),
      bounds_(foresight::sensor_bounds(cfg)),
      wd_(cfg.hold_periods(), cfg.latch_periods() > 0 ? cfg.latch_periods() : 20,
          realtime ? cfg.watchdog_arm_commands() : 0) {
  if (!(period_s_ > 0)) throw std::invalid_argument("gateway: runtime.control_period_s must be > 0");
  if (cal_.counts_per_rad_size() != 2 || cal_.force_n_per_count_size() != 2 || cal_.torque_nm_per_count_size() != 2)
    throw std::invalid_argument("gateway calibration: counts_per_rad, force_n_per_count and torque_nm_per_count need 2 values each");
  for (int i = 0; i < 2; ++i)
    if (!(cal_.counts_per_rad(i) > 0) || !(cal_.torque_nm_per_count(i) > 0))
      throw std::invalid_argument("gateway calibration: counts_per_rad and torque_nm_per_count must be > 0");
  if (cal_.torque_max_count() <= 0 || cal_.torque_max_count() > 127)
    throw std::invalid_argument("gateway calibration: torque_max_count must be in [1, 127] (8-bit DAC)");
  if (wd_.hold_periods() >= wd_.latch_periods())
    throw std::invalid_argument("gateway: hold_periods must be below latch_periods");
  arm_ = plant::arm_params(cfg.has_arm() ? cfg.arm() : default_arm());
  sock_.set_peer(cfg.robot_address());
  sock_.set_only_from_peer(true);  // state frames from the robot's address and port only
  if (!cfg.mac_key_file().empty()) mac_ = std::make_unique<FrameMac>(load_mac_key(cfg.mac_key_file()));
  vel_filter_ = plant::low_pass1(cal_.velocity_filter_hz(), period_s_);
  latency_ns_.reserve(static_cast<size_t>(std::max(0.0, cfg.runtime().duration_s() / period_s_)) + 16);
}

Gateway::~Gateway() = default;

void Gateway::send_command(const double tau_nm[2], bool enable, bool reset) {
  CommandFrame c;
  c.seq = ++cmd_seq_;
  for (int i = 0; i < 2; ++i) {
    const double n = enable ? std::nearbyint(tau_nm[i] / cal_.torque_nm_per_count(i)) : 0.0;
    c.torque_dac_counts[i] = static_cast<int16_t>(std::clamp(n, -double(cal_.torque_max_count()), double(cal_.torque_max_count())));
    last_tau_nm_[i] = c.torque_dac_counts[i] * cal_.torque_nm_per_count(i);
  }
  c.flags = reset ? kCommandReset : enable ? kCommandEnable : 0;
  if (!enable && !reset) ++n_.safe_commands;
  uint8_t b[kCommandFrameSize + kAuthSize];
  if (mac_) {
    encode(c, session_, *mac_, b);
    sock_.send(b, kCommandFrameSize + kAuthSize);
  } else {
    encode(c, b);
    sock_.send(b, kCommandFrameSize);
  }
  if (!reset) last_cmd_ = c;
}

bool Gateway::take(const uint8_t* p, long n, StateFrame* f) {
  if (n == UdpSocket::kForeign) {
    ++n_.foreign;  // another sender, whatever it carries (a forger's valid CRC and next seq too)
    return false;
  }
  if (n < 0) return false;
  uint64_t session = 0;
  const ParseStatus s = mac_ ? decode(p, static_cast<size_t>(n), *mac_, f, &session) : decode(p, static_cast<size_t>(n), f);
  switch (s) {
    case ParseStatus::kOk: break;
    case ParseStatus::kBadChecksum: ++n_.bad_checksum; return false;
    case ParseStatus::kUnknownVersion: ++n_.bad_version; return false;
    case ParseStatus::kBadMac: ++n_.bad_mac; return false;
    case ParseStatus::kShort:
    case ParseStatus::kLong: last_bad_size_ = static_cast<size_t>(n); ++n_.bad_frame; return false;
    default: ++n_.bad_frame; return false;
  }
  // Authenticated, but of another session: a frame recorded before the last reset, replayed.
  if (mac_ && session != session_) {
    ++n_.old_session;
    return false;
  }
  return true;
}

bool Gateway::plausible(const StateFrame& f) {
  const bool first = f.seq == 0;  // the reset's answer: the robot back at its initial state
  const uint32_t gap = first ? 1 : f.seq - st_.seq;
  int kind = 0, index = 0;
  double value = 0, bound = 0;
  for (int i = 0; i < 2 && kind == 0; ++i) {
    const double q = (f.encoder_counts[i] - at(cal_.encoder_offset_counts(), i, 0.0)) / cal_.counts_per_rad(i);
    if (q < bounds_.q_min_rad[i] || q > bounds_.q_max_rad[i]) {
      kind = 1, index = i, value = q, bound = q < bounds_.q_min_rad[i] ? bounds_.q_min_rad[i] : bounds_.q_max_rad[i];
    } else if (armed_ && !first) {
      // The jump since the newest accepted frame, against the fastest speed over the frames between
      // (two encoder counts of quantization allowed).
      const double dt = gap * period_s_;
      const double speed = std::abs(q - q_rad_[i]) / dt;
      if (speed > bounds_.qd_max_rad_s[i] + 2.0 / (cal_.counts_per_rad(i) * dt))
        kind = 2, index = i, value = speed, bound = bounds_.qd_max_rad_s[i];
    }
  }
  // The 12-bit force ADC's counts (PROTOCOL.md): anything outside [-2048, 2047] came from no ADC.
  for (int i = 0; i < 2 && kind == 0; ++i)
    if (f.force_adc_counts[i] < -2048 || f.force_adc_counts[i] > 2047)
      kind = 3, index = i, value = f.force_adc_counts[i], bound = f.force_adc_counts[i] < 0 ? -2048 : 2047;
  if (kind == 0) {
    fault_run_ = 0;
    return true;
  }
  ++n_.implausible;
  const uint32_t limit = cfg_.sensor_fault_frames() > 0 ? cfg_.sensor_fault_frames() : 3;
  if (++fault_run_ >= limit && !link_dead_) {
    link_dead_ = true;  // torque 0 from now on, as a dead link
    sensor_failed_ = true;
    // What failed it, for the message (no formatting in the step).
    fault_kind_ = kind, fault_index_ = index, fault_value_ = value, fault_bound_ = bound, fault_failed_run_ = fault_run_;
  }
  return false;
}

void Gateway::reset() {
  armed_ = false;
  wd_.reset();
  estop_latched_ = false;
  g_estop_signal.store(false);
  link_dead_ = false;
  sensor_failed_ = false;
  missing_run_ = 0;
  fault_run_ = 0;
  last_valid_ns_ = 0;
  last_tau_nm_[0] = last_tau_nm_[1] = 0.0;
  // A new session: frames authenticated before this reset are refused from now on.
  uint64_t s = 0;
  if (::getrandom(&s, sizeof s, 0) != static_cast<ssize_t>(sizeof s)) s = static_cast<uint64_t>(steady_now_ns());
  session_ = s == session_ ? s + 1 : s;
  const config::RuntimeConfig& rt = cfg_.runtime();
  const int64_t deadline = steady_now_ns() + static_cast<int64_t>(reset_window_s(rt) * 1e9);
  const GatewayCounters before = n_;
  uint8_t buf[256];
  while (!stop_requested()) {
    const double none[2] = {0.0, 0.0};
    send_command(none, false, true);
    const int64_t until = steady_now_ns() + 20'000'000;
    for (int64_t left; (left = until - steady_now_ns()) > 0;) {
      const long n = sock_.recv(buf, sizeof buf, left, false);
      StateFrame f;
      if (take(buf, n, &f) && f.seq == 0 && plausible(f)) {
        armed_ = true;
        st_ = f;
        accept(f, steady_now_ns());
        std::fprintf(stderr, "gateway: link armed in period %llu: the robot at %s answered the reset%s\n",
                     period_of(reads_ + 1), cfg_.robot_address().c_str(), mac_ ? " (frames authenticated)" : "");
        return;
      }
    }
    if (steady_now_ns() > deadline) {
      // What came instead of the answer says where to look.
      std::string why;
      if (n_.foreign > before.foreign)
        why += "; " + std::to_string(n_.foreign - before.foreign) + " datagrams came from other addresses (the last from " +
               sock_.last_sender() + "), refused: state frames are taken from robot_address only";
      if (n_.bad_frame > before.bad_frame && last_bad_size_ > 0)
        why += "; datagrams of " + std::to_string(last_bad_size_) + " bytes came where " +
               std::to_string(kStateFrameSize + (mac_ ? kAuthSize : 0)) + " were expected (mac_key_file set on one side only?)";
      if (n_.bad_mac > before.bad_mac)
        why += "; " + std::to_string(n_.bad_mac - before.bad_mac) + " frames failed the MAC (not the robot's key?)";
      if (n_.implausible > before.implausible) why += "; its answers were impossible readings (sensor fault)";
      if (n_.state_frames == before.state_frames && why.empty())
        why = mac_ ? "; nothing came back (is the robot there, with the same mac_key_file? a robot without the key "
                     "drops every authenticated frame)"
                   : "; nothing came back (is the robot there, without a mac_key_file of its own?)";
      throw std::runtime_error("gateway: the robot at " + cfg_.robot_address() + " did not answer a reset within " +
                               std::to_string(reset_window_s(rt)) + " s" + why);
    }
  }
}

void Gateway::accept(const StateFrame& f, int64_t rx_ns) {
  const bool first = f.seq == 0;
  const uint32_t gap = first ? 1 : f.seq - st_.seq;
  bool same = true;
  for (int i = 0; i < 2; ++i) {
    const double q = (f.encoder_counts[i] - at(cal_.encoder_offset_counts(), i, 0.0)) / cal_.counts_per_rad(i);
    if (first) {
      qd_rad_s_[i] = 0.0;
    } else {
      // The robot's velocity estimate (plant/plant.h): filtered difference of the quantized angle.
      const double raw = (q - q_rad_[i]) / (gap * period_s_);
      qd_rad_s_[i] = vel_filter_.step(qd_rad_s_[i], raw);
    }
    q_prev_rad_[i] = q_rad_[i];
    q_rad_[i] = q;
    force_n_[i] = f.force_adc_counts[i] * cal_.force_n_per_count(i) - at(cal_.force_offset_n(), i, 0.0);
    same = same && f.encoder_counts[i] == st_.encoder_counts[i] && f.force_adc_counts[i] == st_.force_adc_counts[i];
  }
  // A frozen sensor repeats every count while the robot's clock goes on. An arm at rest repeats its
  // encoder counts too, but its force ADC moves with the sensor's noise at every fresh sample: frozen
  // is no count changing over frozen_fresh_samples fresh force samples (gateway/PROTOCOL.md).
  force_fresh_ = (f.status & kStatusForceFresh) != 0;
  if (first || !same) same_fresh_run_ = 0;
  else if (force_fresh_) ++same_fresh_run_;
  if (!first && same && cfg_.frozen_fresh_samples() > 0 && same_fresh_run_ >= cfg_.frozen_fresh_samples()) ++n_.frozen;
  st_ = f;
  st_rx_ns_ = rx_ns;
  fresh_ = true;
  ++n_.state_frames;
}

bool Gateway::receive(int64_t timeout_ns) {
  uint8_t buf[256];
  const int64_t until = steady_now_ns() + timeout_ns;
  bool got = false;
  // At most this many datagrams a call: a flood (of forged frames, say) cannot hold the step.
  constexpr int kMaxDatagrams = 256;
  for (int i = 0; i < kMaxDatagrams; ++i) {
    const int64_t left = got ? 0 : std::max<int64_t>(0, until - steady_now_ns());
    const long n = sock_.recv(buf, sizeof buf, left, false);
    if (n == UdpSocket::kNone) {
      if (got || steady_now_ns() >= until) return got;
      continue;
    }
    StateFrame f;
    if (take(buf, n, &f)) {
      if (f.seq <= st_.seq) {
        ++n_.out_of_order;  // stale, duplicated, reordered or replayed: never acted on
      } else if (plausible(f)) {  // an impossible reading is not published (and does not advance the seq)
        accept(f, steady_now_ns());
        got = true;
      }
    }
    if (!got && steady_now_ns() >= until) return false;
  }
  return got;
}

void Gateway::read(PlantReading* r) {
  if (!armed_) reset();
  ++reads_;
  if (reads_ > 1) {
    // Real time: the robot's frame of this period, waited for a fraction of the period only.
    const double wait_s = realtime_ ? std::min(cfg_.reply_timeout_s(), 0.5 * period_s_) : cfg_.reply_timeout_s();
    const bool got = receive(0) || (!fresh_ && receive(static_cast<int64_t>(wait_s * 1e9)));
    if (!fresh_ && !got) {
      ++n_.missing;
      const uint32_t dead = cfg_.dead_link_frames() > 0 ? cfg_.dead_link_frames() : 50;
      if (++missing_run_ >= dead && !link_dead_) link_dead_ = true;
    } else {
      missing_run_ = 0;
    }
  }
  auto& js = r->joint_state;
  auto& raw = r->raw_wrench;
  for (int i = 0; i < 2; ++i) {
    js.q_rad[i] = q_rad_[i];
    js.qd_rad_s[i] = qd_rad_s_[i];
    raw.force_n[i] = force_n_[i];
  }
  raw.fresh = fresh_ && force_fresh_;
  fresh_ = false;
}

bool Gateway::estop_engaged() {
  const bool by_signal = g_estop_signal.load();
  const bool by_file = !cfg_.estop_file().empty() && ::access(cfg_.estop_file().c_str(), F_OK) == 0;
  if (by_signal || by_file) estop_latched_ = true;
  if (estop_latched_ && !estop_said_) {  // once, when it engages: an operator reads why the arm went limp
    estop_said_ = true;
    std::fprintf(stderr, "gateway: EMERGENCY STOP engaged in period %llu (%s%s): torque 0, latched until a reset (%s%sSIGUSR2)\n",
                 period_of(reads_), by_file ? "the estop file exists: " : by_signal ? "SIGUSR1" : "requested",
                 by_file ? cfg_.estop_file().c_str() : "", cfg_.reset_file().empty() ? "" : cfg_.reset_file().c_str(),
                 cfg_.reset_file().empty() ? "" : " appearing, or ");
  }
  return estop_latched_;
}

bool Gateway::reset_requested() {
  bool r = g_reset_signal.exchange(false);
  if (!cfg_.reset_file().empty() && ::access(cfg_.reset_file().c_str(), F_OK) == 0) {
    ::unlink(cfg_.reset_file().c_str());  // one reset per appearance
    r = true;
  }
  return r;
}

void Gateway::clear_latches() {
  wd_.reset();
  estop_latched_ = false;
  estop_said_ = false;
  g_estop_signal.store(false);
  valid_since_reset_ = false;
  last_tau_nm_[0] = last_tau_nm_[1] = 0.0;
  ++n_.resets;
  std::fprintf(stderr, "gateway: reset in period %llu: watchdog and emergency-stop latches cleared; torque from the "
               "next valid command\n", period_of(reads_));
}

void Gateway::write(const double tau_nm[2]) { apply(tau_nm, true); }

void Gateway::hold(const double tau_nm[2]) { apply(tau_nm, false); }

void Gateway::apply(const double tau_in_nm[2], bool fresh) {
  const int64_t now = steady_now_ns();
  if (reset_requested()) clear_latches();
  bool finite = true;
  for (int i = 0; i < 2; ++i) finite = finite && std::isfinite(tau_in_nm[i]);
  if (!finite) {
    ++n_.nonfinite;
    wd_.drop_held();  // a broken controller's last command is not replayed either
  }
  // A held command is not a new one: it does not feed the watchdog.
  const bool valid = fresh && finite;
  // Real time: a driver that stalls longer than watchdog_timeout_s has lost the loop.
  if (realtime_ && last_valid_ns_ != 0 && cfg_.watchdog_timeout_s() > 0 && !wd_.latched() &&
      now - last_valid_ns_ > static_cast<int64_t>(cfg_.watchdog_timeout_s() * 1e9)) {
    wd_.trip();
    wd_latched_read_ = reads_;
    refused_reported_ = false;
    std::fprintf(stderr,
                 "gateway: watchdog latched in period %llu: no valid command for %.1f ms of wall time (the last in "
                 "period %llu); torque 0 until an explicit reset\n",
                 period_of(reads_), 1e-6 * static_cast<double>(now - last_valid_ns_), period_of(last_valid_read_));
  }
  const bool was_latched = wd_.latched();
  // This period ends: with a new valid command, or the gap-th period in a row without one. (At the
  // read it is too early: a late command of the period before may still come before this one ends.)
  const WatchdogAction action = wd_.period(valid);
  if (valid) {
    held_tau_nm_[0] = tau_in_nm[0];
    held_tau_nm_[1] = tau_in_nm[1];
    last_valid_ns_ = now;
    last_valid_read_ = reads_;
    held_at_valid_ = wd_.counts().held;
    zero_reported_ = false;
    if (!valid_since_reset_ && !wd_.latched()) {
      valid_since_reset_ = true;
      std::fprintf(stderr, "gateway: torque enabled again in period %llu (the first valid command after the reset)\n",
                   period_of(reads_));
    }
    if (wd_.latched() && !refused_reported_) {
      refused_reported_ = true;
      std::fprintf(stderr, "gateway: valid commands again in period %llu, refused: the watchdog stays latched until "
                   "an explicit reset\n", period_of(reads_));
    }
  } else if (!was_latched && wd_.latched()) {
    wd_latched_read_ = reads_;
    refused_reported_ = false;
    std::fprintf(stderr,
                 "gateway: watchdog latched in period %llu: no valid command for %u periods (the last in period "
                 "%llu); torque 0 until an explicit reset\n",
                 period_of(reads_), wd_.gap(), period_of(last_valid_read_));
  } else if (action == WatchdogAction::kZero && !zero_reported_ && valid_since_reset_) {
    zero_reported_ = true;
    std::fprintf(stderr,
                 "gateway: torque 0 from period %llu: no valid command for %u periods (the last in period %llu, "
                 "held for %llu); the watchdog latches after %u in a row\n",
                 period_of(reads_), wd_.gap(), period_of(last_valid_read_),
                 static_cast<unsigned long long>(wd_.counts().held - held_at_valid_), wd_.latch_periods());
  }
  const WatchdogCounts& wc = wd_.counts();
  n_.held_periods = wc.held;
  n_.zeroed_periods = wc.zeroed;
  n_.longest_gap_periods = wc.longest_gap;
  n_.watchdog_trips = wc.trips;
  const bool estop = estop_engaged();
  if (estop) ++n_.estop;
  if (estop || link_dead_ || action == WatchdogAction::kLatched || action == WatchdogAction::kZero) {
    const double zero[2] = {0.0, 0.0};
    send_command(zero, false);
  } else {
    // This period's command, or the last valid one again (through every rule at today's state).
    double tau[2];
    for (int i = 0; i < 2; ++i) tau[i] = action == WatchdogAction::kApply ? tau_in_nm[i] : held_tau_nm_[i];
    bool clamped = false, rate = false, joint = false;
    const double max_step = cfg_.torque_rate_limit_nm_s() > 0 ? cfg_.torque_rate_limit_nm_s() * period_s_ : INFINITY;
    for (int i = 0; i < 2; ++i) {
      const double lim = at(cfg_.torque_limit_nm(), i, INFINITY);
      if (std::abs(tau[i]) > lim) {
        tau[i] = std::copysign(lim, tau[i]);
        clamped = true;
      }
      const double d = tau[i] - last_tau_nm_[i];
      if (std::abs(d) > max_step) {
        tau[i] = last_tau_nm_[i] + std::copysign(max_step, d);
        rate = true;
      }
      // Beyond a joint limit, torque may only drive the joint back.
      if ((q_rad_[i] < at(cfg_.joint_min_rad(), i, -INFINITY) && tau[i] < 0) ||
          (q_rad_[i] > at(cfg_.joint_max_rad(), i, INFINITY) && tau[i] > 0)) {
        tau[i] = 0.0;
        joint = true;
      }
    }
    const int cart = cartesian_limits(tau);
    n_.torque_clamped += clamped;
    n_.rate_clamped += rate;
    n_.joint_limited += joint;
    n_.workspace_limited += (cart & 1) != 0;
    n_.wall_limited += (cart & 2) != 0;
    send_command(tau, true);
  }
  if (st_rx_ns_ != 0) {
    if (latency_ns_.size() < latency_ns_.capacity()) latency_ns_.push_back(steady_now_ns() - st_rx_ns_);
    st_rx_ns_ = 0;
  }
  // Lockstep: the robot answers this command with the next state frame.
  if (!realtime_) receive(static_cast<int64_t>(cfg_.reply_timeout_s() * 1e9));
}

int Gateway::cartesian_limits(double tau_nm[2]) const {
  const plant::Vec2 q(q_rad_[0], q_rad_[1]);
  const plant::Vec2 x = plant::forward_kinematics(arm_, q);
  // The outward normal of every rule the tip is beyond, and which rule (1 workspace, 2 wall).
  plant::Vec2 n[6];
  int rule[6];
  int m = 0;
  if (cfg_.workspace_min_m_size() == 2 && cfg_.workspace_max_m_size() == 2) {
    for (int i = 0; i < 2; ++i) {
      const plant::Vec2 e = plant::Vec2::Unit(i);
      if (x[i] < cfg_.workspace_min_m(i)) n[m] = -e, rule[m++] = 1;
      if (x[i] > cfg_.workspace_max_m(i)) n[m] = e, rule[m++] = 1;
    }
  }
  if (cfg_.workspace_radius_m() > 0 && x.norm() > cfg_.workspace_radius_m()) n[m] = x.normalized(), rule[m++] = 1;
  if (cfg_.max_penetration_m() > 0 && x[0] + cfg_.tip_radius_m() - cfg_.wall_x_m() > cfg_.max_penetration_m())
    n[m] = plant::Vec2::UnitX(), rule[m++] = 2;
  if (m == 0) return 0;
  const plant::Mat2 J = plant::jacobian(arm_, q);
  int cut = 0;
  for (int i = 0; i < m; ++i) cut |= rule[i];
  if (std::abs(J.determinant()) < 1e-9) {  // singular: the tip force of a torque is unknown; 0 is safe
    tau_nm[0] = tau_nm[1] = 0.0;
    return cut;
  }
  // Statics τ = Jᵀ F (docs/design.md §3): the tip force the torque pushes with, its outward parts removed.
  plant::Vec2 F = J.transpose().lu().solve(plant::Vec2(tau_nm[0], tau_nm[1]));
  cut = 0;
  for (int pass = 0; pass < 4; ++pass) {  // non-orthogonal normals (box and radius): repeat until none pushes out
    bool any = false;
    for (int i = 0; i < m; ++i) {
      const double out = F.dot(n[i]);
      if (out > 1e-12) {
        F -= out * n[i];
        cut |= rule[i];
        any = true;
      }
    }
    if (!any) break;
    if (pass == 3) F.setZero();
  }
  if (cut == 0) return 0;
  plant::Vec2 t = J.transpose() * F;
  // Back within the torque limits by one common scale, which keeps the force's direction.
  double s = 1.0;
  for (int i = 0; i < 2; ++i) {
    const double lim = at(cfg_.torque_limit_nm(), i, INFINITY);
    if (std::abs(t[i]) > lim) s = std::min(s, lim / std::abs(t[i]));
  }
  tau_nm[0] = s * t[0];
  tau_nm[1] = s * t[1];
  return cut;
}

PlantHealth Gateway::health() const {
  PlantHealth h;
  h.clamped = n_.torque_clamped + n_.rate_clamped + n_.joint_limited + n_.workspace_limited + n_.wall_limited + n_.nonfinite;
  h.faults = n_.foreign + n_.bad_checksum + n_.bad_version + n_.bad_frame + n_.bad_mac + n_.old_session + n_.out_of_order +
             n_.implausible + n_.missing + n_.frozen + n_.watchdog_trips + (n_.estop > 0 ? 1 : 0);
  h.failed = link_dead_;
  // The cause first and only the counters that moved: Health carries 255 characters.
  std::string m;
  if (link_dead_ && sensor_failed_) {
    static const char* const kWhat[] = {"", "joint %d at %.4g rad, beyond %.4g", "joint %d moving %.4g rad/s, faster than %.4g",
                                        "force %d at %.0f counts, beyond %.0f"};
    char b[160];
    std::snprintf(b, sizeof b, kWhat[fault_kind_], fault_index_ + 1, fault_value_, fault_bound_);
    m = "sensor fault: " + std::to_string(fault_failed_run_) + " impossible state frames in a row (" + b + "); torque 0; ";
  } else if (link_dead_) {
    m = "link dead: no state frame for " + std::to_string(missing_run_) + " periods; ";
  }
  m += "state frames " + std::to_string(n_.state_frames);
  const std::pair<const char*, uint64_t> counts[] = {
      {"foreign", n_.foreign},             {"bad checksum", n_.bad_checksum},
      {"bad version", n_.bad_version},     {"bad frame", n_.bad_frame},
      {"bad mac", n_.bad_mac},             {"old session", n_.old_session},
      {"out of order", n_.out_of_order},   {"impossible", n_.implausible},
      {"missing", n_.missing},             {"frozen", n_.frozen},
      {"non-finite", n_.nonfinite},        {"torque clamped", n_.torque_clamped},
      {"rate clamped", n_.rate_clamped},   {"joint limited", n_.joint_limited},
      {"workspace limited", n_.workspace_limited}, {"wall limited", n_.wall_limited},
      {"held", n_.held_periods},           {"zeroed", n_.zeroed_periods},
      {"longest gap", n_.longest_gap_periods},
      {"watchdog trips", n_.watchdog_trips}, {"estop steps", n_.estop},
      {"safe commands", n_.safe_commands}, {"resets", n_.resets}};
  for (const auto& [what, n] : counts)
    if (n > 0) m += std::string(", ") + what + " " + std::to_string(n);
  h.message = std::move(m);
  return h;
}

std::string Gateway::end_fault() const {
  if (wd_.latched())
    return "the watchdog latched in period " + std::to_string(period_of(wd_latched_read_)) +
           " and was not reset: torque 0 for the last " +
           std::to_string(reads_ - wd_latched_read_ + 1) + " of " + std::to_string(reads_) + " periods";
  if (estop_latched_) return "the emergency stop was engaged at the end of the run (torque 0; not reset)";
  return "";
}

std::string Gateway::latency_summary() const {
  if (latency_ns_.empty()) return "no latency samples";
  const LatencyStats s = latency_stats(latency_ns_);
  char b[160];
  std::snprintf(b, sizeof b, "state frame -> command frame latency over %llu steps: p50 %.1f us, p99 %.1f us, max %.1f us",
                static_cast<unsigned long long>(s.samples), s.p50_us, s.p99_us, s.max_us);
  return b;
}

}  // namespace foresight::gateway
