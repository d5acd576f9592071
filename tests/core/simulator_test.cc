#include "core/simulator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "core/angles.h"

namespace uavcr {
namespace {

UavState Uav(const char* id, double east, double north, double track, double speed) {
  UavState u;
  u.id = id;
  u.east_m = east;
  u.north_m = north;
  u.alt_m = 100.0;
  u.track_deg = track;
  u.intended_track_deg = track;
  u.speed_mps = speed;
  return u;
}

Traffic Make(std::vector<UavState> uavs) {
  Traffic t;
  t.uavs = std::move(uavs);
  return t;
}

TEST(SimulatorTest, StraightFlightIsAnalytic) {
  UavState u = Uav("A", 10.0, -20.0, 30.0, 12.0);
  u.vertical_speed_mps = 1.5;
  Simulator sim(Make({u}));
  for (int i = 0; i < 10; ++i) sim.Step();
  const UavState& s = sim.traffic().uavs[0];
  EXPECT_NEAR(s.east_m, 10.0 + 12.0 * std::sin(30.0 * kDegToRad) * 10.0, 1e-9);
  EXPECT_NEAR(s.north_m, -20.0 + 12.0 * std::cos(30.0 * kDegToRad) * 10.0, 1e-9);
  EXPECT_NEAR(s.alt_m, 115.0, 1e-9);
  EXPECT_DOUBLE_EQ(s.track_deg, 30.0);
  EXPECT_NEAR(sim.time_s(), 10.0, 1e-12);
}

TEST(SimulatorTest, FifteenDegreeTurnIsReachedAfterOneSixthSecond) {
  Simulator sim(Make({Uav("A", 0.0, 0.0, 0.0, 10.0)}));
  sim.CommandTrack(0, 15.0);
  sim.Step(1.0 / 12.0);
  EXPECT_NEAR(sim.traffic().uavs[0].track_deg, 7.5, 1e-9);
  sim.Step(1.0 / 12.0);
  EXPECT_NEAR(sim.traffic().uavs[0].track_deg, 15.0, 1e-9);
  // Circular arc of radius v / w from track 0: east = r (1 - cos wt), north = r sin wt.
  const double w = kPi / 2.0;
  const double r = 10.0 / w;
  const double arc = w / 6.0;
  EXPECT_NEAR(sim.traffic().uavs[0].east_m, r * (1.0 - std::cos(arc)), 1e-9);
  EXPECT_NEAR(sim.traffic().uavs[0].north_m, r * std::sin(arc), 1e-9);
}

TEST(SimulatorTest, TurnThenStraightWithinOneStepMatchesFineIntegration) {
  // One 1 s step (arc then straight) against 10,000 small steps of the same motion.
  Simulator coarse(Make({Uav("A", 0.0, 0.0, 350.0, 14.0)}));
  Simulator fine(Make({Uav("A", 0.0, 0.0, 350.0, 14.0)}));
  coarse.CommandTrack(0, 5.0);  // +15, across north
  fine.CommandTrack(0, 5.0);
  coarse.Step(1.0);
  for (int i = 0; i < 10000; ++i) fine.Step(1e-4);
  EXPECT_NEAR(coarse.traffic().uavs[0].track_deg, 5.0, 1e-9);
  EXPECT_NEAR(coarse.traffic().uavs[0].east_m, fine.traffic().uavs[0].east_m, 1e-6);
  EXPECT_NEAR(coarse.traffic().uavs[0].north_m, fine.traffic().uavs[0].north_m, 1e-6);
  // Independent value: arc of 1/6 s from 350 deg, then 5/6 s straight at 5 deg.
  const double w = kPi / 2.0, r = 14.0 / w, p0 = 350.0 * kDegToRad, p1 = 5.0 * kDegToRad;
  const double east = r * (std::cos(p0) - std::cos(p1)) + 14.0 * std::sin(p1) * 5.0 / 6.0;
  const double north = r * (std::sin(p1) - std::sin(p0)) + 14.0 * std::cos(p1) * 5.0 / 6.0;
  EXPECT_NEAR(coarse.traffic().uavs[0].east_m, east, 1e-9);
  EXPECT_NEAR(coarse.traffic().uavs[0].north_m, north, 1e-9);
}

TEST(SimulatorTest, LeftTurnDecreasesTrackAndLargeTurnsTakeSeveralSteps) {
  Simulator sim(Make({Uav("A", 0.0, 0.0, 10.0, 10.0), Uav("B", 5000.0, 0.0, 0.0, 10.0)}));
  sim.CommandTrack(0, 355.0);  // left 15
  sim.CommandTrack(1, 135.0);  // right 135: 1.5 s at 90 deg/s
  sim.Step(1.0);
  EXPECT_NEAR(sim.traffic().uavs[0].track_deg, 355.0, 1e-9);
  EXPECT_NEAR(sim.traffic().uavs[1].track_deg, 90.0, 1e-9);
  EXPECT_LT(sim.traffic().uavs[0].east_m, 0.0);  // turned towards the west of north
  sim.Step(1.0);
  EXPECT_NEAR(sim.traffic().uavs[1].track_deg, 135.0, 1e-9);
}

TEST(SimulatorTest, HeadOnPairCountsOneLosAndOneNmac) {
  // 2 m lateral offset, 20 m/s closing from 800 m: distance^2 = 4 + (800 - 20 t)^2, below
  // 240 m for 28.0004 < t < 51.9996 (the 24 steps from [28, 29] to [51, 52] hold some of it)
  // and below 4 m at t = 40.
  Simulator sim(Make({Uav("A", 0.0, -400.0, 0.0, 10.0), Uav("B", 2.0, 400.0, 180.0, 10.0)}));
  EXPECT_EQ(sim.stats().los_events, 0);
  int steps = 0;
  while (!sim.Done()) {
    sim.Step();
    ++steps;
    if (steps == 28) {
      EXPECT_EQ(sim.stats().los_events, 0);
    }
    if (steps == 29) {
      EXPECT_EQ(sim.stats().los_events, 1);
      EXPECT_EQ(sim.stats().nmac_events, 0);
    }
  }
  EXPECT_EQ(steps, 60);
  EXPECT_EQ(sim.stats().los_events, 1);
  EXPECT_EQ(sim.stats().los_steps, 24);
  EXPECT_EQ(sim.stats().nmac_events, 1);
  EXPECT_NEAR(sim.stats().min_separation_m, 2.0, 1e-9);
  EXPECT_FALSE(sim.stats().solved());
}

TEST(SimulatorTest, PairReenteringLosCountsTwice) {
  // B passes a hovering A at 100 m, turns back and passes again.
  Simulator sim(Make({Uav("A", 0.0, 0.0, 0.0, 0.0), Uav("B", -400.0, 100.0, 90.0, 10.0)}));
  for (int i = 0; i < 70; ++i) sim.Step();
  EXPECT_EQ(sim.stats().los_events, 1);
  sim.CommandTrack(1, 270.0);
  for (int i = 0; i < 70; ++i) sim.Step();
  EXPECT_EQ(sim.stats().los_events, 2);
  EXPECT_NEAR(sim.stats().min_separation_m, 100.0, 1.0);
}

TEST(SimulatorTest, VerticallySeparatedPairNeverLosesSeparation) {
  UavState a = Uav("A", 0.0, -400.0, 0.0, 10.0);
  UavState b = Uav("B", 0.0, 400.0, 180.0, 10.0);
  b.alt_m = a.alt_m + 31.0;  // above the default half-height of 30 m
  Simulator sim(Make({a, b}));
  while (!sim.Done()) sim.Step();
  EXPECT_EQ(sim.stats().los_events, 0);
  EXPECT_EQ(sim.stats().nmac_events, 0);
  EXPECT_EQ(sim.stats().min_separation_m, 1e300);
}

TEST(SimulatorTest, PairsOfTwoNonCooperativeUavsNeverCount) {
  UavState a = Uav("A", 0.0, -400.0, 0.0, 10.0);
  UavState b = Uav("B", 2.0, 400.0, 180.0, 10.0);
  a.cooperative = false;
  b.cooperative = false;
  Simulator both(Make({a, b}));
  while (!both.Done()) both.Step();
  EXPECT_EQ(both.stats().los_events, 0);
  EXPECT_EQ(both.stats().los_steps, 0);
  EXPECT_EQ(both.stats().nmac_events, 0);
  EXPECT_EQ(both.stats().deviation_samples, 0);

  b.cooperative = true;
  Simulator one(Make({a, b}));
  while (!one.Done()) one.Step();
  EXPECT_EQ(one.stats().los_events, 1);
  EXPECT_EQ(one.stats().nmac_events, 1);
}

TEST(SimulatorTest, PairInLosAtStartCountsOnce) {
  Simulator sim(Make({Uav("A", 0.0, 0.0, 45.0, 10.0), Uav("B", 100.0, 0.0, 45.0, 10.0)}));
  EXPECT_EQ(sim.stats().los_events, 1);
  EXPECT_EQ(sim.stats().los_steps, 0);
  for (int i = 0; i < 3; ++i) sim.Step();
  EXPECT_EQ(sim.stats().los_events, 1);
  EXPECT_EQ(sim.stats().los_steps, 3);
  EXPECT_NEAR(sim.stats().min_separation_m, 100.0, 1e-9);
}

TEST(SimulatorTest, ApplyCountsAdvisedActionsAndDeviation) {
  UavState nc = Uav("C", 0.0, 9000.0, 0.0, 10.0);
  nc.cooperative = false;
  Simulator sim(Make({Uav("A", 0.0, 0.0, 0.0, 10.0), Uav("B", 5000.0, 0.0, 90.0, 10.0), nc}));
  Decision d = HoldAll(sim.traffic());
  d.uavs[0].advised = true;
  d.uavs[0].action = Action::kLeft;
  d.uavs[0].target_track_deg = -15.0;
  d.uavs[1].action = Action::kRight;  // not advised: ignored
  d.uavs[1].target_track_deg = 105.0;
  d.uavs[2].advised = true;  // non-cooperative: ignored
  d.uavs[2].action = Action::kRight;
  d.uavs[2].target_track_deg = 15.0;
  sim.Apply(d);
  EXPECT_EQ(sim.stats().decisions, 1);
  EXPECT_EQ(sim.stats().action_counts[static_cast<int>(Action::kLeft)], 1);
  EXPECT_EQ(sim.stats().action_counts[static_cast<int>(Action::kRight)], 0);
  EXPECT_EQ(sim.stats().action_counts[static_cast<int>(Action::kNone)], 0);
  sim.StepToNextDecision();
  EXPECT_NEAR(sim.time_s(), 2.0, 1e-12);
  EXPECT_NEAR(sim.traffic().uavs[0].track_deg, 345.0, 1e-9);
  EXPECT_NEAR(sim.traffic().uavs[1].track_deg, 90.0, 1e-9);
  EXPECT_NEAR(sim.traffic().uavs[2].track_deg, 0.0, 1e-9);
  // Two steps x two cooperative UAVs; A deviates 15 deg at the end of each step.
  EXPECT_EQ(sim.stats().deviation_samples, 4);
  EXPECT_NEAR(sim.stats().mean_abs_deviation_deg, 7.5, 1e-9);
  EXPECT_NEAR(sim.stats().max_abs_deviation_deg, 15.0, 1e-9);

  Decision wrong;
  wrong.uavs.resize(2);
  EXPECT_THROW(sim.Apply(wrong), std::invalid_argument);
}

TEST(SimulatorTest, EpisodeHasThirtyDecisionIntervals) {
  Simulator sim(Make({Uav("A", 0.0, 0.0, 0.0, 10.0)}));
  int decisions = 0;
  while (!sim.Done()) {
    sim.StepToNextDecision();
    ++decisions;
  }
  EXPECT_EQ(decisions, 30);
  EXPECT_NEAR(sim.time_s(), 60.0, 1e-9);
  sim.StepToNextDecision();  // past the end: no step
  EXPECT_NEAR(sim.time_s(), 60.0, 1e-9);
}

TEST(SimulatorTest, RejectsInvalidOptions) {
  SimOptions bad;
  bad.step_s = 0.0;
  EXPECT_THROW(Simulator(Make({}), bad), std::invalid_argument);
  bad = {};
  bad.separation.nmac_radius_m = 500.0;
  EXPECT_THROW(Simulator(Make({}), bad), std::invalid_argument);
  UavState u = Uav("A", 0.0, 0.0, 0.0, -1.0);
  EXPECT_THROW(Simulator(Make({u})), std::invalid_argument);
  Simulator ok(Make({Uav("A", 0.0, 0.0, 0.0, 1.0)}));
  EXPECT_THROW(ok.Step(-1.0), std::invalid_argument);
  EXPECT_THROW(ok.CommandTrack(1, 0.0), std::out_of_range);
}

}  // namespace
}  // namespace uavcr
