#include "core/cpa.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include "core/angles.h"

namespace uavcr {
namespace {

UavState Uav(double east, double north, double track, double speed, double alt = 100.0,
             double vs = 0.0) {
  UavState u;
  u.east_m = east;
  u.north_m = north;
  u.track_deg = track;
  u.speed_mps = speed;
  u.alt_m = alt;
  u.vertical_speed_mps = vs;
  return u;
}

SeparationParams Params(double lookahead_s) {
  SeparationParams p;  // R = 240 m, half-height 30 m, NMAC 4 m / 4 m
  p.lookahead_s = lookahead_s;
  return p;
}

void ExpectAllFinite(const PairGeometry& g) {
  EXPECT_TRUE(std::isfinite(g.distance_m));
  EXPECT_TRUE(std::isfinite(g.vertical_gap_m));
  EXPECT_TRUE(std::isfinite(g.t_cpa_s));
  EXPECT_TRUE(std::isfinite(g.d_cpa_m));
  EXPECT_TRUE(std::isfinite(g.t_in_s));
  EXPECT_TRUE(std::isfinite(g.t_out_s));
}

TEST(CpaTest, HeadOnPairConflictsAtExpectedTime) {
  // 1000 m apart, closing at 20 m/s: CPA at 50 s, inside R for 240/20 = 12 s either side.
  const UavState a = Uav(0, 0, 90, 10), b = Uav(1000, 0, 270, 10);
  const PairGeometry g = ComputePair(a, b, Params(60));
  EXPECT_DOUBLE_EQ(g.distance_m, 1000.0);
  EXPECT_NEAR(g.t_cpa_s, 50.0, 1e-9);
  EXPECT_NEAR(g.d_cpa_m, 0.0, 1e-6);
  EXPECT_NEAR(g.t_in_s, 38.0, 1e-9);
  EXPECT_NEAR(g.t_out_s, 62.0, 1e-9);
  EXPECT_TRUE(g.conflict);
  EXPECT_FALSE(g.los);
  EXPECT_FALSE(g.nmac);
  // The conflict starts at 38 s: outside a 30 s look-ahead, inside one of 38.5 s.
  EXPECT_FALSE(ComputePair(a, b, Params(30)).conflict);
  EXPECT_FALSE(ComputePair(a, b, Params(38)).conflict);
  EXPECT_TRUE(ComputePair(a, b, Params(38.5)).conflict);
}

TEST(CpaTest, HeadOnWithLateralOffsetHasThatMissDistance) {
  const UavState a = Uav(0, 0, 90, 10), b = Uav(1000, 100, 270, 10);
  const PairGeometry g = ComputePair(a, b, Params(60));
  EXPECT_NEAR(g.d_cpa_m, 100.0, 1e-9);
  EXPECT_NEAR(g.t_cpa_s, 50.0, 1e-9);
  const double dt = std::sqrt(240.0 * 240.0 - 100.0 * 100.0) / 20.0;
  EXPECT_NEAR(g.t_in_s, 50.0 - dt, 1e-9);
  EXPECT_NEAR(g.t_out_s, 50.0 + dt, 1e-9);
  EXPECT_TRUE(g.conflict);
  // A miss of exactly R is no conflict (d_cpa < R is strict); just inside is.
  EXPECT_FALSE(ComputePair(a, Uav(1000, 240.5, 270, 10), Params(60)).conflict);
  EXPECT_TRUE(ComputePair(a, Uav(1000, 239.5, 270, 10), Params(60)).conflict);
}

TEST(CpaTest, NinetyDegreeCrossing) {
  // Both reach the origin at t = 50 s; relative speed 10 sqrt(2).
  const UavState a = Uav(-500, 0, 90, 10), b = Uav(0, -500, 0, 10);
  const PairGeometry g = ComputePair(a, b, Params(60));
  EXPECT_NEAR(g.t_cpa_s, 50.0, 1e-9);
  EXPECT_NEAR(g.d_cpa_m, 0.0, 1e-6);
  EXPECT_NEAR(g.t_in_s, 50.0 - 240.0 / (10.0 * std::sqrt(2.0)), 1e-9);
  EXPECT_TRUE(g.conflict);
  // b arrives 20 s later: miss distance = 200 m * sin(45 deg).
  const PairGeometry late = ComputePair(a, Uav(0, -700, 0, 10), Params(120));
  EXPECT_NEAR(late.d_cpa_m, 200.0 / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(late.t_cpa_s, 60.0, 1e-9);
}

TEST(CpaTest, OvertakingFromBehind) {
  const UavState slow = Uav(0, 0, 0, 5), fast = Uav(0, -600, 0, 15);
  const PairGeometry g = ComputePair(slow, fast, Params(60));
  EXPECT_NEAR(g.t_cpa_s, 60.0, 1e-9);
  EXPECT_NEAR(g.t_in_s, 36.0, 1e-9);
  EXPECT_NEAR(g.t_out_s, 84.0, 1e-9);
  EXPECT_TRUE(g.conflict);
  EXPECT_FALSE(ComputePair(slow, fast, Params(30)).conflict);
}

TEST(CpaTest, ParallelEqualSpeedOutsideRadiusNeverConflicts) {
  const UavState a = Uav(0, 0, 45, 12), b = Uav(300, 0, 45, 12);
  const PairGeometry g = ComputePair(a, b, Params(1e6));
  ExpectAllFinite(g);
  EXPECT_NEAR(g.d_cpa_m, 300.0, 1e-9);
  EXPECT_FALSE(g.conflict);
  EXPECT_FALSE(g.los);
  EXPECT_GT(g.t_in_s, g.t_out_s);  // no window
}

TEST(CpaTest, ParallelEqualSpeedInsideRadiusIsLosWithAnUnendingWindow) {
  const UavState a = Uav(0, 0, 45, 12), b = Uav(0, 100, 45, 12);
  const PairGeometry g = ComputePair(a, b, Params(8));
  ExpectAllFinite(g);
  EXPECT_TRUE(g.los);
  EXPECT_TRUE(g.conflict);
  EXPECT_NEAR(g.d_cpa_m, 100.0, 1e-9);
  // |v| floored at 1e-3 m/s: the window spans sqrt(R^2 - d^2) / 1e-3 s either side.
  EXPECT_LT(g.t_in_s, -1e5);
  EXPECT_GT(g.t_out_s, 1e5);
}

TEST(CpaTest, DivergingPairIsNoConflict) {
  const UavState a = Uav(0, 0, 270, 10), b = Uav(300, 0, 90, 10);
  const PairGeometry g = ComputePair(a, b, Params(60));
  EXPECT_NEAR(g.t_cpa_s, -15.0, 1e-9);
  EXPECT_NEAR(g.t_in_s, -27.0, 1e-9);
  EXPECT_NEAR(g.t_out_s, -3.0, 1e-9);
  EXPECT_FALSE(g.conflict);
  EXPECT_FALSE(g.los);
}

TEST(CpaTest, DivergingButStillInsideIsLosAndConflict) {
  const UavState a = Uav(0, 0, 270, 10), b = Uav(100, 0, 90, 10);
  const PairGeometry g = ComputePair(a, b, Params(8));
  EXPECT_TRUE(g.los);
  EXPECT_TRUE(g.conflict);
  EXPECT_NEAR(g.t_in_s, -17.0, 1e-9);
  EXPECT_NEAR(g.t_out_s, 7.0, 1e-9);
}

TEST(CpaTest, CoincidentPositions) {
  const PairGeometry moving = ComputePair(Uav(5, 5, 0, 10), Uav(5, 5, 180, 10), Params(8));
  ExpectAllFinite(moving);
  EXPECT_EQ(moving.distance_m, 0.0);
  EXPECT_EQ(moving.t_cpa_s, 0.0);
  EXPECT_EQ(moving.d_cpa_m, 0.0);
  EXPECT_NEAR(moving.t_in_s, -12.0, 1e-9);
  EXPECT_NEAR(moving.t_out_s, 12.0, 1e-9);
  EXPECT_TRUE(moving.los);
  EXPECT_TRUE(moving.nmac);
  EXPECT_TRUE(moving.conflict);

  const PairGeometry still = ComputePair(Uav(5, 5, 0, 0), Uav(5, 5, 0, 0), Params(8));
  ExpectAllFinite(still);
  EXPECT_FALSE(std::signbit(still.t_cpa_s));
  EXPECT_TRUE(still.los);
  EXPECT_TRUE(still.nmac);
  EXPECT_TRUE(still.conflict);
  EXPECT_LT(still.t_in_s, -1e5);
  EXPECT_GT(still.t_out_s, 1e5);
}

TEST(CpaTest, ZeroRelativeSpeedApartIsNoConflict) {
  const PairGeometry g = ComputePair(Uav(0, 0, 0, 0), Uav(1000, 0, 0, 0), Params(60));
  ExpectAllFinite(g);
  EXPECT_EQ(g.t_cpa_s, 0.0);
  EXPECT_DOUBLE_EQ(g.d_cpa_m, 1000.0);
  EXPECT_FALSE(g.conflict);
}

TEST(CpaTest, VerticallySeparatedLevelPairIsNoConflict) {
  const UavState a = Uav(0, 0, 90, 10, 100), b = Uav(1000, 0, 270, 10, 140);
  const PairGeometry g = ComputePair(a, b, Params(60));
  ExpectAllFinite(g);
  EXPECT_DOUBLE_EQ(g.vertical_gap_m, 40.0);
  EXPECT_NEAR(g.d_cpa_m, 0.0, 1e-6);  // horizontal geometry still reported
  EXPECT_FALSE(g.conflict);
  EXPECT_GT(g.t_in_s, g.t_out_s);
  // 29 m apart vertically overlaps the 30 m half-height.
  EXPECT_TRUE(ComputePair(a, Uav(1000, 0, 270, 10, 129), Params(60)).conflict);
}

TEST(CpaTest, DescendingIntruderVerticalWindowIntersectsHorizontal) {
  // Horizontal window [38, 62] (head-on above). b starts 100 m above.
  const UavState a = Uav(0, 0, 90, 10, 100);
  // At -2 m/s the gap 100 - 2t is inside +-30 m for t in (35, 65): window [38, 62].
  PairGeometry g = ComputePair(a, Uav(1000, 0, 270, 10, 200, -2.0), Params(60));
  EXPECT_TRUE(g.conflict);
  EXPECT_NEAR(g.t_in_s, 38.0, 1e-9);
  EXPECT_NEAR(g.t_out_s, 62.0, 1e-9);
  // At -1.5 m/s: vertical (46.67, 86.67): the window starts with the vertical overlap.
  g = ComputePair(a, Uav(1000, 0, 270, 10, 200, -1.5), Params(60));
  EXPECT_TRUE(g.conflict);
  EXPECT_NEAR(g.t_in_s, 70.0 / 1.5, 1e-9);
  EXPECT_NEAR(g.t_out_s, 62.0, 1e-9);
  // At -1 m/s: vertical (70, 130) misses the horizontal window: no conflict.
  g = ComputePair(a, Uav(1000, 0, 270, 10, 200, -1.0), Params(120));
  EXPECT_FALSE(g.conflict);
  EXPECT_NEAR(g.t_in_s, 70.0, 1e-9);
  EXPECT_NEAR(g.t_out_s, 62.0, 1e-9);
  // Climbing away from a level pair: vertical window closes at (30 - 0) / 1 = 30 s; the
  // horizontal window opens at 38 s.
  g = ComputePair(a, Uav(1000, 0, 270, 10, 100, 1.0), Params(60));
  EXPECT_FALSE(g.conflict);
}

TEST(CpaTest, ClimbingThroughALevelUavAtTheSamePlace) {
  // Hovering pair 50 m apart horizontally; b climbs from 40 m below at 2 m/s: inside the
  // puck for t in (5, 35).
  const UavState a = Uav(0, 0, 0, 0, 100);
  const UavState b = Uav(50, 0, 0, 0, 60, 2.0);
  const PairGeometry g = ComputePair(a, b, Params(8));
  EXPECT_FALSE(g.los);
  EXPECT_TRUE(g.conflict);
  EXPECT_NEAR(g.t_in_s, 5.0, 1e-9);
  EXPECT_NEAR(g.t_out_s, 35.0, 1e-9);
  EXPECT_FALSE(ComputePair(a, b, Params(5)).conflict);  // t_in < look-ahead is strict
}

TEST(CpaTest, LossOfSeparationAndNmac) {
  SeparationParams p = Params(8);
  EXPECT_TRUE(ComputePair(Uav(0, 0, 0, 0), Uav(239.9, 0, 0, 0), p).los);
  EXPECT_FALSE(ComputePair(Uav(0, 0, 0, 0), Uav(240.0, 0, 0, 0), p).los);
  EXPECT_FALSE(ComputePair(Uav(0, 0, 0, 0, 100), Uav(10, 0, 0, 0, 130), p).los);  // 30 m gap
  EXPECT_TRUE(ComputePair(Uav(0, 0, 0, 0, 100), Uav(10, 0, 0, 0, 129.9), p).los);

  PairGeometry g = ComputePair(Uav(0, 0, 0, 5, 100), Uav(3, 0, 180, 5, 102), p);
  EXPECT_TRUE(g.nmac);
  EXPECT_TRUE(g.los);
  g = ComputePair(Uav(0, 0, 0, 5, 100), Uav(3, 0, 180, 5, 105), p);  // gap 5 > 4
  EXPECT_FALSE(g.nmac);
  EXPECT_TRUE(g.los);
  g = ComputePair(Uav(0, 0, 0, 5, 100), Uav(4.5, 0, 180, 5, 100), p);
  EXPECT_FALSE(g.nmac);
  p.nmac_radius_m = 5.0;
  EXPECT_TRUE(ComputePair(Uav(0, 0, 0, 5, 100), Uav(4.5, 0, 180, 5, 100), p).nmac);
}

TEST(CpaTest, ConfigurableRadiusAndHalfHeight) {
  SeparationParams p = Params(60);
  p.radius_m = 100.0;
  const UavState a = Uav(0, 0, 90, 10), b = Uav(1000, 150, 270, 10);
  EXPECT_FALSE(ComputePair(a, b, p).conflict);
  p.radius_m = 200.0;
  const PairGeometry g = ComputePair(a, b, p);
  EXPECT_TRUE(g.conflict);
  EXPECT_NEAR(g.t_in_s, 50.0 - std::sqrt(200.0 * 200.0 - 150.0 * 150.0) / 20.0, 1e-9);
  p.half_height_m = 5.0;
  EXPECT_FALSE(ComputePair(a, Uav(1000, 150, 270, 10, 106), p).conflict);
}

TEST(CpaTest, NonFiniteInputIsNeverAConflict) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const UavState a = Uav(0, 0, 0, 10);
  for (const UavState& b :
       {Uav(nan, 0, 0, 10), Uav(0, 0, nan, 10), Uav(0, 0, 0, inf), Uav(inf, 0, 0, 10),
        Uav(0, 0, 0, 10, nan), Uav(0, 0, 0, 10, 100, inf)}) {
    const PairGeometry g = ComputePair(a, b, Params(60));
    EXPECT_FALSE(g.conflict);
    EXPECT_FALSE(g.los);
    EXPECT_FALSE(g.nmac);
  }
}

uint64_t Bits(double x) { return std::bit_cast<uint64_t>(x); }

TEST(CpaTest, SymmetricBitForBitOnRandomPairs) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> pos(-2000, 2000), trk(0, 360), spd(0, 20), alt(50, 150),
      vs(-3, 3);
  std::bernoulli_distribution coin(0.2);
  for (int k = 0; k < 20000; ++k) {
    UavState a = Uav(pos(rng), pos(rng), trk(rng), spd(rng), alt(rng), vs(rng));
    UavState b = Uav(pos(rng), pos(rng), trk(rng), spd(rng), alt(rng), vs(rng));
    if (coin(rng)) b.vertical_speed_mps = a.vertical_speed_mps;           // level relative
    if (coin(rng)) b.alt_m = a.alt_m + (coin(rng) ? 30.0 : -30.0);        // exactly at H
    if (coin(rng)) b.track_deg = a.track_deg, b.speed_mps = a.speed_mps;  // parallel
    if (coin(rng)) b.east_m = a.east_m, b.north_m = a.north_m;            // coincident
    const PairGeometry ab = ComputePair(a, b, Params(30));
    const PairGeometry ba = ComputePair(b, a, Params(30));
    ASSERT_EQ(Bits(ab.distance_m), Bits(ba.distance_m)) << k;
    ASSERT_EQ(Bits(ab.vertical_gap_m), Bits(ba.vertical_gap_m)) << k;
    ASSERT_EQ(Bits(ab.t_cpa_s), Bits(ba.t_cpa_s)) << k;
    ASSERT_EQ(Bits(ab.d_cpa_m), Bits(ba.d_cpa_m)) << k;
    ASSERT_EQ(Bits(ab.t_in_s), Bits(ba.t_in_s)) << k;
    ASSERT_EQ(Bits(ab.t_out_s), Bits(ba.t_out_s)) << k;
    ASSERT_EQ(ab.conflict, ba.conflict) << k;
    ASSERT_EQ(ab.los, ba.los) << k;
    ASSERT_EQ(ab.nmac, ba.nmac) << k;
    ExpectAllFinite(ab);
  }
}

// Independent check of the closed form: fly both UAVs forward in small time steps and test
// the puck directly.
TEST(CpaTest, AgreesWithTimeSteppedSimulationOnRandomPairs) {
  std::mt19937_64 rng(43);
  std::uniform_real_distribution<double> pos(-600, 600), trk(0, 360), spd(0, 15), alt(80, 120),
      vs(-2, 2);
  const double lookahead = 30.0, r = 240.0, h = 30.0, margin = 0.5;
  int conflicts = 0;
  for (int k = 0; k < 3000; ++k) {
    const UavState a = Uav(pos(rng), pos(rng), trk(rng), spd(rng), alt(rng), vs(rng));
    const UavState b = Uav(pos(rng), pos(rng), trk(rng), spd(rng), alt(rng), vs(rng));
    const PairGeometry g = ComputePair(a, b, Params(lookahead));
    const Eigen::Vector2d va = a.velocity(), vb = b.velocity();
    bool deep_inside = false;  // inside by a margin at some sampled t in [0, look-ahead)
    double min_d = 1e300;
    for (int s = 0; s <= 3000; ++s) {
      const double t = lookahead * s / 3000.0;
      const Eigen::Vector2d d = b.position() + vb * t - a.position() - va * t;
      const double gap =
          std::abs(b.alt_m + b.vertical_speed_mps * t - a.alt_m - a.vertical_speed_mps * t);
      min_d = std::min(min_d, d.norm());
      if (d.norm() < r - margin && gap < h - margin && t < lookahead - 0.05) deep_inside = true;
    }
    if (deep_inside) {
      EXPECT_TRUE(g.conflict) << k;
    }
    if (g.conflict) {
      ++conflicts;
      // Inside the puck during the part of the window within [0, look-ahead].
      const double t = 0.5 * (std::max(g.t_in_s, 0.0) + std::min(g.t_out_s, lookahead));
      const Eigen::Vector2d d = b.position() + vb * t - a.position() - va * t;
      const double gap =
          std::abs(b.alt_m + b.vertical_speed_mps * t - a.alt_m - a.vertical_speed_mps * t);
      EXPECT_LT(d.norm(), r + 1e-6) << k;
      EXPECT_LT(gap, h + 1e-6) << k;
      // t_cpa / d_cpa: the sampled minimum when the CPA lies inside the sampled span.
      if (g.t_cpa_s > 0.0 && g.t_cpa_s < lookahead) {
        EXPECT_NEAR(g.d_cpa_m, min_d, 0.05) << k;
      }
    }
  }
  EXPECT_GT(conflicts, 300);  // the sample exercises the conflict branch
}

}  // namespace
}  // namespace uavcr
