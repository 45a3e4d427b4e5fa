// The gateway's command watchdog on a real arm's terms (gateway/PROTOCOL.md, "Watchdog"): Franka's
// FCI rides through isolated late commands and stops the arm only after 20 periods in a row without
// one. Pure: one call per control period, no clock, no allocation.
#pragma once

#include <cstdint>

namespace foresight::gateway {

// What the gateway sends at the end of a period.
enum class WatchdogAction : uint8_t {
  kApply,    // this period's new valid command
  kHold,     // the last valid command again (at most hold_periods in a row)
  kZero,     // torque 0, unlatched: the hold ran out (or nothing may be held); the next valid command applies
  kLatched,  // torque 0, latched: only an explicit reset clears it
};

// What the watchdog counted, in control periods.
struct WatchdogCounts {
  uint64_t held = 0;          // periods in which the last valid command was replayed
  uint64_t zeroed = 0;        // periods sent as torque 0 without a latch (hold ran out, or nothing to hold)
  uint64_t longest_gap = 0;   // the longest run of periods in a row without a valid command
  uint64_t trips = 0;         // latches (period rule and trip())
};

// The state machine. A period ends either with a new valid command (gap 0) or without one: the
// gap-th period in a row without one holds (gap <= hold_periods and a command may be held), else
// zeroes, and the latch_periods-th latches (once armed: after arm_after_commands valid commands).
class Watchdog {
 public:
  // hold_periods < latch_periods (the configuration's checks); arm_after_commands: valid commands
  // before the latch rule arms (0: at once).
  Watchdog(uint32_t hold_periods, uint32_t latch_periods, uint64_t arm_after_commands)
      : hold_(hold_periods), latch_(latch_periods), arm_after_(arm_after_commands) {}
  // The end of one period: `valid` whether a new valid command came in it. What to send.
  WatchdogAction period(bool valid) {
    if (valid) {
      gap_ = 0;
      ++valid_commands_;
      holdable_ = true;
      return latched_ ? WatchdogAction::kLatched : WatchdogAction::kApply;
    }
    ++gap_;
    if (gap_ > n_.longest_gap) n_.longest_gap = gap_;
    if (!latched_ && gap_ >= latch_ && valid_commands_ >= arm_after_) trip();
    if (latched_) return WatchdogAction::kLatched;
    if (holdable_ && gap_ <= hold_) {
      ++n_.held;
      return WatchdogAction::kHold;
    }
    ++n_.zeroed;
    return WatchdogAction::kZero;
  }
  // The last valid command may not be replayed (a non-finite command came: the controller is
  // broken, not late): torque 0 until the next valid command.
  void drop_held() { holdable_ = false; }
  // Latches now (the wall-clock rule, which sees the time the period rule cannot).
  void trip() {
    if (latched_) return;
    latched_ = true;
    ++n_.trips;
  }
  // The explicit reset (or a re-armed link): the latch cleared, nothing held, the gap from 0; the
  // counts stay.
  void reset() {
    latched_ = false;
    holdable_ = false;
    gap_ = 0;
  }
  bool latched() const { return latched_; }
  // Periods in a row without a valid command, up to the last period() call.
  uint32_t gap() const { return gap_; }
  uint32_t hold_periods() const { return hold_; }
  uint32_t latch_periods() const { return latch_; }
  uint64_t valid_commands() const { return valid_commands_; }
  const WatchdogCounts& counts() const { return n_; }

 private:
  uint32_t hold_, latch_;
  uint64_t arm_after_;
  uint32_t gap_ = 0;
  uint64_t valid_commands_ = 0;
  bool holdable_ = false;  // a valid command came since the last reset or drop_held
  bool latched_ = false;
  WatchdogCounts n_;
};

}  // namespace foresight::gateway
