#include "core/city.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "core/episode.h"
#include "core/params.h"
#include "core/simulator.h"

namespace uavcr {
namespace {

// Pairs in loss of separation at t = 0, by brute force over every pair.
int PairsInLossOfSeparation(const Traffic& t) {
  int n = 0;
  for (int a = 0; a < t.size(); ++a) {
    for (int b = a + 1; b < t.size(); ++b) {
      const UavState& p = t.uavs[a];
      const UavState& q = t.uavs[b];
      n += (p.position() - q.position()).norm() < kSelfSeparationRadiusM &&
           std::abs(p.alt_m - q.alt_m) < kDefaultHalfHeightM;
    }
  }
  return n;
}

// `fly --city`'s density: 500 UAVs over 200 km^2.
CityParams FlyCity() {
  CityParams p;
  p.uavs = 500;
  p.side_m = 20000.0 * std::sqrt(0.5);
  return p;
}

TEST(CityTest, UniformTrafficStartsWithPairsInLossOfSeparation) {
  // The reason for start_apart: at this density about 0.15 pairs per UAV start so.
  int pairs = 0;
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    pairs += PairsInLossOfSeparation(GenerateCityTraffic(FlyCity(), seed));
  }
  EXPECT_GT(pairs, 5 * 40);
}

TEST(CityTest, StartApartLeavesNoPairInLossOfSeparationAndFewLossesInTheFirstSecond) {
  CityParams p = FlyCity();
  p.start_apart = true;
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const Traffic t = GenerateCityTraffic(p, seed);
    ASSERT_EQ(t.size(), 500);
    EXPECT_EQ(PairsInLossOfSeparation(t), 0) << "seed " << seed;
    for (const UavState& u : t.uavs) {
      EXPECT_GE(u.east_m, -0.5 * p.side_m);
      EXPECT_LT(u.east_m, 0.5 * p.side_m);
      EXPECT_GE(u.alt_m, p.alt_min_m);
      EXPECT_LT(u.alt_m, p.alt_max_m);
    }
  }
  // The simulator's accounting agrees: a run of one step with nobody turning counts no LoS
  // at t = 0 where the uniform traffic counts one per pair.
  SimOptions one_step;
  one_step.episode_length_s = 1.0;
  const auto none = [](const ConflictGraph&, const Traffic& t) {
    Decision d;
    d.uavs.resize(t.size());
    for (int i = 0; i < t.size(); ++i) d.uavs[i].target_track_deg = t.uavs[i].track_deg;
    return d;
  };
  const Traffic apart = GenerateCityTraffic(p, 9);
  const Traffic uniform = GenerateCityTraffic(FlyCity(), 9);
  const int at_start = PairsInLossOfSeparation(uniform);
  EXPECT_GE(RunEpisode(uniform, none, one_step).stats.los_events, at_start);
  // Pairs may still close in within the first second: far fewer than start in LoS.
  EXPECT_LT(RunEpisode(apart, none, one_step).stats.los_events, at_start / 10);
}

TEST(CityTest, StartApartIsReproducibleAndRedrawsOnlyWhereNeeded) {
  CityParams p = FlyCity();
  p.start_apart = true;
  const Traffic a = GenerateCityTraffic(p, 3);
  const Traffic b = GenerateCityTraffic(p, 3);
  const Traffic uniform = GenerateCityTraffic(FlyCity(), 3);
  int same_prefix = 0;
  while (same_prefix < a.size() && a.uavs[same_prefix].east_m == uniform.uavs[same_prefix].east_m) {
    ++same_prefix;
  }
  EXPECT_GT(same_prefix, 0);
  ASSERT_LT(same_prefix, a.size());
  // The first UAV drawn again is one the uniform draw put in loss of separation with one
  // before it.
  const UavState& redrawn = uniform.uavs[same_prefix];
  bool in_loss = false;
  for (int i = 0; i < same_prefix; ++i) {
    const UavState& u = uniform.uavs[i];
    in_loss = in_loss || ((u.position() - redrawn.position()).norm() < p.radius_m &&
                          std::abs(u.alt_m - redrawn.alt_m) < p.half_height_m);
  }
  EXPECT_TRUE(in_loss) << "UAV " << same_prefix << " was drawn again without need";
  for (int i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.uavs[i].east_m, b.uavs[i].east_m) << i;
    EXPECT_EQ(a.uavs[i].alt_m, b.uavs[i].alt_m) << i;
  }
}

// The run's own standard, not the default one: a larger radius leaves no pair within it.
TEST(CityTest, StartApartKeepsTheGivenSeparation) {
  CityParams p = FlyCity();
  p.start_apart = true;
  p.radius_m = 400.0;
  p.half_height_m = 60.0;
  const Traffic t = GenerateCityTraffic(p, 4);
  for (int a = 0; a < t.size(); ++a) {
    for (int b = a + 1; b < t.size(); ++b) {
      const UavState& u = t.uavs[a];
      const UavState& v = t.uavs[b];
      EXPECT_FALSE((u.position() - v.position()).norm() < 400.0 &&
                   std::abs(u.alt_m - v.alt_m) < 60.0)
          << a << " " << b;
    }
  }
}

TEST(CityTest, StartApartOnTooSmallASquareSaysSo) {
  CityParams p;
  p.uavs = 200;
  p.side_m = 500.0;
  p.start_apart = true;
  try {
    GenerateCityTraffic(p, 1);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("too dense"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace uavcr
