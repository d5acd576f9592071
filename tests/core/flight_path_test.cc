#include "core/flight_path.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "core/angles.h"

namespace uavcr {
namespace {

UavState Uav(double east, double north, double track, double speed, double alt = 100.0) {
  UavState u;
  u.east_m = east;
  u.north_m = north;
  u.alt_m = alt;
  u.track_deg = track;
  u.intended_track_deg = track;
  u.speed_mps = speed;
  return u;
}

// Straight flight over `duration_s` (the commanded track is the current one).
FlightPath Straight(const UavState& u, double duration_s) {
  return PlanFlight(u, u.track_deg, kMaxYawRateDegPerS, duration_s);
}

// The minimum over `samples` + 1 evenly spaced instants of the distance at vertical overlap.
double SampledMinimum(const FlightPath& a, const FlightPath& b, const SeparationParams& params,
                      int samples) {
  double best = std::numeric_limits<double>::infinity();
  const double duration = std::min(a.duration_s, b.duration_s);
  for (int k = 0; k <= samples; ++k) {
    const double t = duration * k / samples;
    const double gap = (b.alt_m + b.vertical_speed_mps * t) - (a.alt_m + a.vertical_speed_mps * t);
    if (std::abs(gap) >= params.half_height_m) continue;
    best = std::min(best, (PositionAt(b, t) - PositionAt(a, t)).norm());
  }
  return best;
}

TEST(FlightPathTest, PositionAtZeroIsTheStartExactly) {
  const UavState u = Uav(12.345, -678.9, 33.3, 14.0);
  const FlightPath p = PlanFlight(u, 100.0, 90.0, 1.0);
  EXPECT_EQ(PositionAt(p, 0.0), u.position());
  EXPECT_DOUBLE_EQ(TrackAt(p, 0.0), 33.3);
}

TEST(FlightPathTest, PlanFlightTurnsTheShorterWayAtTheYawRateLimit) {
  const FlightPath right = PlanFlight(Uav(0, 0, 350.0, 10.0), 5.0, 90.0, 1.0);
  EXPECT_DOUBLE_EQ(right.turn_rate_deg_per_s, 90.0);
  EXPECT_NEAR(right.turn_s, 15.0 / 90.0, 1e-15);
  const FlightPath left = PlanFlight(Uav(0, 0, 10.0, 10.0), 355.0, 90.0, 1.0);
  EXPECT_DOUBLE_EQ(left.turn_rate_deg_per_s, -90.0);
  // A 135 deg turn takes 1.5 s: the whole of a 1 s path.
  const FlightPath long_turn = PlanFlight(Uav(0, 0, 0.0, 10.0), 135.0, 90.0, 1.0);
  EXPECT_DOUBLE_EQ(long_turn.turn_s, 1.0);
  EXPECT_NEAR(TrackAt(long_turn, 1.0), 90.0, 1e-12);
  const FlightPath straight = PlanFlight(Uav(0, 0, 42.0, 10.0), 42.0, 90.0, 1.0);
  EXPECT_EQ(straight.turn_s, 0.0);
}

// The simulator's arc integration: d_east = v/w (cos psi0 - cos psi1),
// d_north = v/w (sin psi1 - sin psi0), then straight on psi1.
TEST(FlightPathTest, EndStateMatchesTheArcClosedForm) {
  UavState u = Uav(10.0, -20.0, 350.0, 14.0);
  u.vertical_speed_mps = 1.5;
  const FlightPath p = PlanFlight(u, 5.0, 90.0, 1.0);
  const UavState end = EndState(u, p);
  const double w = kPi / 2.0, p0 = 350.0 * kDegToRad, p1 = 365.0 * kDegToRad;
  const double east =
      10.0 + 14.0 / w * (std::cos(p0) - std::cos(p1)) + 14.0 * std::sin(p1) * (1.0 - 1.0 / 6.0);
  const double north =
      -20.0 + 14.0 / w * (std::sin(p1) - std::sin(p0)) + 14.0 * std::cos(p1) * (1.0 - 1.0 / 6.0);
  EXPECT_NEAR(end.east_m, east, 1e-9);
  EXPECT_NEAR(end.north_m, north, 1e-9);
  EXPECT_NEAR(end.track_deg, 5.0, 1e-9);
  EXPECT_NEAR(end.alt_m, 101.5, 1e-12);
  EXPECT_EQ(end.position(), PositionAt(p, 1.0));

  // On the arc, at every instant (left turn this time: w < 0).
  const UavState v = Uav(0.0, 0.0, 200.0, 12.0);
  const FlightPath q = PlanFlight(v, 70.0, 90.0, 1.0);  // 130 deg left: turning all along
  for (double t : {0.01, 0.25, 0.5, 0.99, 1.0}) {
    const double wl = -kPi / 2.0, a0 = 200.0 * kDegToRad, a1 = a0 + wl * t;
    const Eigen::Vector2d got = PositionAt(q, t);
    EXPECT_NEAR(got.x(), 12.0 / wl * (std::cos(a0) - std::cos(a1)), 1e-12) << t;
    EXPECT_NEAR(got.y(), 12.0 / wl * (std::sin(a1) - std::sin(a0)), 1e-12) << t;
    EXPECT_NEAR(TrackAt(q, t), WrapDeg360(200.0 - 90.0 * t), 1e-12) << t;
  }
}

TEST(FlightPathTest, StraightHeadOnPassIsTheAnalyticCpa) {
  // 2 m lateral offset, 20 m/s closing from 800 m: CPA 2 m at t = 40 s.
  const FlightPath a = Straight(Uav(0.0, -400.0, 0.0, 10.0), 60.0);
  const FlightPath b = Straight(Uav(2.0, 400.0, 180.0, 10.0), 60.0);
  const PairPassage p = PassPair(a, b, {});
  EXPECT_NEAR(p.min_distance_m, 2.0, 1e-9);
  EXPECT_NEAR(p.t_min_s, 40.0, 1e-9);
  EXPECT_TRUE(p.los);
  EXPECT_TRUE(p.nmac);
  EXPECT_EQ(p.los_entries, 1);
  EXPECT_EQ(p.nmac_entries, 1);
}

TEST(FlightPathTest, GrazingPassAt239mIsLos) {
  // 30 m/s closing, CPA 239 m at t = 1.5 s: 243 m at both ends, in LoS for 1.46 s between.
  const FlightPath a = Straight(Uav(-22.5, 0.0, 90.0, 15.0), 3.0);
  const FlightPath b = Straight(Uav(22.5, 239.0, 270.0, 15.0), 3.0);
  ASSERT_GT((PositionAt(b, 0.0) - PositionAt(a, 0.0)).norm(), 240.0);
  ASSERT_GT((PositionAt(b, 3.0) - PositionAt(a, 3.0)).norm(), 240.0);
  const PairPassage p = PassPair(a, b, {});
  EXPECT_NEAR(p.min_distance_m, 239.0, 1e-9);
  EXPECT_NEAR(p.t_min_s, 1.5, 1e-9);
  EXPECT_TRUE(p.los);
  EXPECT_EQ(p.los_entries, 1);
  EXPECT_FALSE(p.nmac);
}

TEST(FlightPathTest, NmacCircleCrossedInAFractionOfASecondIsNmac) {
  // CPA 2 m at t = 0.5 s; the chord of the 4 m circle, 2 sqrt(12) m, is crossed in 0.3 s.
  const double closing = 2.0 * std::sqrt(12.0) / 0.3;
  const FlightPath a = Straight(Uav(0.0, -closing / 4.0, 0.0, closing / 2.0), 1.0);
  const FlightPath b = Straight(Uav(2.0, closing / 4.0, 180.0, closing / 2.0), 1.0);
  ASSERT_GT((PositionAt(b, 0.0) - PositionAt(a, 0.0)).norm(), 4.0);
  ASSERT_GT((PositionAt(b, 1.0) - PositionAt(a, 1.0)).norm(), 4.0);
  const PairPassage p = PassPair(a, b, {});
  EXPECT_NEAR(p.min_distance_m, 2.0, 1e-9);
  EXPECT_TRUE(p.nmac);
  EXPECT_EQ(p.nmac_entries, 1);
  EXPECT_TRUE(p.los);
  EXPECT_EQ(p.los_entries, 0);  // 11.7 m apart at t = 0: in LoS already
}

TEST(FlightPathTest, VerticalOverlapWindowClipsTheMinimum) {
  const UavState a = Uav(0.0, -400.0, 0.0, 10.0);
  UavState b = Uav(2.0, 400.0, 180.0, 10.0);
  const FlightPath fa = Straight(a, 60.0);
  const auto horizontal = [](double t) { return std::hypot(2.0, 800.0 - 20.0 * t); };

  // Climbing away: overlaps only while 2 t < 30, long before the CPA at 40 s.
  b.vertical_speed_mps = 2.0;
  PairPassage p = PassPair(fa, Straight(b, 60.0), {});
  EXPECT_NEAR(p.min_distance_m, horizontal(15.0), 1e-9);
  EXPECT_NEAR(p.t_min_s, 15.0, 1e-9);
  EXPECT_FALSE(p.los);

  // Descending into the puck only after the CPA: gap 140 - 2 t, overlap from 55 s.
  b.alt_m = 240.0;
  b.vertical_speed_mps = -2.0;
  p = PassPair(fa, Straight(b, 60.0), {});
  EXPECT_NEAR(p.min_distance_m, horizontal(55.0), 1e-9);
  EXPECT_NEAR(p.t_min_s, 55.0, 1e-9);
  EXPECT_FALSE(p.los);

  // Gap 2 (t - 40) + 10: in the LoS puck at the CPA, but in the 4 m NMAC puck only during
  // 33 s < t < 37 s, when 60 m or more apart.
  b.alt_m = 100.0 - 70.0;
  b.vertical_speed_mps = 2.0;
  p = PassPair(fa, Straight(b, 60.0), {});
  EXPECT_NEAR(p.min_distance_m, 2.0, 1e-9);
  EXPECT_TRUE(p.los);
  EXPECT_FALSE(p.nmac);
  EXPECT_EQ(p.nmac_entries, 0);

  // Never overlapping.
  b.alt_m = 200.0;
  b.vertical_speed_mps = 0.0;
  p = PassPair(fa, Straight(b, 60.0), {});
  EXPECT_EQ(p.min_distance_m, std::numeric_limits<double>::infinity());
  EXPECT_FALSE(p.los);
}

TEST(FlightPathTest, PairInLosAtStartHasNoEntryUnlessItLeavesAndComesBack) {
  const FlightPath a = Straight(Uav(0.0, 0.0, 0.0, 0.0), 10.0);
  // Inside from the start and staying: LoS, no entry.
  PairPassage p = PassPair(a, Straight(Uav(100.0, 0.0, 0.0, 5.0), 10.0), {});
  EXPECT_TRUE(p.los);
  EXPECT_EQ(p.los_entries, 0);
  // Inside at the start, leaving: still no entry.
  p = PassPair(a, Straight(Uav(230.0, 0.0, 90.0, 5.0), 10.0), {});
  EXPECT_TRUE(p.los);
  EXPECT_EQ(p.los_entries, 0);
  // Entering and leaving within the passage: one entry.
  p = PassPair(a, Straight(Uav(-300.0, 100.0, 90.0, 100.0), 10.0), {});
  EXPECT_TRUE(p.los);
  EXPECT_EQ(p.los_entries, 1);
  EXPECT_NEAR(p.min_distance_m, 100.0, 1e-9);
}

TEST(FlightPathTest, ZeroDurationLooksAtTheStartOnly) {
  const FlightPath a = Straight(Uav(0.0, 0.0, 0.0, 10.0), 0.0);
  const FlightPath b = Straight(Uav(3.0, 0.0, 180.0, 10.0), 0.0);
  const PairPassage p = PassPair(a, b, {});
  EXPECT_DOUBLE_EQ(p.min_distance_m, 3.0);
  EXPECT_TRUE(p.los);
  EXPECT_TRUE(p.nmac);
  EXPECT_EQ(p.los_entries, 0);
  EXPECT_EQ(p.nmac_entries, 0);
}

TEST(FlightPathTest, MinimumOnTheArcMatchesFineSampling) {
  // A turns right at 90 deg/s from north for the whole second, on a circle of radius
  // r = 15 / (pi / 2) about (r, 0); B hovers 3 m outside it, abeam the arc's midpoint.
  const double r = 15.0 / (kPi / 2.0);
  const FlightPath a = PlanFlight(Uav(0.0, 0.0, 0.0, 15.0), 135.0, 90.0, 1.0);
  const double mid = kPi / 4.0;
  const FlightPath b =
      Straight(Uav(r - (r + 3.0) * std::cos(mid), (r + 3.0) * std::sin(mid), 0.0, 0.0), 1.0);
  const PairPassage p = PassPair(a, b, {});
  EXPECT_NEAR(p.min_distance_m, 3.0, kArcDistanceTolM);
  EXPECT_NEAR(p.t_min_s, 0.5, 0.05);
  EXPECT_TRUE(p.nmac);
  EXPECT_EQ(p.nmac_entries, 1);
  EXPECT_NEAR(p.min_distance_m, SampledMinimum(a, b, {}, 100000), kArcDistanceTolM);
}

// The bound of the header, over random close encounters of turning UAVs at the paper's
// limits (15 m/s, 90 deg/s), against 20,000 samples a second (sampling error < 1 mm).
TEST(FlightPathTest, ArcMinimumIsWithinTheToleranceOfTheTrueMinimum) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 300; ++trial) {
    const UavState ua = Uav(0.0, 0.0, 360.0 * unit(rng), 15.0 * unit(rng));
    const UavState ub =
        Uav(40.0 * unit(rng) - 20.0, 40.0 * unit(rng) - 20.0, 360.0 * unit(rng), 15.0 * unit(rng));
    const double duration = 0.2 + 0.8 * unit(rng);
    const FlightPath a = PlanFlight(ua, ua.track_deg + 180.0 * unit(rng) - 90.0, 90.0, duration);
    const FlightPath b = PlanFlight(ub, ub.track_deg + 180.0 * unit(rng) - 90.0, 90.0, duration);
    const SeparationParams params;
    const PairPassage p = PassPair(a, b, params);
    const double sampled = SampledMinimum(a, b, params, 20000);
    worst = std::max(worst, std::abs(p.min_distance_m - sampled));
    ASSERT_NEAR(p.min_distance_m, sampled, kArcDistanceTolM) << "trial " << trial;
    if (sampled < params.nmac_radius_m - kArcDistanceTolM) {
      EXPECT_TRUE(p.nmac) << trial;
    } else if (sampled > params.nmac_radius_m + kArcDistanceTolM) {
      EXPECT_FALSE(p.nmac) << trial;
    }
  }
  // The sub-steps aim at half the tolerance.
  EXPECT_LT(worst, 0.5 * kArcDistanceTolM + 1e-3);
}

TEST(FlightPathTest, PassPairIsSymmetric) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 1000; ++trial) {
    UavState ua = Uav(0.0, 0.0, 360.0 * unit(rng), 15.0 * unit(rng), 100.0);
    UavState ub = Uav(600.0 * unit(rng) - 300.0, 600.0 * unit(rng) - 300.0, 360.0 * unit(rng),
                      15.0 * unit(rng), 60.0 + 80.0 * unit(rng));
    ua.vertical_speed_mps = trial % 3 == 0 ? 4.0 * unit(rng) - 2.0 : 0.0;
    ub.vertical_speed_mps = trial % 2 == 0 ? 4.0 * unit(rng) - 2.0 : 0.0;
    const double duration = trial % 5 == 0 ? 1.0 : 20.0 * unit(rng);
    const FlightPath a = PlanFlight(ua, 360.0 * unit(rng), 90.0, duration);
    const FlightPath b = PlanFlight(ub, 360.0 * unit(rng), 90.0, duration);
    EXPECT_EQ(PassPair(a, b, {}), PassPair(b, a, {})) << "trial " << trial;
  }
}

// Random passages of turning, accelerating and climbing UAVs within reach of each other.
struct RandomPair {
  FlightPath a, b;
};

RandomPair RandomPassage(std::mt19937_64& rng, int trial) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  UavState ua = Uav(0.0, 0.0, 360.0 * unit(rng), 5.0 + 15.0 * unit(rng), 100.0);
  UavState ub = Uav(1200.0 * unit(rng) - 600.0, 1200.0 * unit(rng) - 600.0, 360.0 * unit(rng),
                    5.0 + 15.0 * unit(rng), 80.0 + 40.0 * unit(rng));
  ub.vertical_speed_mps = trial % 3 == 0 ? 4.0 * unit(rng) - 2.0 : 0.0;
  const double duration = trial % 4 == 0 ? 2.0 : 15.0 * unit(rng);
  FlightCommand ca{ua.track_deg + 90.0 * unit(rng) - 45.0, ua.speed_mps, std::nullopt};
  FlightCommand cb{ub.track_deg + 90.0 * unit(rng) - 45.0, ub.speed_mps, std::nullopt};
  if (trial % 5 == 0) cb.speed_mps = ub.speed_mps + 3.0 * unit(rng) - 1.5;
  if (trial % 7 == 0) ca.vertical_speed_mps = 2.0;
  return {PlanFlight(ua, ca, {}, duration), PlanFlight(ub, cb, {}, duration)};
}

// What a caller that ranks separations capped at exact_below_m relies on: the same flags and
// entries; below the cap the same minimum, when and where; at or above it, a minimum at or
// above it. Over passages that come anywhere from inside the NMAC circle to far beyond the
// cap, and caps on either side of the radius.
TEST(FlightPathTest, ExactBelowKeepsEveryFlagAndTheMinimumBelowIt) {
  std::mt19937_64 rng(19);
  int shortcut_side = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const RandomPair pair = RandomPassage(rng, trial);
    const SeparationParams params;
    const double cap = trial % 2 == 0 ? params.radius_m + 30.0 : 100.0;
    const PairPassage full = PassPair(pair.a, pair.b, params);
    const PairPassage capped = PassPair(pair.a, pair.b, params, cap);
    EXPECT_EQ(capped.los, full.los) << trial;
    EXPECT_EQ(capped.nmac, full.nmac) << trial;
    EXPECT_EQ(capped.los_entries, full.los_entries) << trial;
    EXPECT_EQ(capped.nmac_entries, full.nmac_entries) << trial;
    if (full.min_distance_m < cap) {
      EXPECT_EQ(capped.min_distance_m, full.min_distance_m) << trial;
      EXPECT_EQ(capped.t_min_s, full.t_min_s) << trial;
    } else {
      EXPECT_GE(capped.min_distance_m, cap) << trial;
      ++shortcut_side;
    }
  }
  // Both sides of the cap were exercised.
  EXPECT_GT(shortcut_side, 100);
  EXPECT_LT(shortcut_side, 3900);
}

// A path evaluated once gives what the FlightPath functions give, bit for bit.
TEST(FlightPathTest, EvaluatedPathsGiveTheSameNumbers) {
  std::mt19937_64 rng(23);
  for (int trial = 0; trial < 500; ++trial) {
    const RandomPair pair = RandomPassage(rng, trial);
    const FlightPathEval ea(pair.a), eb(pair.b);
    EXPECT_EQ(PassPair(ea, eb, {}), PassPair(pair.a, pair.b, {})) << trial;
    EXPECT_EQ(PassPair(ea, eb, {}, 270.0), PassPair(pair.a, pair.b, {}, 270.0)) << trial;
    const UavState x = EndState(UavState{}, ea), y = EndState(UavState{}, pair.a);
    EXPECT_EQ(x.east_m, y.east_m) << trial;
    EXPECT_EQ(x.north_m, y.north_m) << trial;
    EXPECT_EQ(x.alt_m, y.alt_m) << trial;
    EXPECT_EQ(x.track_deg, y.track_deg) << trial;
    EXPECT_EQ(x.speed_mps, y.speed_mps) << trial;
    for (double t : {0.0, 0.1, 0.5 * pair.a.duration_s, pair.a.duration_s}) {
      EXPECT_EQ(ea.At(t), PositionAt(pair.a, t)) << trial;
      EXPECT_EQ(ea.TrackAt(t), TrackAt(pair.a, t)) << trial;
    }
  }
}

// Evaluating a longer flight from a shorter one's evaluation (or anything else) changes no
// bit: turns, speed changes that end after the shorter one and level-offs included.
TEST(FlightPathTest, EvaluationTakenFromAnotherDurationGivesTheSameNumbers) {
  std::mt19937_64 rng(29);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 500; ++trial) {
    UavState u = Uav(100.0 * unit(rng), 100.0 * unit(rng), 360.0 * unit(rng),
                     5.0 + 15.0 * unit(rng), 60.0 + 100.0 * unit(rng));
    FlightCommand c{u.track_deg + 360.0 * unit(rng) - 180.0, u.speed_mps, std::nullopt};
    if (trial % 3 == 0) c.speed_mps += 6.0 * unit(rng) - 3.0;
    if (trial % 4 == 0) c.vertical_speed_mps = 10.0 * unit(rng) - 5.0;
    const double short_s = 2.0, long_s = 2.0 + 13.0 * unit(rng);
    const FlightPath shorter = PlanFlight(u, c, {}, short_s);
    const FlightPath longer = PlanFlight(u, c, {}, long_s);
    const FlightPathEval direct(longer);
    const FlightPathEval from_short(longer, FlightPathEval(shorter));
    const FlightPathEval from_other(longer, FlightPathEval(PlanFlight(u, c.track_deg, 45.0, 2.0)));
    const FlightPath other = PlanFlight(Uav(300.0, 0.0, 270.0, 12.0), 250.0, 90.0, long_s);
    for (const FlightPathEval* e : {&from_short, &from_other}) {
      EXPECT_EQ(PassPair(*e, FlightPathEval(other), {}), PassPair(direct, FlightPathEval(other), {}))
          << trial;
      for (double t : {0.0, 0.3, 1.0, 2.5, long_s}) {
        EXPECT_EQ(e->At(t), direct.At(t)) << trial << " t=" << t;
        EXPECT_EQ(e->TrackAt(t), direct.TrackAt(t)) << trial;
        EXPECT_EQ(e->AltAt(t), direct.AltAt(t)) << trial;
      }
      EXPECT_EQ(e->path(), longer) << trial;
    }
  }
}

}  // namespace
}  // namespace uavcr
