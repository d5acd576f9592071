#include "core/reward.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "core/random.h"
#include "core/scenario.h"

namespace uavcr {
namespace {

TEST(RewardTest, SeverityTermEndpointsAndShape) {
  EXPECT_DOUBLE_EQ(SeverityTerm(240.0, 240.0), 0.0);
  EXPECT_DOUBLE_EQ(SeverityTerm(500.0, 240.0), 0.0);
  EXPECT_DOUBLE_EQ(SeverityTerm(0.0, 240.0), 1.0);
  // d/R = 1/4: 1 - exp(1 - 2).
  EXPECT_NEAR(SeverityTerm(60.0, 240.0), 1.0 - std::exp(-1.0), 1e-12);
  EXPECT_NEAR(SeverityTerm(1e-9, 240.0), 1.0, 1e-12);
  double previous = 1.0;
  for (double d = 1.0; d < 240.0; d += 1.0) {
    const double s = SeverityTerm(d, 240.0);
    EXPECT_GT(s, 0.0);
    EXPECT_LE(s, previous);
    previous = s;
  }
}

TEST(RewardTest, DeviationTerm) {
  EXPECT_DOUBLE_EQ(DeviationTerm(0.0), 0.0);
  EXPECT_DOUBLE_EQ(DeviationTerm(45.0), -0.5);
  EXPECT_DOUBLE_EQ(DeviationTerm(-45.0), -0.5);
  EXPECT_NEAR(DeviationTerm(350.0), -10.0 / 90.0, 1e-12);  // 10 deg the short way
  EXPECT_NEAR(DeviationTerm(89.0), -89.0 / 90.0, 1e-12);
  EXPECT_DOUBLE_EQ(DeviationTerm(90.0), -10.0);
  EXPECT_DOUBLE_EQ(DeviationTerm(180.0), -10.0);
  EXPECT_DOUBLE_EQ(DeviationTerm(270.0), -10.0);
}

UavState Uav(double track, double intended, bool cooperative = true) {
  UavState u;
  u.track_deg = track;
  u.intended_track_deg = intended;
  u.speed_mps = 10.0;
  u.cooperative = cooperative;
  return u;
}

Conflict Edge(int a, int b, double d_cpa) {
  Conflict c;
  c.a = a;
  c.b = b;
  c.geometry.d_cpa_m = d_cpa;
  c.geometry.conflict = true;
  return c;
}

TEST(RewardTest, ComputeRewardsOnAHandBuiltGraph) {
  Traffic traffic;
  traffic.uavs = {Uav(30.0, 0.0), Uav(0.0, 0.0), Uav(200.0, 90.0), Uav(0.0, 0.0, false),
                  Uav(10.0, 0.0)};
  const ConflictGraph graph(5, {Edge(0, 1, 60.0), Edge(0, 2, 0.0), Edge(1, 3, 240.0)});
  const RewardWeights w{1.0, 2.0, 3.0};
  const std::vector<double> r = ComputeRewards(graph, traffic, 240.0, w);
  ASSERT_EQ(r.size(), 5u);
  const double sev60 = 1.0 - std::exp(-1.0);
  EXPECT_NEAR(r[0], -2.0 + 2.0 * (-30.0 / 90.0) - 3.0 * (sev60 + 1.0), 1e-12);
  EXPECT_NEAR(r[1], -2.0 + 0.0 - 3.0 * sev60, 1e-12);
  EXPECT_NEAR(r[2], -1.0 + 2.0 * -10.0 - 3.0 * 1.0, 1e-12);
  EXPECT_EQ(r[3], 0.0);  // non-cooperative
  EXPECT_NEAR(r[4], 2.0 * (-10.0 / 90.0), 1e-12);
}

TEST(RewardTest, RewardIsNeverPositive) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    Traffic traffic;
    const int n = 2 + UniformIndex(rng, 30);
    for (int i = 0; i < n; ++i) {
      UavState u;
      u.east_m = UniformReal(rng, -600.0, 600.0);
      u.north_m = UniformReal(rng, -600.0, 600.0);
      u.alt_m = UniformReal(rng, 80.0, 120.0);
      u.track_deg = UniformReal(rng, 0.0, 360.0);
      u.intended_track_deg = UniformReal(rng, 0.0, 360.0);
      u.speed_mps = UniformReal(rng, 0.0, 15.0);
      u.cooperative = UniformIndex(rng, 5) != 0;
      traffic.uavs.push_back(u);
    }
    SeparationParams sep;
    sep.lookahead_s = UniformReal(rng, 0.0, 60.0);
    const ConflictGraph graph = BuildConflictGraph(traffic, sep);
    const RewardWeights w{UniformReal(rng, 0.0, 3.0), UniformReal(rng, 0.0, 3.0),
                          UniformReal(rng, 0.0, 3.0)};
    const std::vector<double> r = ComputeRewards(graph, traffic, sep.radius_m, w);
    for (int i = 0; i < n; ++i) {
      ASSERT_LE(r[i], 0.0) << "trial " << trial << " uav " << i;
      if (graph.Degree(i) > 0 && traffic.uavs[i].cooperative && w.conflicts > 0.0) {
        ASSERT_LT(r[i], 0.0);
      }
    }
  }
}

TEST(RewardTest, RejectsNegativeWeightsAndMismatchedGraph) {
  Traffic traffic;
  traffic.uavs = {Uav(0, 0), Uav(0, 0)};
  const ConflictGraph graph(2, {});
  EXPECT_THROW(ComputeRewards(graph, traffic, 240.0, {-1.0, 1.0, 1.0}), std::invalid_argument);
  EXPECT_THROW(ComputeRewards(ConflictGraph(3, {}), traffic, 240.0), std::invalid_argument);
}

}  // namespace
}  // namespace uavcr
