// The watchdog's state machine alone (gateway/watchdog.h): the last valid command held for
// hold_periods, then torque 0 unlatched, a latch after latch_periods in a row until the reset, and
// what it counts. Pure: no sockets, no clock.
#include <gtest/gtest.h>

#include <vector>

#include "watchdog.h"

namespace foresight::gateway {
namespace {

using A = WatchdogAction;

// The actions of a sequence of periods ('v': a valid command came, '.': none).
std::vector<A> run(Watchdog& w, const char* periods) {
  std::vector<A> out;
  for (const char* p = periods; *p; ++p) out.push_back(w.period(*p == 'v'));
  return out;
}

TEST(Watchdog, AGapHoldsThenZeroesThenLatchesAndOnlyTheResetClearsIt) {
  Watchdog w(3, 8, 0);
  EXPECT_EQ(run(w, "v"), std::vector<A>{A::kApply});
  // Periods 1-3 of the gap replay the last command, 4-7 send torque 0 unlatched, the 8th latches.
  EXPECT_EQ(run(w, "........"),
            (std::vector<A>{A::kHold, A::kHold, A::kHold, A::kZero, A::kZero, A::kZero, A::kZero, A::kLatched}));
  EXPECT_TRUE(w.latched());
  EXPECT_EQ(w.gap(), 8u);
  // Latched: valid commands are refused, and the gap ends (the controller is back) but not the latch.
  EXPECT_EQ(run(w, "vv.."), (std::vector<A>{A::kLatched, A::kLatched, A::kLatched, A::kLatched}));
  EXPECT_EQ(w.counts().trips, 1u);
  // The reset: nothing is held from before it; torque from the next valid command.
  w.reset();
  EXPECT_FALSE(w.latched());
  EXPECT_EQ(run(w, ".v."), (std::vector<A>{A::kZero, A::kApply, A::kHold}));
}

TEST(Watchdog, AGapShorterThanTheLatchRidesThroughAndTheCommandResumes) {
  Watchdog w(5, 20, 0);
  run(w, "vvv");
  // A 7-period gap (a 7 ms stall at 1 kHz): 5 held, 2 zeroed, no latch; the next command applies.
  EXPECT_EQ(run(w, ".......v"),
            (std::vector<A>{A::kHold, A::kHold, A::kHold, A::kHold, A::kHold, A::kZero, A::kZero, A::kApply}));
  EXPECT_FALSE(w.latched());
  // 19 in a row still ride through; the 20th latches.
  EXPECT_EQ(run(w, "...................v").back(), A::kApply);
  EXPECT_FALSE(w.latched());
  EXPECT_EQ(run(w, "....................").back(), A::kLatched);
  EXPECT_EQ(w.counts().held, 5u + 5u + 5u);
  EXPECT_EQ(w.counts().zeroed, 2u + 14u + 14u);
  EXPECT_EQ(w.counts().longest_gap, 20u);
  EXPECT_EQ(w.counts().trips, 1u);
}

TEST(Watchdog, TheLongestGapCountsLatchedPeriodsToo) {
  Watchdog w(1, 3, 0);
  run(w, "v..v.....v");
  EXPECT_EQ(w.counts().longest_gap, 5u);
  EXPECT_EQ(w.counts().held, 2u);
  EXPECT_EQ(w.counts().zeroed, 1u + 1u);  // period 2 of the first gap; period 2 of the second (3 latched)
  EXPECT_EQ(w.counts().trips, 1u);
}

TEST(Watchdog, NothingIsHeldBeforeTheFirstCommandOrAfterANonFiniteOne) {
  Watchdog w(5, 20, 0);
  EXPECT_EQ(run(w, ".."), (std::vector<A>{A::kZero, A::kZero}));
  run(w, "v");
  w.drop_held();  // a NaN came: not a command to replay
  EXPECT_EQ(run(w, "..v."), (std::vector<A>{A::kZero, A::kZero, A::kApply, A::kHold}));
}

TEST(Watchdog, TheLatchArmsAfterTheFirstCommandsButHoldAndZeroAlwaysApply) {
  Watchdog w(2, 4, 3);
  EXPECT_EQ(run(w, "v......."),
            (std::vector<A>{A::kApply, A::kHold, A::kHold, A::kZero, A::kZero, A::kZero, A::kZero, A::kZero}));
  EXPECT_FALSE(w.latched()) << "a cold start's slow first periods do not latch";
  EXPECT_EQ(run(w, "vv....").back(), A::kLatched);  // 3 valid commands: armed
}

TEST(Watchdog, TripLatchesAtOnceAndCountsOnce) {
  Watchdog w(5, 20, 0);
  run(w, "v");
  w.trip();
  w.trip();
  EXPECT_TRUE(w.latched());
  EXPECT_EQ(w.counts().trips, 1u);
  EXPECT_EQ(run(w, "v"), std::vector<A>{A::kLatched});
}

}  // namespace
}  // namespace foresight::gateway
