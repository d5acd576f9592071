#include "core/simulator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "core/angles.h"
#include "core/cpa.h"
#include "core/detection.h"
#include "core/flight_path.h"
#include "core/random.h"
#include "core/scenario.h"

namespace uavcr {
namespace {

UavState Uav(const char* id, double east, double north, double track, double speed) {
  UavState u;
  u.id = std::string(id);  // assigning the char* directly trips GCC 12's -Wrestrict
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
  EXPECT_EQ(sim.stats().min_separation_m, std::numeric_limits<double>::infinity());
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

// What sampling at step ends sees: no counting pair inside `params`'s volume at any step end.
// The tests below assert it first, so they are cases that 1 s sampling gets wrong.
bool NoPairInsideAtAnyStepEnd(Simulator sim, double nmac_only) {
  const SeparationParams& sep = sim.options().separation;
  while (!sim.Done()) {
    sim.Step();
    for (const Conflict& c : DetectLos(sim.traffic(), sep)) {
      if (!nmac_only || c.geometry.nmac) return false;
    }
  }
  return true;
}

TEST(SimulatorTest, GrazingPassBetweenTwoSamplesIsOneLos) {
  // 30 m/s closing, CPA 239.7 m at t = 30.5 s: in LoS for 30.1 s < t < 30.9 s, 240.2 m apart
  // at t = 30 s and 31 s.
  const Traffic t =
      Make({Uav("A", -15.0 * 30.5, 0.0, 90.0, 15.0), Uav("B", 15.0 * 30.5, 239.7, 270.0, 15.0)});
  ASSERT_TRUE(NoPairInsideAtAnyStepEnd(Simulator(t), false));
  Simulator sim(t);
  while (!sim.Done()) sim.Step();
  EXPECT_EQ(sim.stats().los_events, 1);
  EXPECT_EQ(sim.stats().los_steps, 1);
  EXPECT_EQ(sim.stats().nmac_events, 0);
  EXPECT_NEAR(sim.stats().min_separation_m, 239.7, 1e-9);
}

TEST(SimulatorTest, GrazingPassAt239mCountsEverySecondItTouches) {
  // 30 m/s closing, CPA 239 m at t = 30.5 s: in LoS for 29.77 s < t < 31.23 s. Sampling saw
  // it at t = 30 s and 31 s only (2 steps); it touches the steps [29, 30], [30, 31], [31, 32].
  Simulator sim(
      Make({Uav("A", -15.0 * 30.5, 0.0, 90.0, 15.0), Uav("B", 15.0 * 30.5, 239.0, 270.0, 15.0)}));
  while (!sim.Done()) sim.Step();
  EXPECT_EQ(sim.stats().los_events, 1);
  EXPECT_EQ(sim.stats().los_steps, 3);
  EXPECT_NEAR(sim.stats().min_separation_m, 239.0, 1e-9);
}

TEST(SimulatorTest, NmacCircleCrossedBetweenTwoSamplesIsOneNmac) {
  // CPA 2 m at t = 40.5 s; the 4 m circle's chord, 2 sqrt(12) m, takes 0.3 s at this closing
  // speed: NMAC for 40.35 s < t < 40.65 s, 11.7 m apart at t = 40 s and 41 s.
  const double closing = 2.0 * std::sqrt(12.0) / 0.3;
  const double start = closing / 2.0 * 40.5;
  const Traffic t =
      Make({Uav("A", 0.0, -start, 0.0, closing / 2.0), Uav("B", 2.0, start, 180.0, closing / 2.0)});
  ASSERT_TRUE(NoPairInsideAtAnyStepEnd(Simulator(t), true));
  Simulator sim(t);
  while (!sim.Done()) sim.Step();
  EXPECT_EQ(sim.stats().nmac_events, 1);
  EXPECT_EQ(sim.stats().los_events, 1);
  EXPECT_NEAR(sim.stats().min_separation_m, 2.0, 1e-9);
}

TEST(SimulatorTest, LosStartingAndEndingWithinOneStepIsOneEvent) {
  // B passes a hovering A at 239.9 m, 15 m/s, abeam at t = 10.5 s: in LoS for
  // |t - 10.5| < sqrt(240^2 - 239.9^2) / 15 = 0.46 s, all inside the step [10, 11].
  const Traffic t = Make({Uav("A", 0.0, 0.0, 0.0, 0.0), Uav("B", -15.0 * 10.5, 239.9, 90.0, 15.0)});
  ASSERT_TRUE(NoPairInsideAtAnyStepEnd(Simulator(t), false));
  Simulator sim(t);
  for (int i = 0; i < 10; ++i) sim.Step();
  EXPECT_EQ(sim.stats().los_events, 0);
  sim.Step();
  EXPECT_EQ(sim.stats().los_events, 1);
  EXPECT_EQ(sim.stats().los_steps, 1);
  while (!sim.Done()) sim.Step();
  EXPECT_EQ(sim.stats().los_events, 1);
  EXPECT_EQ(sim.stats().los_steps, 1);
  EXPECT_NEAR(sim.stats().min_separation_m, 239.9, 1e-9);
}

TEST(SimulatorTest, LosDuringATurnArcIsCounted) {
  // A turns right from north to east in the first second, on a circle of radius
  // r = 15 / (pi / 2) about (r, 0); B hovers 239 m outside the arc's midpoint. Only the arc
  // comes within R (for |t - 0.5| < 0.29 s): 241.9 m at t = 0 and 1 s, then A flies away.
  const double r = 15.0 / (kPi / 2.0);
  const double out = r + 239.0;
  const Traffic t = Make({Uav("A", 0.0, 0.0, 0.0, 15.0), Uav("B", r - out * std::cos(kPi / 4.0),
                                                             out * std::sin(kPi / 4.0), 0.0, 0.0)});
  Simulator sampled(t);
  sampled.CommandTrack(0, 90.0);
  ASSERT_TRUE(NoPairInsideAtAnyStepEnd(sampled, false));
  Simulator sim(t);
  sim.CommandTrack(0, 90.0);
  sim.Step();
  EXPECT_NEAR(sim.traffic().uavs[0].track_deg, 90.0, 1e-9);
  EXPECT_EQ(sim.stats().los_events, 1);
  EXPECT_EQ(sim.stats().los_steps, 1);
  EXPECT_NEAR(sim.stats().min_separation_m, 239.0, kArcDistanceTolM);
  while (!sim.Done()) sim.Step();
  EXPECT_EQ(sim.stats().los_events, 1);
  EXPECT_EQ(sim.stats().los_steps, 1);
}

// The exact figures of straight flight over [0, T], pair by pair from ComputePair's CPA and
// windows at t = 0: a pair enters a volume at most once, and does so iff the volume's window
// meets [0, T].
struct StraightTruth {
  int los_events = 0;
  int nmac_events = 0;
  double min_separation_m = std::numeric_limits<double>::infinity();
};

StraightTruth StraightFlightTruth(const Traffic& traffic, const SeparationParams& sep, double t_s) {
  SeparationParams nmac = sep;
  nmac.radius_m = sep.nmac_radius_m;
  nmac.half_height_m = sep.nmac_half_height_m;
  SeparationParams overlap = sep;  // a radius that every pair is within: the vertical window
  overlap.radius_m = 1e12;
  const auto meets = [t_s](const PairGeometry& g) {
    return g.t_in_s < g.t_out_s && g.t_in_s < t_s && g.t_out_s > 0.0;
  };
  StraightTruth truth;
  for (int a = 0; a < traffic.size(); ++a) {
    for (int b = a + 1; b < traffic.size(); ++b) {
      const UavState& ua = traffic.uavs[a];
      const UavState& ub = traffic.uavs[b];
      if (!ua.cooperative && !ub.cooperative) continue;
      truth.los_events += meets(ComputePair(ua, ub, sep)) ? 1 : 0;
      truth.nmac_events += meets(ComputePair(ua, ub, nmac)) ? 1 : 0;
      const PairGeometry v = ComputePair(ua, ub, overlap);
      if (!meets(v)) continue;
      const double t = std::clamp(v.t_cpa_s, std::max(0.0, v.t_in_s), std::min(t_s, v.t_out_s));
      const Eigen::Vector2d d =
          ub.position() + ub.velocity() * t - ua.position() - ua.velocity() * t;
      truth.min_separation_m = std::min(truth.min_separation_m, d.norm());
    }
  }
  return truth;
}

Simulator FlyStraight(const Traffic& traffic, double t_s) {
  SimOptions options;
  options.episode_length_s = t_s;
  Simulator sim(traffic, options);
  while (!sim.Done()) sim.Step();
  return sim;
}

// Policy "none" on Algorithm 1 scenarios: every UAV holds its track, so the exact figures
// follow from each pair's CPA over the 60 s. Scenario intruders enter LoS at t_loss = 15 s,
// on a step boundary: the case where counting a stretch twice or not at all would show.
class StraightFlightTest : public ::testing::TestWithParam<int> {};

TEST_P(StraightFlightTest, EventsEqualTheExactPairwiseCount) {
  const int agents = GetParam();
  int los = 0, nmac = 0;
  for (int i = 0; i < 200; ++i) {
    ScenarioParams params;
    params.target = agents;
    Scenario s = GenerateScenario(params, ScenarioSeed(SeedDomain::kEval, 99, i));
    if (i % 2 == 1) {
      // Half of them climb and descend, so the vertical windows clip the passes.
      std::mt19937_64 rng(i);
      for (UavState& u : s.traffic.uavs) u.vertical_speed_mps = UniformReal(rng, -2.0, 2.0);
    }
    const Simulator sim = FlyStraight(s.traffic, kEpisodeLengthS);
    const StraightTruth truth = StraightFlightTruth(s.traffic, sim.options().separation, 60.0);
    ASSERT_EQ(sim.stats().los_events, truth.los_events) << "scenario " << i;
    ASSERT_EQ(sim.stats().nmac_events, truth.nmac_events) << "scenario " << i;
    ASSERT_NEAR(sim.stats().min_separation_m, truth.min_separation_m, 1e-6) << "scenario " << i;
    los += truth.los_events;
    nmac += truth.nmac_events;
  }
  // Not vacuous: Algorithm 1 puts every scenario in conflict, and a few pass within 4 m.
  EXPECT_GE(los, 200);
  EXPECT_GT(nmac, 0);
}

INSTANTIATE_TEST_SUITE_P(Agents, StraightFlightTest, ::testing::Values(4, 8));

TEST(SimulatorTest, CityScaleBroadPhaseMissesNoEvent) {
  // Above kExactMinSeparationMaxUavs the accounting goes through the detection grid.
  std::mt19937_64 rng(5);
  std::vector<UavState> uavs;
  for (int i = 0; i < 400; ++i) {
    UavState u = Uav("U", UniformReal(rng, 0.0, 4000.0), UniformReal(rng, 0.0, 4000.0),
                     UniformReal(rng, 0.0, 360.0), UniformReal(rng, 0.0, 15.0));
    u.alt_m = UniformReal(rng, 60.0, 140.0);
    u.vertical_speed_mps = UniformReal(rng, -1.0, 1.0);
    u.cooperative = i % 5 != 0;
    uavs.push_back(u);
  }
  const Traffic traffic = Make(uavs);
  ASSERT_GT(traffic.size(), kExactMinSeparationMaxUavs);
  const Simulator sim = FlyStraight(traffic, 20.0);
  const StraightTruth truth = StraightFlightTruth(traffic, sim.options().separation, 20.0);
  EXPECT_GT(truth.los_events, 50);
  EXPECT_EQ(sim.stats().los_events, truth.los_events);
  EXPECT_EQ(sim.stats().nmac_events, truth.nmac_events);
  ASSERT_LT(truth.min_separation_m, 240.0);  // exact below R at this size
  EXPECT_NEAR(sim.stats().min_separation_m, truth.min_separation_m, 1e-6);
}

}  // namespace
}  // namespace uavcr
