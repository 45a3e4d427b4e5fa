#include "force.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace foresight::estimator {

ForceModel make_force_model(const config::ForceEstimatorConfig& c) {
  ForceModel m;
  m.sample_hz = c.sample_hz();
  add_butterworth_lowpass(static_cast<int>(c.butterworth_order()), c.cutoff_hz(), c.sample_hz(), &m.filter);
  for (double f : c.notch_hz()) m.filter.add(notch(f, c.notch_q(), c.sample_hz()));
  m.bias_window_s = c.bias_window_s();
  m.contact_on_n = c.contact_on_n();
  m.contact_off_n = c.contact_off_n();
  if (!(m.contact_off_n < m.contact_on_n))
    throw std::invalid_argument("force estimator: contact_off_n must be below contact_on_n (hysteresis)");
  const double lb = c.onset_lookback_s();
  m.onset_lookback = std::clamp(static_cast<int>(std::lround(lb * c.sample_hz())), 1, kMaxOnsetLookback);
  m.rebias_after_contact = c.rebias_after_contact();
  return m;
}

ForceData make_force_data(const ForceModel& m) {
  ForceData d;
  reset(m, &d);
  return d;
}

void reset(const ForceModel& m, ForceData* d) {
  *d = ForceData{};
  d->filter = {m.filter, m.filter};
  d->filter[0].reset();
  d->filter[1].reset();
}

void request_rebias(ForceData* d) {
  d->sum_n[0] = d->sum_n[1] = 0.0;
  d->count = 0;
  d->collected_s = 0.0;
  d->collecting = true;
}

ForceOutput force_step(const ForceModel& m, ForceData* d, const ForceInput& in) {
  if (!d->started) {
    // Start the filters settled on the first reading so that the offset raises no transient.
    d->filter[0].settle(in.raw_n[0]);
    d->filter[1].settle(in.raw_n[1]);
    d->started = true;
  }
  // The filters see the raw reading and the bias is removed after them (both are linear, DC gain
  // 1): a new bias then applies at once, without a filter transient.
  const Vec2 filtered(d->filter[0].step(in.raw_n[0]), d->filter[1].step(in.raw_n[1]));

  if (m.rebias_after_contact && d->prev_expected && !in.contact_expected && !d->in_contact) request_rebias(d);
  d->prev_expected = in.contact_expected;

  // Bias window (§6.4: mean over a window, subtracted from every later sample): only while no
  // contact is expected and none is detected; each sensor sample counts once.
  if (d->collecting && !in.contact_expected && !d->in_contact) {
    d->collected_s += 1.0 / m.sample_hz;
    if (in.fresh) {
      d->sum_n[0] += in.raw_n[0];
      d->sum_n[1] += in.raw_n[1];
      ++d->count;
    }
    if (d->count > 0 && (!d->bias_ready)) {
      // Until the first window is full, the running mean is the best bias there is.
      d->bias_n[0] = d->sum_n[0] / static_cast<double>(d->count);
      d->bias_n[1] = d->sum_n[1] / static_cast<double>(d->count);
      d->bias_any = true;
    }
    if (d->collected_s >= m.bias_window_s - 0.5 / m.sample_hz && d->count > 0) {
      d->bias_n[0] = d->sum_n[0] / static_cast<double>(d->count);
      d->bias_n[1] = d->sum_n[1] / static_cast<double>(d->count);
      d->bias_ready = d->bias_any = true;
      d->collecting = false;  // the next window starts only on request
    }
  }

  ForceOutput out;
  out.bias_n = Vec2(d->bias_n[0], d->bias_n[1]);
  out.force_n = filtered - out.bias_n;
  out.bias_ready = d->bias_ready;

  // Look-back ring of the de-biased raw normal force and the tip.
  d->ring_tip[d->ring_head] = in.tip_m;
  d->ring_fn[d->ring_head] = in.raw_n[0] - d->bias_n[0];
  d->ring_head = (d->ring_head + 1) % kMaxOnsetLookback;
  if (d->ring_size < kMaxOnsetLookback) ++d->ring_size;

  // Contact decision with hysteresis on the filtered normal force (+x into the wall).
  const double fn = out.force_n[0];
  if (d->bias_any) {
    // An onset needs the unfiltered force above the threshold too: the notches ring after a fast
    // unloading, and that ringing alone must not read as a new contact.
    const double raw_fn = in.raw_n[0] - d->bias_n[0];
    if (!d->in_contact && fn > m.contact_on_n && raw_fn > m.contact_on_n) {
      d->in_contact = true;
      out.contact_event = true;
      ++d->onsets;
      // The filter detects late; the contact began where the unfiltered force last stood below
      // the loss threshold, so the tip is taken there (§6.4: the trigger corrects the wall model).
      const int n = std::min(d->ring_size, m.onset_lookback);
      int idx = (d->ring_head - 1 + kMaxOnsetLookback) % kMaxOnsetLookback;
      Vec2 tip = d->ring_tip[idx];
      for (int i = 0; i < n; ++i) {
        idx = (d->ring_head - 1 - i + 2 * kMaxOnsetLookback) % kMaxOnsetLookback;
        tip = d->ring_tip[idx];
        if (d->ring_fn[idx] <= m.contact_off_n) break;
      }
      d->onset_tip_m = tip;
    } else if (d->in_contact && fn < m.contact_off_n) {
      d->in_contact = false;
      out.contact_event = true;
      ++d->losses;
    }
  }
  out.in_contact = d->in_contact;
  out.onset_tip_m = d->onset_tip_m;
  return out;
}

double detection_delay_s(const ForceModel& m, double step_n) {
  ForceData d = make_force_data(m);
  ForceInput in;
  in.raw_n = Vec2::Zero();
  const int settle = static_cast<int>(m.bias_window_s * m.sample_hz) + 2;
  for (int i = 0; i < settle; ++i) force_step(m, &d, in);
  in.raw_n[0] = step_n;
  in.contact_expected = true;
  const int max_steps = static_cast<int>(m.sample_hz);  // 1 s
  for (int i = 0; i < max_steps; ++i) {
    const ForceOutput o = force_step(m, &d, in);
    if (o.in_contact) return static_cast<double>(i) / m.sample_hz;
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace foresight::estimator
