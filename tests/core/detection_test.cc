#include "core/detection.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <ostream>
#include <random>
#include <stdexcept>
#include <string>

#include "core/city.h"

namespace uavcr {
namespace {

uint64_t Bits(double x) { return std::bit_cast<uint64_t>(x); }

// Exact equality of two detection results, field by field and bit for bit.
void ExpectSameConflicts(const std::vector<Conflict>& got, const std::vector<Conflict>& want,
                         const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (size_t k = 0; k < got.size(); ++k) {
    const Conflict& x = got[k];
    const Conflict& y = want[k];
    ASSERT_EQ(x.a, y.a) << what << " #" << k;
    ASSERT_EQ(x.b, y.b) << what << " #" << k;
    ASSERT_EQ(Bits(x.geometry.distance_m), Bits(y.geometry.distance_m)) << what;
    ASSERT_EQ(Bits(x.geometry.vertical_gap_m), Bits(y.geometry.vertical_gap_m)) << what;
    ASSERT_EQ(Bits(x.geometry.t_cpa_s), Bits(y.geometry.t_cpa_s)) << what;
    ASSERT_EQ(Bits(x.geometry.d_cpa_m), Bits(y.geometry.d_cpa_m)) << what;
    ASSERT_EQ(Bits(x.geometry.t_in_s), Bits(y.geometry.t_in_s)) << what;
    ASSERT_EQ(Bits(x.geometry.t_out_s), Bits(y.geometry.t_out_s)) << what;
    ASSERT_EQ(x.geometry.conflict, y.geometry.conflict) << what;
    ASSERT_EQ(x.geometry.los, y.geometry.los) << what;
    ASSERT_EQ(x.geometry.nmac, y.geometry.nmac) << what;
  }
}

void ExpectSortedUnique(const std::vector<Conflict>& c) {
  for (size_t k = 0; k < c.size(); ++k) {
    ASSERT_LT(c[k].a, c[k].b);
    if (k > 0) {
      ASSERT_TRUE(c[k - 1].a < c[k].a || (c[k - 1].a == c[k].a && c[k - 1].b < c[k].b));
    }
  }
}

// Returns the reference result.
std::vector<Conflict> ExpectGridMatchesAllPairs(const Traffic& t, const SeparationParams& p,
                                                const std::string& what) {
  const std::vector<Conflict> grid = DetectConflicts(t, p);
  const std::vector<Conflict> ref = DetectAllPairs(t, p);
  ExpectSortedUnique(ref);
  ExpectSameConflicts(grid, ref, what + " conflicts");
  const std::vector<Conflict> los = DetectLos(t, p);
  ExpectSameConflicts(los, DetectLosAllPairs(t, p), what + " los");
  // Every LoS pair is a conflict.
  size_t k = 0;
  for (const Conflict& l : los) {
    while (k < ref.size() && (ref[k].a < l.a || (ref[k].a == l.a && ref[k].b < l.b))) ++k;
    EXPECT_TRUE(k < ref.size() && ref[k].a == l.a && ref[k].b == l.b) << what;
  }
  return ref;
}

// Random traffic over a square, optionally climbing/descending and in clusters.
Traffic RandomTraffic(int n, double side_m, double max_speed, bool vertical, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> pos(-0.5 * side_m, 0.5 * side_m), trk(0, 360),
      spd(0, max_speed), alt(60, 120), vs(-2, 2);
  Traffic t;
  for (int i = 0; i < n; ++i) {
    UavState u;
    u.id = std::to_string(i);
    u.east_m = pos(rng);
    u.north_m = pos(rng);
    u.track_deg = trk(rng);
    u.speed_mps = spd(rng);
    u.alt_m = alt(rng);
    u.vertical_speed_mps = vertical ? vs(rng) : 0.0;
    t.uavs.push_back(u);
  }
  return t;
}

SeparationParams WithLookahead(double s) {
  SeparationParams p;
  p.lookahead_s = s;
  return p;
}

struct DensityCase {
  int n;
  double side_m;
  double max_speed;
  bool vertical;
  double lookahead_s;
};

void PrintTo(const DensityCase& c, std::ostream* os) {
  *os << c.n << " UAVs over " << c.side_m << " m, speeds to " << c.max_speed << " m/s"
      << (c.vertical ? ", climbing" : ", level") << ", look-ahead " << c.lookahead_s << " s";
}

class GridEqualsAllPairsTest : public ::testing::TestWithParam<DensityCase> {};

TEST_P(GridEqualsAllPairsTest, SameConflictsAndLos) {
  const DensityCase c = GetParam();
  const Traffic t = RandomTraffic(c.n, c.side_m, c.max_speed, c.vertical, 1000 + c.n);
  const std::vector<Conflict> ref =
      ExpectGridMatchesAllPairs(t, WithLookahead(c.lookahead_s), "case");
  EXPECT_GT(ref.size(), 0u);  // each case has conflicts to compare
}

INSTANTIATE_TEST_SUITE_P(
    Densities, GridEqualsAllPairsTest,
    ::testing::Values(DensityCase{2000, 20000, 15, false, 30},  // sparse, city-like speeds
                      DensityCase{2000, 8000, 15, true, 30},    // city density
                      DensityCase{2500, 3000, 15, true, 8},     // dense, short look-ahead
                      DensityCase{2000, 3000, 15, false, 60},   // dense, long look-ahead
                      DensityCase{2000, 50000, 60, true, 120},  // fast, very long look-ahead
                      DensityCase{2000, 1500, 1, false, 0}));   // hovering crowd, LoS only

TEST(DetectionTest, CitySnapshotsAtSeveralLookaheads) {
  CityParams cp;
  cp.uavs = 2000;
  cp.side_m = 20000.0 * std::sqrt(2000 / 10000.0);
  const Traffic t = GenerateCityTraffic(cp, 77);
  for (double la : {8.0, 60.0}) {
    ExpectGridMatchesAllPairs(t, WithLookahead(la), "city la=" + std::to_string(la));
  }
}

// Routed city traffic: the UAVs turn at waypoints within the look-ahead, so the grid's boxes
// must hold the turning paths and the pairs must be computed along them.
TEST(DetectionTest, RoutedCityMatchesAllPairsAndFollowsTheTurns) {
  CityParams cp;
  cp.uavs = 1500;
  cp.side_m = 20000.0 * std::sqrt(1500 / 10000.0);
  cp.min_legs = 2;
  cp.max_legs = 5;
  const Traffic routed = GenerateCityTraffic(cp, 78);
  Traffic straight = routed;
  for (UavState& u : straight.uavs) u.route.clear();
  for (double la : {20.0, 60.0}) {
    const std::vector<Conflict> got =
        ExpectGridMatchesAllPairs(routed, WithLookahead(la), "routed la=" + std::to_string(la));
    const std::vector<Conflict> flat = DetectConflicts(straight, WithLookahead(la));
    // The turns move conflicts both ways: some appear, some vanish.
    size_t only_routed = 0, only_straight = 0, i = 0, j = 0;
    while (i < got.size() || j < flat.size()) {
      const bool take_got =
          j == flat.size() || (i < got.size() && (got[i].a < flat[j].a ||
                                                  (got[i].a == flat[j].a && got[i].b < flat[j].b)));
      const bool take_flat =
          i == got.size() || (j < flat.size() && (flat[j].a < got[i].a ||
                                                  (flat[j].a == got[i].a && flat[j].b < got[i].b)));
      if (take_got) {
        ++only_routed, ++i;
      } else if (take_flat) {
        ++only_straight, ++j;
      } else {
        ++i, ++j;
      }
    }
    EXPECT_GT(only_routed, 0u) << la;
    EXPECT_GT(only_straight, 0u) << la;
  }
}

TEST(DetectionTest, ClusteredTrafficWithMixedSpeeds) {
  // Tight clusters far apart plus a few very fast UAVs that set the cell size.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> jitter(0, 300);
  std::uniform_real_distribution<double> trk(0, 360), spd(0, 15);
  Traffic t;
  for (int i = 0; i < 2400; ++i) {
    UavState u;
    const int cluster = i % 4;
    u.east_m = cluster * 7000.0 + jitter(rng);
    u.north_m = (cluster % 2) * -5000.0 + jitter(rng);
    u.track_deg = trk(rng);
    u.speed_mps = i % 300 == 0 ? 120.0 : spd(rng);
    u.alt_m = 100.0;
    t.uavs.push_back(u);
  }
  ExpectGridMatchesAllPairs(t, WithLookahead(30), "clusters");
}

TEST(DetectionTest, AllUavsAtOnePoint) {
  Traffic t;
  for (int i = 0; i < 700; ++i) {
    UavState u;
    u.east_m = 123.0;
    u.north_m = -45.0;
    u.alt_m = 100.0;
    u.track_deg = i * 7.0;
    u.speed_mps = (i % 5) * 3.0;
    t.uavs.push_back(u);
  }
  ExpectGridMatchesAllPairs(t, WithLookahead(30), "one point");
  EXPECT_EQ(DetectConflicts(t, WithLookahead(30)).size(), 700u * 699u / 2u);
  EXPECT_EQ(DetectLos(t, WithLookahead(30)).size(), 700u * 699u / 2u);
}

TEST(DetectionTest, ZeroAndOneUav) {
  Traffic t;
  EXPECT_TRUE(DetectConflicts(t, WithLookahead(30)).empty());
  EXPECT_TRUE(DetectAllPairs(t, WithLookahead(30)).empty());
  EXPECT_TRUE(DetectLos(t, WithLookahead(30)).empty());
  t.uavs.push_back(UavState{});
  EXPECT_TRUE(DetectConflicts(t, WithLookahead(30)).empty());
  EXPECT_TRUE(DetectLos(t, WithLookahead(30)).empty());
}

TEST(DetectionTest, SimpleHeadOnPairIsFound) {
  Traffic t;
  UavState a, b, far;
  a.track_deg = 90;
  a.speed_mps = 10;
  b.east_m = 1000;
  b.track_deg = 270;
  b.speed_mps = 10;
  far.east_m = 5000;
  t.uavs = {a, far, b};
  const std::vector<Conflict> c = DetectConflicts(t, WithLookahead(60));
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].a, 0);
  EXPECT_EQ(c[0].b, 2);
  EXPECT_NEAR(c[0].geometry.t_in_s, 38.0, 1e-9);
  EXPECT_TRUE(DetectConflicts(t, WithLookahead(30)).empty());
}

TEST(DetectionTest, HugeExtentsStayCorrectAndBounded) {
  // A dense cluster plus UAVs scattered over 2e7 m and one at 1e13 m: the grid must grow its
  // cells instead of its cell count.
  Traffic t = RandomTraffic(2000, 3000, 15, false, 9);
  std::mt19937_64 rng(10);
  std::uniform_real_distribution<double> wide(-1e7, 1e7);
  for (int i = 0; i < 200; ++i) {
    UavState u;
    u.east_m = wide(rng);
    u.north_m = wide(rng);
    u.speed_mps = 10;
    u.alt_m = 100;
    t.uavs.push_back(u);
  }
  UavState remote;
  remote.east_m = 1e13;
  remote.north_m = -1e13;
  remote.alt_m = 100;
  t.uavs.push_back(remote);
  remote.east_m += 100;  // a conflict pair out there too
  t.uavs.push_back(remote);
  ExpectGridMatchesAllPairs(t, WithLookahead(30), "huge extent");
  const std::vector<Conflict> c = DetectConflicts(t, WithLookahead(30));
  ASSERT_FALSE(c.empty());
  EXPECT_EQ(c.back().a, t.size() - 2);
  EXPECT_EQ(c.back().b, t.size() - 1);
}

TEST(DetectionTest, NonFiniteUavsAndLookaheadsFallBackGracefully) {
  Traffic t = RandomTraffic(500, 2000, 15, true, 12);
  t.uavs[3].east_m = std::numeric_limits<double>::quiet_NaN();
  t.uavs[7].speed_mps = std::numeric_limits<double>::infinity();
  t.uavs[11].alt_m = -std::numeric_limits<double>::infinity();
  ExpectGridMatchesAllPairs(t, WithLookahead(30), "non-finite uavs");
  for (const Conflict& c : DetectConflicts(t, WithLookahead(30))) {
    EXPECT_NE(c.a, 3);
    EXPECT_NE(c.b, 7);
  }
  const Traffic u = RandomTraffic(300, 2000, 15, true, 13);
  ExpectGridMatchesAllPairs(u, WithLookahead(std::numeric_limits<double>::infinity()), "inf la");
  ExpectGridMatchesAllPairs(u, WithLookahead(std::numeric_limits<double>::quiet_NaN()), "nan la");
  ExpectGridMatchesAllPairs(u, WithLookahead(-5.0), "negative la");
  ExpectGridMatchesAllPairs(u, WithLookahead(1e7), "huge la");
}

TEST(DetectionTest, RadiusAndHalfHeightAreHonoured) {
  const Traffic t = RandomTraffic(2000, 5000, 15, true, 21);
  SeparationParams p = WithLookahead(30);
  for (double r : {50.0, 600.0}) {
    p.radius_m = r;
    p.half_height_m = r / 8.0;
    ExpectGridMatchesAllPairs(t, p, "r=" + std::to_string(r));
  }
}

TEST(DetectionTest, RepeatedCallsGiveTheSameResult) {
  const Traffic big = RandomTraffic(2000, 6000, 15, true, 31);
  const Traffic small = RandomTraffic(50, 1000, 15, true, 32);
  const std::vector<Conflict> first = DetectConflicts(big, WithLookahead(30));
  DetectConflicts(small, WithLookahead(8));  // reuses (and shrinks into) the scratch space
  ExpectSameConflicts(DetectConflicts(big, WithLookahead(30)), first, "repeat");
}

// The grid restricted to pairs with a flagged UAV equals the all-pairs reference filtered the
// same way, also with the large radius and look-ahead the shield asks for.
TEST(DetectionTest, InvolvingEqualsFilteredAllPairs) {
  const Traffic t = RandomTraffic(2000, 8000, 15, true, 41);
  std::vector<bool> involved(t.uavs.size(), false);
  for (size_t i = 0; i < involved.size(); i += 37) involved[i] = true;
  for (double r : {240.0, 1100.0}) {
    SeparationParams p = WithLookahead(24);
    p.radius_m = r;
    std::vector<Conflict> want;
    for (const Conflict& c : DetectAllPairs(t, p)) {
      if (involved[c.a] || involved[c.b]) want.push_back(c);
    }
    EXPECT_GT(want.size(), 0u);
    ExpectSameConflicts(DetectConflictsInvolving(t, involved, p), want,
                        "involving r=" + std::to_string(r));
  }
  // No flag: nothing; every flag: everything.
  EXPECT_TRUE(
      DetectConflictsInvolving(t, std::vector<bool>(t.uavs.size(), false), WithLookahead(30))
          .empty());
  ExpectSameConflicts(
      DetectConflictsInvolving(t, std::vector<bool>(t.uavs.size(), true), WithLookahead(30)),
      DetectConflicts(t, WithLookahead(30)), "all flagged");
  EXPECT_THROW(DetectConflictsInvolving(t, std::vector<bool>(3, true), WithLookahead(30)),
               std::invalid_argument);
}

// A reach of its own per UAV: each pair with a flagged UAV is decided by ComputePair with the
// radius plus both UAVs' extras, exactly as the all-pairs reference with that radius decides
// it; unflagged UAVs with a large extra (the grid's cell follows the largest box) change
// nothing; bad extras are refused.
TEST(DetectionTest, InvolvingWithExtraRadiiEqualsPerPairReference) {
  const Traffic t = RandomTraffic(1500, 8000, 15, true, 43);
  const int n = t.size();
  std::vector<bool> involved(n, false);
  std::vector<double> extra(n, 0.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> reach(0.0, 600.0);
  for (int i = 0; i < n; ++i) {
    involved[i] = i % 29 == 0;
    extra[i] = involved[i] || i % 5 == 0 ? reach(rng) : 0.0;
  }
  SeparationParams p = WithLookahead(15);
  p.radius_m = 270.0;
  std::vector<Conflict> want;
  size_t beyond_plain = 0;  // found only thanks to the extras
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      if (!involved[a] && !involved[b]) continue;
      SeparationParams pair = p;
      pair.radius_m = p.radius_m + extra[a] + extra[b];  // in that order, as documented
      const PairGeometry g = ComputePair(t.uavs[a], t.uavs[b], pair);
      if (!g.conflict) continue;
      want.push_back({a, b, g});
      if (!ComputePair(t.uavs[a], t.uavs[b], p).conflict) ++beyond_plain;
    }
  }
  EXPECT_GT(beyond_plain, 100u);
  ExpectSameConflicts(DetectConflictsInvolving(t, involved, extra, p), want, "extra radii");
  // Zero extras are the plain call.
  ExpectSameConflicts(DetectConflictsInvolving(t, involved, std::vector<double>(n, 0.0), p),
                      DetectConflictsInvolving(t, involved, p), "zero extras");
  for (double bad :
       {-1.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    std::vector<double> e = extra;
    e[3] = bad;
    EXPECT_THROW(DetectConflictsInvolving(t, involved, e, p), std::invalid_argument) << bad;
  }
  EXPECT_THROW(DetectConflictsInvolving(t, involved, std::vector<double>(n - 1, 0.0), p),
               std::invalid_argument);
}

// --- City traffic ------------------------------------------------------------------------

TEST(CityTrafficTest, SeededAndWithinItsRanges) {
  CityParams p;
  p.uavs = 5000;
  p.side_m = 4000;
  const Traffic a = GenerateCityTraffic(p, 99);
  const Traffic b = GenerateCityTraffic(p, 99);
  const Traffic c = GenerateCityTraffic(p, 100);
  ASSERT_EQ(a.size(), 5000);
  EXPECT_EQ(a.uavs.front().id, "C00001");
  EXPECT_EQ(a.uavs[4999].id, "C05000");
  EXPECT_EQ(a.origin.lat_deg, p.origin.lat_deg);
  double mean_e = 0.0, mean_track = 0.0;
  bool differs = false;
  for (int i = 0; i < a.size(); ++i) {
    const UavState& u = a.uavs[i];
    EXPECT_EQ(u.east_m, b.uavs[i].east_m);
    EXPECT_EQ(u.track_deg, b.uavs[i].track_deg);
    differs = differs || u.east_m != c.uavs[i].east_m;
    EXPECT_GE(u.east_m, -2000.0);
    EXPECT_LT(u.east_m, 2000.0);
    EXPECT_GE(u.north_m, -2000.0);
    EXPECT_LT(u.north_m, 2000.0);
    EXPECT_GE(u.track_deg, 0.0);
    EXPECT_LT(u.track_deg, 360.0);
    EXPECT_GE(u.speed_mps, 5.0);
    EXPECT_LT(u.speed_mps, 15.0);
    EXPECT_GE(u.alt_m, 60.0);
    EXPECT_LT(u.alt_m, 120.0);
    EXPECT_EQ(u.intended_track_deg, u.track_deg);
    EXPECT_EQ(u.vertical_speed_mps, 0.0);
    mean_e += u.east_m / a.size();
    mean_track += u.track_deg / a.size();
  }
  EXPECT_TRUE(differs);
  EXPECT_NEAR(mean_e, 0.0, 60.0);       // uniform: sd of the mean ~ 16 m
  EXPECT_NEAR(mean_track, 180.0, 5.0);  // sd of the mean ~ 1.5 deg
}

}  // namespace
}  // namespace uavcr
