#include "emulator.h"

#include <cmath>
#include <cstdio>
#include <ctime>
#include <numbers>

#include "gateway_config.h"
#include "runtime.h"

namespace foresight::gateway {

EmulatorRobot::EmulatorRobot(const config::PlantConfig& plant) : model_(plant::make_plant_model(plant)) {
  for (int i = 0; i < 2; ++i) dac_lsb_nm_[i] = model_.amp_quant[i].lsb;  // 8-bit DAC over ±limit
  plant::reset(model_, &data_);
}

StateFrame EmulatorRobot::reset() {
  plant::reset(model_, &data_);
  seq_ = 0;
  return frame(0);
}

StateFrame EmulatorRobot::step(const CommandFrame& c, bool watchdog_latched) {
  const bool on = (c.flags & kCommandEnable) && !watchdog_latched;
  const plant::Vec2 tau(on ? c.torque_dac_counts[0] * dac_lsb_nm_[0] : 0.0,
                        on ? c.torque_dac_counts[1] * dac_lsb_nm_[1] : 0.0);
  const uint64_t clamped = data_.clamped_commands;
  plant::step_control_period(model_, &data_, tau);
  ++seq_;
  uint32_t status = 0;
  if (on) status |= kStatusEnabled;
  if (watchdog_latched) status |= kStatusWatchdog;
  if (data_.clamped_commands != clamped) status |= kStatusClamped;
  return frame(status);
}

StateFrame EmulatorRobot::frame(uint32_t status) const {
  const plant::PlantOutputs& o = plant::outputs(data_);
  StateFrame f;
  f.seq = seq_;
  f.stamp_ns = static_cast<uint64_t>(std::llround(o.t_s * 1e9));
  for (int i = 0; i < 2; ++i) {
    // The plant's encoders already quantize to whole counts; this only names the count.
    const double step_rad = 2.0 * std::numbers::pi / model_.counts_per_rev[i];
    f.encoder_counts[i] = static_cast<int32_t>(std::llround(o.q_meas_rad[i] / step_rad));
    f.force_adc_counts[i] = static_cast<int16_t>(std::llround(o.force_meas_n[i] / model_.force_adc.lsb));
  }
  if (o.force_fresh) status |= kStatusForceFresh;
  f.status = status;
  return f;
}

Emulator::Emulator(const config::EmulatorConfig& cfg)
    : cfg_(cfg), robot_(cfg.plant()), sock_(static_cast<uint16_t>(cfg.listen_port())), rng_(cfg.seed()) {
  if (!cfg.gateway_address().empty()) {
    sock_.set_peer(cfg.gateway_address());
    sock_.set_only_from_peer(true);
  }
  if (!cfg.mac_key_file().empty()) mac_ = std::make_unique<FrameMac>(load_mac_key(cfg.mac_key_file()));
}

Emulator::~Emulator() = default;

bool Emulator::handle(const uint8_t* p, long n, CommandFrame* c) {
  if (n == UdpSocket::kForeign) {
    ++n_.foreign;
    return false;
  }
  if (n < 0) return false;
  const auto& fl = cfg_.faults();
  if (fl.dead_from_frame() > 0 && frames_ >= fl.dead_from_frame()) return false;  // a dead link hears nothing
  uint64_t session = 0;
  const ParseStatus s = mac_ ? decode(p, static_cast<size_t>(n), *mac_, c, &session) : decode(p, static_cast<size_t>(n), c);
  if (s != ParseStatus::kOk) {
    ++(s == ParseStatus::kBadMac ? n_.bad_mac : n_.bad_frames);
    // A frame of the other mode's size: the two sides disagree on the MAC (said once).
    const size_t other = mac_ ? kCommandFrameSize : kCommandFrameSize + kAuthSize;
    if (static_cast<size_t>(n) == other && !size_reported_) {
      size_reported_ = true;
      std::fprintf(stderr, "emulator: command frames of %ld bytes where %zu were expected: mac_key_file is set on %s only\n",
                   n, kCommandFrameSize + (mac_ ? kAuthSize : 0), mac_ ? "the emulator" : "the gateway");
    }
    return false;
  }
  const bool reset = (c->flags & kCommandReset) != 0;
  if (mac_) {
    // A reset starts its session. While the link is live only a newer command's does (a replayed
    // reset is older); once the robot has stopped (its watchdog latched, or before the first) any
    // authenticated reset does: a gateway started again counts its commands from 1.
    if (reset && !reset_open_ && have_cmd_ && c->seq <= last_cmd_seq_) {
      ++n_.old_session;
      return false;
    }
    if (!reset && session != session_) {
      ++n_.old_session;
      return false;
    }
    if (reset) session_ = session;
  }
  // Stale, duplicated and reordered commands are never applied; a reset re-arms from any seq.
  if (have_cmd_ && c->seq <= last_cmd_seq_ && !reset) {
    ++n_.stale_commands;
    return false;
  }
  // Without gateway_address, the first valid reset's sender is the only one heard from then on.
  if (reset && !sock_.only_from_peer()) {
    sock_.adopt_last_sender();
    sock_.set_only_from_peer(true);
  }
  have_cmd_ = true;
  last_cmd_seq_ = c->seq;
  return true;
}

void Emulator::send(StateFrame f) {
  const auto& fl = cfg_.faults();
  const uint64_t i = frames_++;
  // Every draw is made for every frame, so that one fault's setting leaves the others' draws alone.
  const double r_lost = u01_(rng_), r_delay = u01_(rng_), r_dup = u01_(rng_), r_reorder = u01_(rng_),
               r_corrupt = u01_(rng_);
  const uint64_t bit = rng_() % (kStateFrameSize * 8);
  if (fl.dead_from_frame() > 0 && i >= fl.dead_from_frame()) {
    ++n_.dead;
    return;
  }
  if (fl.frozen_frames() > 0 && i >= fl.frozen_from_frame() && i < fl.frozen_from_frame() + fl.frozen_frames()) {
    if (i == fl.frozen_from_frame()) frozen_ = f;
    for (int j = 0; j < 2; ++j) {
      f.encoder_counts[j] = frozen_.encoder_counts[j];
      f.force_adc_counts[j] = frozen_.force_adc_counts[j];
    }
    ++n_.frozen;
  }
  std::vector<uint8_t> b(kStateFrameSize + (mac_ ? kAuthSize : 0));
  if (mac_) encode(f, session_, *mac_, b.data());
  else encode(f, b.data());
  if (r_corrupt < fl.corrupted()) {
    b[bit / 8] ^= static_cast<uint8_t>(1u << (bit % 8));
    ++n_.corrupted;
  }
  if (r_lost < fl.lost()) {
    ++n_.lost;
  } else if (r_delay < fl.delayed()) {
    ++n_.delayed;
    pending_.push_back({i + std::max<uint64_t>(1, fl.delay_frames()), std::move(b)});
  } else if (r_reorder < fl.reordered()) {
    ++n_.reordered;
    pending_.push_back({i + 1, std::move(b)});
  } else {
    sock_.send(b.data(), b.size());
    if (r_dup < fl.duplicated()) {
      ++n_.duplicated;
      sock_.send(b.data(), b.size());
    }
  }
  flush_due();
}

void Emulator::flush_due() {
  for (auto it = pending_.begin(); it != pending_.end();) {
    if (it->due < frames_) {
      sock_.send(it->bytes.data(), it->bytes.size());
      it = pending_.erase(it);
    } else {
      ++it;
    }
  }
}

int Emulator::run(const std::atomic<bool>* stop) {
  const auto& rt = cfg_.plant().runtime();
  const double period_s = rt.control_period_s();
  const int64_t period_ns = static_cast<int64_t>(period_s * 1e9 + 0.5);
  const uint64_t total = static_cast<uint64_t>(std::llround(rt.duration_s() / period_s));
  // Never shorter than the slowest start a gateway tolerates (gateway_config.h): a slow start's
  // reset must still find the robot.
  const int64_t idle_ns = static_cast<int64_t>(emulator_idle_limit_s(cfg_) * 1e9);
  // Real time: the run's steps served, a link this quiet means the gateway has ended.
  constexpr int64_t kEndQuietNs = 250'000'000;
  const uint32_t wd_periods = cfg_.watchdog_periods() > 0 ? cfg_.watchdog_periods() : 20;
  auto stopped = [&] { return (stop && stop->load()) || stop_requested(); };
  uint8_t buf[256];
  CommandFrame c;
  int64_t last_rx_ns = steady_now_ns();
  bool armed = false;

  if (cfg_.lockstep()) {
    // One physics step per command frame: the run is as deterministic as the commands.
    while (!stopped() && n_.steps < total) {
      const long n = sock_.recv(buf, sizeof buf, 50'000'000, true);
      const int64_t now = steady_now_ns();
      if (!handle(buf, n, &c)) {
        if (now - last_rx_ns > idle_ns) break;
        continue;
      }
      last_rx_ns = now;
      if (c.flags & kCommandReset) {
        armed = true;
        reset_open_ = false;
        send(robot_.reset());
      } else if (armed) {
        ++n_.commands;
        ++n_.steps;
        send(robot_.step(c, false));
      }
    }
    return 0;
  }

  // Real time: wait for the gateway's reset, then one step per period under the newest command.
  while (!stopped() && !armed) {
    const long n = sock_.recv(buf, sizeof buf, 50'000'000, true);
    if (handle(buf, n, &c) && (c.flags & kCommandReset)) armed = true;
    else if (steady_now_ns() - last_rx_ns > idle_ns) return 0;
  }
  reset_open_ = false;
  send(robot_.reset());
  CommandFrame held{};  // torque 0, disabled
  uint64_t since_cmd = 0;
  bool latched = false;
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  last_rx_ns = steady_now_ns();
  // The gateway's run starts at its reset; the link going idle ends this one.
  while (!stopped() && n_.steps < 2 * total) {
    next.tv_nsec += period_ns;
    while (next.tv_nsec >= 1000000000) {
      next.tv_nsec -= 1000000000;
      ++next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    bool got = false, reset = false;
    long n = 0;
    for (int i = 0; i < 256 && (n = sock_.recv(buf, sizeof buf, 0, true)) != UdpSocket::kNone; ++i) {  // a flood cannot hold the period
      if (!handle(buf, n, &c)) continue;
      if (c.flags & kCommandReset) {
        reset = true;
        latched = false;
        reset_open_ = false;
        held = CommandFrame{};
      } else {
        held = c;
        ++n_.commands;
      }
      got = true;
    }
    const int64_t now = steady_now_ns();
    if (got) last_rx_ns = now;
    since_cmd = got ? 0 : since_cmd + 1;
    // The robot's own watchdog: torque 0 until the gateway resets it.
    if (since_cmd >= wd_periods && !latched) {
      latched = true;
      reset_open_ = true;  // stopped: a gateway started again may reset it
      ++n_.watchdog_trips;
    }
    if (now - last_rx_ns > (n_.steps >= total ? kEndQuietNs : idle_ns)) break;
    if (reset) {
      send(robot_.reset());  // the reset's answer (seq 0) this period: a gateway re-arming its link waits for it
      continue;
    }
    ++n_.steps;
    send(robot_.step(held, latched));
  }
  return 0;
}

}  // namespace foresight::gateway
