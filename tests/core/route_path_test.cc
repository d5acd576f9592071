#include "core/route_path.h"

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <random>

#include "core/detection.h"
#include "core/route.h"
#include "tests/support/uav_builder.h"

namespace uavcr {
namespace {

uint64_t Bits(double x) { return std::bit_cast<uint64_t>(x); }

void ExpectSameBits(const PairGeometry& x, const PairGeometry& y) {
  EXPECT_EQ(Bits(x.distance_m), Bits(y.distance_m));
  EXPECT_EQ(Bits(x.vertical_gap_m), Bits(y.vertical_gap_m));
  EXPECT_EQ(Bits(x.t_cpa_s), Bits(y.t_cpa_s));
  EXPECT_EQ(Bits(x.d_cpa_m), Bits(y.d_cpa_m));
  EXPECT_EQ(Bits(x.t_in_s), Bits(y.t_in_s));
  EXPECT_EQ(Bits(x.t_out_s), Bits(y.t_out_s));
  EXPECT_EQ(x.conflict, y.conflict);
  EXPECT_EQ(x.los, y.los);
  EXPECT_EQ(x.nmac, y.nmac);
}

UavState Uav(double east, double north, double track, double speed) {
  return test_support::LevelUav("", east, north, track, speed);
}

SeparationParams Standard() {
  SeparationParams p;
  p.radius_m = 240.0;
  p.half_height_m = 30.0;
  p.lookahead_s = 20.0;
  return p;
}

// Flying north at 10 m/s to a waypoint 130 m ahead: the capture radius (30 m) is reached at
// (0, 100) after 10 s, where the next leg begins.
UavState NorthThenTurn(double next_east, double next_north) {
  UavState u = Uav(0.0, 0.0, 0.0, 10.0);
  u.route = {{0.0, 130.0, 100.0}, {next_east, next_north, 100.0}};
  return u;
}

TEST(RoutePathTest, TurnsWhereTheCaptureRadiusIsReached) {
  const PredictedPath p = PredictPath(NorthThenTurn(2000.0, 100.0), 20.0);
  ASSERT_EQ(p.size, 2);
  EXPECT_DOUBLE_EQ(p.pieces[1].t_start_s, 10.0);
  const Kinematics& leg = p.pieces[1].line;
  EXPECT_NEAR(leg.v_east_mps, 10.0, 1e-12);
  EXPECT_NEAR(leg.v_north_mps, 0.0, 1e-12);
  // The piece's line passes the turn point at the turn time.
  EXPECT_NEAR(leg.east_m + leg.v_east_mps * 10.0, 0.0, 1e-9);
  EXPECT_NEAR(leg.north_m + leg.v_north_mps * 10.0, 100.0, 1e-9);
}

TEST(RoutePathTest, StraightWhereTheRouteCannotTurnInTime) {
  // Beyond the horizon, after the last waypoint, off the route, hovering, or without one.
  EXPECT_TRUE(PredictPath(NorthThenTurn(2000.0, 100.0), 9.0).straight());
  UavState last = Uav(0.0, 0.0, 0.0, 10.0);
  last.route = {{0.0, 130.0, 100.0}};
  EXPECT_TRUE(PredictPath(last, 20.0).straight());
  UavState off = NorthThenTurn(2000.0, 100.0);
  off.track_deg = 20.0;  // advised away: beyond the 5 deg tolerance
  ASSERT_FALSE(OnRoute(off));
  EXPECT_TRUE(PredictPath(off, 20.0).straight());
  UavState hover = NorthThenTurn(2000.0, 100.0);
  hover.speed_mps = 0.0;
  EXPECT_TRUE(PredictPath(hover, 20.0).straight());
  EXPECT_TRUE(PredictPath(Uav(0.0, 0.0, 0.0, 10.0), 20.0).straight());
}

TEST(RoutePathTest, ATurnTowardTrafficIsAConflictBeforeTheTurn) {
  // B hovers at (300, 100), east of the turn point. Straight, A passes 300 m west of it (no
  // conflict); turning east at t = 10 s it flies straight at B: inside 240 m at
  // 10 + 60 / 10 = 16 s, closest (0 m) at 40 s, out at 64 s.
  const UavState a = NorthThenTurn(2000.0, 100.0);
  const UavState b = Uav(300.0, 100.0, 0.0, 0.0);
  const SeparationParams p = Standard();
  ASSERT_FALSE(ComputePair(a, b, p).conflict);
  const PairGeometry g = ComputePairOnPaths(PredictPath(a, 20.0), PredictPath(b, 20.0), p);
  EXPECT_TRUE(g.conflict);
  EXPECT_NEAR(g.t_in_s, 16.0, 1e-9);
  EXPECT_NEAR(g.t_out_s, 64.0, 1e-9);
  EXPECT_NEAR(g.t_cpa_s, 40.0, 1e-9);
  EXPECT_NEAR(g.d_cpa_m, 0.0, 1e-6);
  EXPECT_NEAR(g.distance_m, std::hypot(300.0, 100.0), 1e-9);
  EXPECT_FALSE(g.los);
  // Beyond a 15 s look-ahead it begins too late to count.
  SeparationParams shorter = p;
  shorter.lookahead_s = 15.0;
  EXPECT_FALSE(ComputePairOnPaths(PredictPath(a, 15.0), PredictPath(b, 15.0), shorter).conflict);
}

TEST(RoutePathTest, ATurnAwayFromTrafficIsNoConflict) {
  // B hovers 400 m north. Straight, A enters its circle at (400 - 240) / 10 = 16 s; turning
  // west at (0, 100) after 10 s it never comes closer than the 300 m of the turn point.
  const UavState a = NorthThenTurn(-2000.0, 100.0);
  const UavState b = Uav(0.0, 400.0, 0.0, 0.0);
  const SeparationParams p = Standard();
  const PairGeometry straight = ComputePair(a, b, p);
  ASSERT_TRUE(straight.conflict);
  EXPECT_NEAR(straight.t_in_s, 16.0, 1e-9);
  const PairGeometry g = ComputePairOnPaths(PredictPath(a, 20.0), PredictPath(b, 20.0), p);
  EXPECT_FALSE(g.conflict);
  EXPECT_NEAR(g.t_cpa_s, 10.0, 1e-9);
  EXPECT_NEAR(g.d_cpa_m, 300.0, 1e-9);
  EXPECT_GT(g.t_in_s, g.t_out_s);  // no window
}

TEST(RoutePathTest, ADivergingPairThatMeetsAfterATurnIsNotBehind) {
  // A flies away from B, which hovers 250 m south (outside the circle), then turns back
  // south at (0, 50) after 5 s and flies through it: the closest approach is in the future,
  // so resumption does not take the pair for one behind its CPA.
  UavState a = Uav(0.0, 0.0, 0.0, 10.0);
  a.route = {{0.0, 80.0, 100.0}, {0.0, -2000.0, 100.0}};  // turns at (0, 50) after 5 s
  const UavState b = Uav(0.0, -250.0, 0.0, 0.0);
  const SeparationParams p = Standard();
  const PairGeometry straight = ComputePair(a, b, p);
  EXPECT_LE(straight.t_cpa_s, 0.0);
  const PairGeometry g = ComputePairOnPaths(PredictPath(a, 20.0), PredictPath(b, 20.0), p);
  EXPECT_TRUE(g.conflict);
  EXPECT_NEAR(g.t_in_s, 5.0 + (300.0 - 240.0) / 10.0, 1e-9);
  EXPECT_NEAR(g.t_cpa_s, 35.0, 1e-9);
  EXPECT_GT(g.t_cpa_s, 0.0);
}

TEST(RoutePathTest, TwoStraightPathsAreComputePairBitForBit) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> pos(-2000.0, 2000.0), trk(0.0, 360.0), spd(0.0, 15.0),
      alt(50.0, 150.0), vs(-3.0, 3.0);
  const SeparationParams p = Standard();
  for (int k = 0; k < 2000; ++k) {
    UavState a = Uav(pos(rng), pos(rng), trk(rng), spd(rng));
    UavState b = Uav(pos(rng), pos(rng), trk(rng), spd(rng));
    a.alt_m = alt(rng);
    b.alt_m = alt(rng);
    a.vertical_speed_mps = vs(rng);
    ExpectSameBits(ComputePairOnPaths(PredictPath(a, 20.0), PredictPath(b, 20.0), p),
                   ComputePair(a, b, p));
  }
}

TEST(RoutePathTest, SymmetricBitForBitAndContinuous) {
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> pos(-600.0, 600.0), spd(5.0, 15.0), alt(80.0, 120.0),
      turn(-90.0, 90.0), leg(100.0, 300.0), vs(-2.0, 2.0);
  const SeparationParams p = Standard();
  int turning = 0;
  const auto routed = [&] {
    UavState u = Uav(pos(rng), pos(rng), 0.0, spd(rng));
    u.alt_m = alt(rng);
    u.vertical_speed_mps = vs(rng);
    double track = std::uniform_real_distribution<double>(0.0, 360.0)(rng);
    u.track_deg = u.intended_track_deg = track;
    double e = u.east_m, n = u.north_m;
    for (int w = 0; w < 4; ++w) {
      const double l = w == 0 ? leg(rng) * 0.3 : leg(rng);
      e += l * std::sin(track * M_PI / 180.0);
      n += l * std::cos(track * M_PI / 180.0);
      u.route.push_back({e, n, 100.0});
      track += turn(rng);
    }
    return u;
  };
  for (int k = 0; k < 3000; ++k) {
    const UavState a = routed(), b = routed();
    const PredictedPath pa = PredictPath(a, 20.0), pb = PredictPath(b, 20.0);
    turning += pa.straight() ? 0 : 1;
    ExpectSameBits(ComputePairOnPaths(pa, pb, p), ComputePairOnPaths(pb, pa, p));
    // Each piece begins where the last one is at that time.
    for (int s = 1; s < pa.size; ++s) {
      const double t = pa.pieces[s].t_start_s;
      const Kinematics& u = pa.pieces[s - 1].line;
      const Kinematics& v = pa.pieces[s].line;
      EXPECT_NEAR(u.east_m + u.v_east_mps * t, v.east_m + v.v_east_mps * t, 1e-9);
      EXPECT_NEAR(u.north_m + u.v_north_mps * t, v.north_m + v.v_north_mps * t, 1e-9);
      EXPECT_LT(t, 20.0);
    }
  }
  EXPECT_GT(turning, 1000);
}

TEST(RoutePathTest, DetectionReportsTheTurnConflict) {
  Traffic t;
  t.uavs = {NorthThenTurn(2000.0, 100.0), Uav(300.0, 100.0, 0.0, 0.0)};
  const std::vector<Conflict> c = DetectConflicts(t, Standard());
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].geometry.t_in_s, 16.0, 1e-9);
  // The shield's variant (extra radii) predicts straight flight: no conflict.
  EXPECT_TRUE(DetectConflictsInvolving(t, {true, true}, {0.0, 0.0}, Standard()).empty());
}

}  // namespace
}  // namespace uavcr
