// Speed and vertical actions as the simulator and core/flight_path.h fly them (issue 13):
// speed changes at the acceleration limit, climbs at the commanded vertical speed, levelling
// off at the altitude band.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "core/action_set.h"
#include "core/angles.h"
#include "core/flight_path.h"
#include "core/policy.h"
#include "core/simulator.h"
#include "tests/support/uav_builder.h"

namespace uavcr {
namespace {

using test_support::TrafficOf;
using test_support::LevelUav;

// UAV 0 advised action `a` of `set`, the others unadvised.
Decision Advise(const Traffic& traffic, const ActionSet& set, int a) {
  Decision d = HoldAll(traffic, set.size());
  d.uavs[0].advised = true;
  SetAction(set, traffic.uavs[0], a, &d.uavs[0]);
  return d;
}

TEST(ManoeuvreTest, SpeedUpRampsAtTheAccelerationLimit) {
  const ActionSet& set = *ActionSet::Builtin("paper_speed");
  Simulator sim(TrafficOf({LevelUav("A", 0.0, 0.0, 0.0, 10.0)}));
  sim.Apply(Advise(sim.traffic(), set, set.Find("FASTER")));
  const double a = kMaxAccelerationMps2;
  sim.Step(1.0);
  EXPECT_NEAR(sim.traffic().uavs[0].speed_mps, 10.0 + a, 1e-12);
  EXPECT_NEAR(sim.traffic().uavs[0].north_m, 10.0 + 0.5 * a, 1e-9);
  EXPECT_NEAR(sim.traffic().uavs[0].east_m, 0.0, 1e-9);
  sim.Step(1.0);
  // 3 m/s at 1.5 m/s^2: reached after exactly 2 s, and then held.
  EXPECT_EQ(sim.traffic().uavs[0].speed_mps, 13.0);
  EXPECT_NEAR(sim.traffic().uavs[0].north_m, 20.0 + 0.5 * a * 4.0, 1e-9);
  sim.Step(1.0);
  EXPECT_EQ(sim.traffic().uavs[0].speed_mps, 13.0);
  EXPECT_NEAR(sim.traffic().uavs[0].north_m, 23.0 + 13.0, 1e-9);
  EXPECT_EQ(sim.stats().action_counts[static_cast<size_t>(set.Find("FASTER"))], 1);
}

TEST(ManoeuvreTest, SlowDownRampsWithinOneStepWhenItFits) {
  const ActionSet& set = *ActionSet::Builtin("paper_speed");
  Simulator sim(TrafficOf({LevelUav("A", 0.0, 0.0, 90.0, 6.0)}));
  // 6 -> 5 m/s (the advisable floor): 2/3 s at 1.5 m/s^2, then 1/3 s at 5 m/s.
  sim.Apply(Advise(sim.traffic(), set, set.Find("SLOWER")));
  sim.Step(1.0);
  const double t = 1.0 / kMaxAccelerationMps2;
  const double expected = 6.0 * t - 0.5 * kMaxAccelerationMps2 * t * t + 5.0 * (1.0 - t);
  EXPECT_EQ(sim.traffic().uavs[0].speed_mps, 5.0);
  EXPECT_NEAR(sim.traffic().uavs[0].east_m, expected, 1e-9);
  EXPECT_NEAR(sim.traffic().uavs[0].north_m, 0.0, 1e-9);
}

TEST(ManoeuvreTest, TurnIsFlownFirstThenTheSpeedChanges) {
  const ActionSpec turn_fast{"TURN_FAST", 90.0, 3.0, 0.0};
  std::vector<ActionSpec> specs = ActionSet::Paper().specs();
  specs.push_back(turn_fast);
  const ActionSet set(specs);
  UavState u = LevelUav("A", 0.0, 0.0, 0.0, 10.0);
  const FlightPath p = PlanFlight(u, FlightCommand{90.0, 13.0, std::nullopt}, FlightLimits{}, 4.0);
  EXPECT_DOUBLE_EQ(p.turn_s, 1.0);  // 90 deg at 90 deg/s
  EXPECT_DOUBLE_EQ(p.accel_s, 2.0);
  const UavState end = EndState(u, p);
  EXPECT_EQ(end.speed_mps, 13.0);
  // The arc of radius v / w at 10 m/s, then 2 s of ramp and 1 s at 13 m/s eastward.
  const double r = 10.0 / (90.0 * kDegToRad);
  EXPECT_NEAR(end.north_m, r, 1e-9);
  EXPECT_NEAR(end.east_m, r + 2.0 * 10.0 + 0.5 * 1.5 * 4.0 + 13.0, 1e-9);
  EXPECT_EQ(set.Command(u, 3).speed_mps, 13.0);
}

TEST(ManoeuvreTest, ClimbFliesTheVerticalSpeedAndLevelsOffAtTheBand) {
  const ActionSet& set = *ActionSet::Builtin("paper_climb");
  Simulator sim(TrafficOf({LevelUav("A", 0.0, 0.0, 0.0, 10.0, 140.0)}));
  sim.Apply(Advise(sim.traffic(), set, set.Find("CLIMB")));
  sim.Step(1.0);
  EXPECT_NEAR(sim.traffic().uavs[0].alt_m, 140.0 + kClimbRateMps, 1e-12);
  EXPECT_EQ(sim.traffic().uavs[0].vertical_speed_mps, kClimbRateMps);
  for (int i = 0; i < 3; ++i) sim.Step(1.0);
  // 10 m to the top of the band at 2.5 m/s: level after 4 s, and level thereafter.
  EXPECT_NEAR(sim.traffic().uavs[0].alt_m, kAltitudeBandMaxM, 1e-9);
  EXPECT_EQ(sim.traffic().uavs[0].vertical_speed_mps, 0.0);
  for (int i = 0; i < 3; ++i) sim.Step(1.0);
  EXPECT_NEAR(sim.traffic().uavs[0].alt_m, kAltitudeBandMaxM, 1e-9);
  // The horizontal motion is untouched.
  EXPECT_NEAR(sim.traffic().uavs[0].north_m, 70.0, 1e-9);
}

TEST(ManoeuvreTest, DescentLevelsOffMidStepAtTheBandFloor) {
  const ActionSet& set = *ActionSet::Builtin("paper_climb");
  Simulator sim(TrafficOf({LevelUav("A", 0.0, 0.0, 0.0, 10.0, kAltitudeBandMinM + 1.0)}));
  sim.Apply(Advise(sim.traffic(), set, set.Find("DESCEND")));
  sim.Step(1.0);  // 1 m at 2.5 m/s: level after 0.4 s
  EXPECT_NEAR(sim.traffic().uavs[0].alt_m, kAltitudeBandMinM, 1e-9);
  EXPECT_EQ(sim.traffic().uavs[0].vertical_speed_mps, 0.0);
}

TEST(ManoeuvreTest, NoneLevelsOffInAVerticalSetAndLeavesClimbingTrafficAloneElsewhere) {
  const ActionSet& climb = *ActionSet::Builtin("paper_climb");
  UavState u = LevelUav("A", 0.0, 0.0, 0.0, 10.0, 100.0);
  u.vertical_speed_mps = 2.0;
  {
    Simulator sim(TrafficOf({u}));
    sim.Apply(Advise(sim.traffic(), climb, 1));
    sim.Step(1.0);
    EXPECT_EQ(sim.traffic().uavs[0].alt_m, 100.0);
    EXPECT_EQ(sim.traffic().uavs[0].vertical_speed_mps, 0.0);
  }
  {
    // The paper's set never commands vertical speed, band or not.
    u.alt_m = kAltitudeBandMaxM - 1.0;
    Simulator sim(TrafficOf({u}));
    sim.Apply(Advise(sim.traffic(), ActionSet::Paper(), 1));
    for (int i = 0; i < 5; ++i) sim.Step(1.0);
    EXPECT_NEAR(sim.traffic().uavs[0].alt_m, kAltitudeBandMaxM + 9.0, 1e-9);
  }
}

TEST(ManoeuvreTest, LevelOffAtTheBandKeepsAVerticalGapThatStraightDescentWouldLose) {
  // B descends toward A (30 m half-height); with the band floor at 135 m it levels 35 m above.
  const UavState a = LevelUav("A", 0.0, 0.0, 0.0, 0.0, 100.0);
  const UavState b = LevelUav("B", 100.0, 0.0, 0.0, 0.0, 140.0);
  const FlightPath pa = PlanFlight(a, a.track_deg, kMaxYawRateDegPerS, 20.0);
  const SeparationParams sep{};
  FlightLimits open;
  open.band_min_m = 0.0;
  const FlightPath descend = PlanFlight(b, FlightCommand{0.0, 0.0, -2.5}, open, 20.0);
  const PairPassage lost = PassPair(pa, descend, sep);
  EXPECT_TRUE(lost.los);
  EXPECT_EQ(lost.los_entries, 1);
  FlightLimits band;
  band.band_min_m = 135.0;
  const FlightPath level = PlanFlight(b, FlightCommand{0.0, 0.0, -2.5}, band, 20.0);
  EXPECT_DOUBLE_EQ(level.level_s, 2.0);
  const PairPassage kept = PassPair(pa, level, sep);
  EXPECT_FALSE(kept.los);
  EXPECT_EQ(kept.min_distance_m, std::numeric_limits<double>::infinity());
  EXPECT_NEAR(EndState(b, level).alt_m, 135.0, 1e-12);
}

// PassPair's minimum along speed changes agrees with dense sampling within its tolerance.
TEST(ManoeuvreTest, PassPairMinimumWhileAcceleratingMatchesDenseSampling) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const UavState ua = LevelUav("A", 0.0, 0.0, 360.0 * unit(rng), 5.0 + 10.0 * unit(rng));
    const UavState ub = LevelUav("B", 400.0 * unit(rng) - 200.0, 400.0 * unit(rng) - 200.0,
                            360.0 * unit(rng), 5.0 + 10.0 * unit(rng));
    const double duration = 4.0 * unit(rng) + 0.5;
    const FlightCommand ca{ua.track_deg + 90.0 * unit(rng) - 45.0, 5.0 + 10.0 * unit(rng),
                           std::nullopt};
    const FlightCommand cb{ub.track_deg + 90.0 * unit(rng) - 45.0, 5.0 + 10.0 * unit(rng),
                           std::nullopt};
    const FlightPath a = PlanFlight(ua, ca, FlightLimits{}, duration);
    const FlightPath b = PlanFlight(ub, cb, FlightLimits{}, duration);
    const PairPassage p = PassPair(a, b, SeparationParams{});
    double dense = std::numeric_limits<double>::infinity();
    constexpr int kSamples = 20000;
    for (int k = 0; k <= kSamples; ++k) {
      const double t = duration * k / kSamples;
      dense = std::min(dense, (PositionAt(b, t) - PositionAt(a, t)).norm());
    }
    EXPECT_NEAR(p.min_distance_m, dense, kArcDistanceTolM) << "trial " << trial;
    EXPECT_TRUE(PassPair(b, a, SeparationParams{}) == p) << "trial " << trial;
  }
}

}  // namespace
}  // namespace uavcr
