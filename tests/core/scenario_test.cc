#include "core/scenario.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <set>
#include <stdexcept>

#include "core/angles.h"
#include "core/detection.h"
#include "core/geodesy.h"
#include "core/random.h"
#include "core/simulator.h"

namespace uavcr {
namespace {

constexpr double kNm = 1852.0;

TEST(ScenarioSeedTest, TrainAndEvalDomainsAreDisjoint) {
  std::set<uint64_t> seen;
  for (uint64_t base : {0ULL, 1ULL, 12345ULL}) {
    for (uint64_t i = 0; i < 1000; ++i) {
      const uint64_t train = ScenarioSeed(SeedDomain::kTrain, base, i);
      const uint64_t eval = ScenarioSeed(SeedDomain::kEval, base, i);
      EXPECT_EQ(train >> 63, 0u);
      EXPECT_EQ(eval >> 63, 1u);
      EXPECT_EQ(train, ScenarioSeed(SeedDomain::kTrain, base, i));
      seen.insert(train);
      seen.insert(eval);
    }
  }
  EXPECT_EQ(seen.size(), 6000u);
}

// Issue 13: a seed belongs to one domain, so training, validation and evaluation never fly
// the same scenario, whatever the base seeds and indices.
TEST(ScenarioSeedTest, TheThreeDomainsNeverShareASeed) {
  const SeedDomain domains[] = {SeedDomain::kTrain, SeedDomain::kValidate, SeedDomain::kEval};
  std::set<uint64_t> seen;
  int drawn = 0;
  for (uint64_t base : {0ULL, 1ULL, 2ULL, 12345ULL, ~0ULL}) {
    for (uint64_t i = 0; i < 2000; ++i) {
      for (SeedDomain d : domains) {
        const uint64_t seed = ScenarioSeed(d, base, i);
        EXPECT_EQ(SeedDomainOf(seed), d) << SeedDomainName(d) << " base " << base << " i " << i;
        seen.insert(seed);
        ++drawn;
      }
    }
  }
  EXPECT_EQ(static_cast<int>(seen.size()), drawn);
}

// The training domain keeps the values it had before validation had a domain: the seed of
// the scenarios every training run flew (checked against the formula of the two-domain days).
TEST(ScenarioSeedTest, TrainingAndEvaluationSeedsKeepTheirValues) {
  for (uint64_t base : {1ULL, 7ULL}) {
    for (uint64_t i = 0; i < 1000; ++i) {
      const uint64_t h = SplitMix64Hash(SplitMix64Hash(base) ^ i);
      EXPECT_EQ(ScenarioSeed(SeedDomain::kTrain, base, i), h & ~(1ULL << 63));
      EXPECT_EQ(ScenarioSeed(SeedDomain::kEval, base, i), h | (1ULL << 63));
    }
  }
}

TEST(ScenarioSeedTest, ValidationSetsDifferFromEvaluationSets) {
  const std::vector<Scenario> eval = EvalScenarios(4, 20, 1, 0);
  const std::vector<Scenario> validate = EvalScenarios(4, 20, 1, 0, SeedDomain::kValidate);
  ASSERT_EQ(validate.size(), 20u);
  for (size_t i = 0; i < eval.size(); ++i) {
    EXPECT_EQ(SeedDomainOf(validate[i].seed), SeedDomain::kValidate);
    EXPECT_NE(eval[i].traffic.uavs[0].speed_mps, validate[i].traffic.uavs[0].speed_mps);
  }
}

TEST(CreConfTest, BlueSkyCheckCase) {
  // SPEC §11: target 52N 4E, track 0, 100 m/s, R = 5 NM, dpsi 90, cpa 0.5 NM, t_loss 120 s.
  const LocalFrame frame(GeoPoint{52.0, 4.0, 0.0});
  UavState target;
  target.track_deg = 0.0;
  target.speed_mps = 100.0;
  const std::optional<UavState> intruder =
      CreConf(target, 90.0, 0.5 * kNm, 120.0, 5.0 * kNm, 100.0);
  ASSERT_TRUE(intruder.has_value());
  EXPECT_NEAR(intruder->track_deg, 90.0, 1e-9);

  const GeoPoint geo = frame.ToGeo({intruder->east_m, intruder->north_m, 0.0});
  double distance_m = 0.0, azimuth_deg = 0.0;
  ASSERT_TRUE(VincentyInverse(frame.origin(), geo, &distance_m, &azimuth_deg));
  EXPECT_NEAR(WrapDeg360(azimuth_deg), 313.0, 0.5);
  EXPECT_NEAR(distance_m / kNm, 14.15, 0.02);

  SeparationParams params;
  params.radius_m = 5.0 * kNm;
  params.lookahead_s = 300.0;
  const PairGeometry g = ComputePair(target, *intruder, params);
  EXPECT_TRUE(g.conflict);
  EXPECT_FALSE(g.los);
  EXPECT_NEAR(g.t_in_s, 120.0, 1.0);
  // BlueSky reports about 0.49 NM (its flat-earth distance and bearing); in the exact local
  // frame the placement gives the requested 0.5 NM.
  EXPECT_NEAR(g.d_cpa_m / kNm, 0.495, 0.01);

  // Flown: separation is lost at t_loss (the first step ending after it).
  SimOptions options;
  options.separation = params;
  options.episode_length_s = 130.0;
  Simulator sim(Traffic{frame.origin(), {target, *intruder}}, options);
  while (sim.stats().los_events == 0 && !sim.Done()) sim.Step();
  EXPECT_GE(sim.time_s(), 120.0 - 1e-9);
  EXPECT_LE(sim.time_s(), 121.0 + 1e-9);
}

TEST(CreConfTest, PlacementGivesRequestedCpaAndTimeToLoss) {
  std::mt19937_64 rng(3);
  SeparationParams params;
  params.lookahead_s = 1e6;
  for (int i = 0; i < 500; ++i) {
    UavState target;
    target.east_m = UniformReal(rng, -1000.0, 1000.0);
    target.north_m = UniformReal(rng, -1000.0, 1000.0);
    target.alt_m = 100.0;
    target.track_deg = UniformReal(rng, 0.0, 360.0);
    target.speed_mps = UniformReal(rng, 5.0, 15.0);
    const double dpsi = UniformReal(rng, -180.0, 180.0);
    const double cpa = UniformReal(rng, 0.0, 239.0);
    const double t_loss = UniformReal(rng, 5.0, 30.0);
    const double speed = UniformReal(rng, 5.0, 15.0);
    const std::optional<UavState> intruder = CreConf(target, dpsi, cpa, t_loss, 240.0, speed);
    ASSERT_TRUE(intruder.has_value());
    if ((target.velocity() - intruder->velocity()).norm() < 0.5) continue;
    EXPECT_NEAR(AngleDiffDeg(intruder->track_deg, target.track_deg), WrapDeg180(dpsi), 1e-9);
    EXPECT_DOUBLE_EQ(intruder->speed_mps, speed);
    EXPECT_DOUBLE_EQ(intruder->alt_m, 100.0);
    const PairGeometry g = ComputePair(target, *intruder, params);
    EXPECT_NEAR(g.d_cpa_m, cpa, 1e-6) << i;
    EXPECT_NEAR(g.t_in_s, t_loss, 1e-6) << i;
    EXPECT_TRUE(g.conflict);
  }
}

TEST(CreConfTest, CpaBeyondRadiusReachesCpaAtTimeToLoss) {
  UavState target;
  target.track_deg = 40.0;
  target.speed_mps = 10.0;
  const std::optional<UavState> intruder = CreConf(target, 135.0, 300.0, 12.0, 240.0, 8.0);
  ASSERT_TRUE(intruder.has_value());
  const PairGeometry g = ComputePair(target, *intruder, SeparationParams{});
  EXPECT_NEAR(g.t_cpa_s, 12.0, 1e-9);
  EXPECT_NEAR(g.d_cpa_m, 300.0, 1e-6);
  EXPECT_FALSE(g.conflict);
}

TEST(CreConfTest, ZeroRelativeSpeedIsImpossible) {
  UavState target;
  target.track_deg = 10.0;
  target.speed_mps = 10.0;
  EXPECT_FALSE(CreConf(target, 0.0, 100.0, 15.0, 240.0, 10.0).has_value());
}

class GeneratedScenarioTest : public ::testing::TestWithParam<int> {};

TEST_P(GeneratedScenarioTest, IntendedPairsLoseSeparationAtTimeToLossAndNothingElseWithin8s) {
  const int n = GetParam();
  ScenarioParams params;
  params.target = n;
  SeparationParams lookahead8;
  lookahead8.lookahead_s = 8.0;
  SeparationParams far;
  far.lookahead_s = 1e6;
  for (uint64_t index = 0; index < 60; ++index) {
    const uint64_t seed = ScenarioSeed(SeedDomain::kTrain, 99, index);
    const Scenario s = GenerateScenario(params, seed);
    ASSERT_EQ(s.traffic.size(), n);
    ASSERT_EQ(static_cast<int>(s.intended.size()), n - 1);
    EXPECT_DOUBLE_EQ(s.traffic.origin.lat_deg, kScenarioRefLatDeg);
    EXPECT_DOUBLE_EQ(s.traffic.origin.lon_deg, kScenarioRefLonDeg);
    const UavState& ref = s.traffic.uavs[0];
    EXPECT_EQ(ref.east_m, 0.0);
    EXPECT_EQ(ref.north_m, 0.0);
    for (int i = 0; i < n; ++i) {
      const UavState& u = s.traffic.uavs[i];
      EXPECT_EQ(u.id, 'U' + std::to_string(i));
      EXPECT_GE(u.speed_mps, 5.0);
      EXPECT_LT(u.speed_mps, 15.0);
      EXPECT_DOUBLE_EQ(u.alt_m, kScenarioAltitudeM);
      EXPECT_EQ(u.vertical_speed_mps, 0.0);
      EXPECT_EQ(u.intended_track_deg, u.track_deg);
      EXPECT_TRUE(u.cooperative);
    }

    // No conflict of any pair within the 8 s look-ahead at t = 0: the intended ones start
    // at 15 s, and accidental ones were rejected.
    EXPECT_TRUE(DetectAllPairs(s.traffic, lookahead8).empty()) << s.name;

    for (int k = 0; k < n - 1; ++k) {
      const IntendedConflict& c = s.intended[k];
      EXPECT_EQ(c.intruder, k + 1);
      EXPECT_GE(c.target, 0);
      EXPECT_LT(c.target, c.intruder);
      EXPECT_GE(c.severity, 0.1);
      EXPECT_LT(c.severity, 1.0);
      EXPECT_NEAR(c.cpa_m, 240.0 * (1.0 - c.severity), 1e-9);
      EXPECT_EQ(c.t_loss_s, 15.0);
      // The angle is one of Algorithm 1's plus at most 10 deg.
      const double angle =
          AngleDiffDeg(s.traffic.uavs[c.intruder].track_deg, s.traffic.uavs[c.target].track_deg);
      EXPECT_NEAR(angle, WrapDeg180(c.conflict_angle_deg), 1e-6);
      double nearest = 360.0;
      for (double base : {0.0, 45.0, 90.0, 135.0, 180.0, -45.0, -135.0, -90.0}) {
        nearest = std::min(nearest, std::abs(AngleDiffDeg(angle, base)));
      }
      EXPECT_LE(nearest, 10.0 + 1e-9);
      const PairGeometry g = ComputePair(s.traffic.uavs[c.target], s.traffic.uavs[c.intruder], far);
      EXPECT_NEAR(g.d_cpa_m, c.cpa_m, 1e-6);
      EXPECT_NEAR(g.t_in_s, 15.0, 1e-6);
      EXPECT_GE(
          (s.traffic.uavs[c.target].velocity() - s.traffic.uavs[c.intruder].velocity()).norm(),
          0.5);
    }

    // Flown unmitigated: every intended pair first loses separation within one step of t_loss.
    Simulator sim(s.traffic);
    std::vector<double> first_los(n - 1, -1.0);
    while (!sim.Done()) {
      sim.Step();
      for (int k = 0; k < n - 1; ++k) {
        const IntendedConflict& c = s.intended[k];
        if (first_los[k] < 0.0 &&
            ComputePair(sim.traffic().uavs[c.target], sim.traffic().uavs[c.intruder], far).los) {
          first_los[k] = sim.time_s();
        }
      }
    }
    for (int k = 0; k < n - 1; ++k) {
      EXPECT_GE(first_los[k], 15.0 - 1e-9) << s.name << " pair " << k;
      EXPECT_LE(first_los[k], 15.0 + sim.options().step_s + 1e-9) << s.name << " pair " << k;
    }
    EXPECT_GE(sim.stats().los_events, 1);
  }
}

INSTANTIATE_TEST_SUITE_P(AgentCounts, GeneratedScenarioTest, ::testing::Range(2, 9));

TEST(GenerateScenarioTest, SameSeedSameScenario) {
  ScenarioParams params;
  params.target = 5;
  const Scenario a = GenerateScenario(params, 1234);
  const Scenario b = GenerateScenario(params, 1234);
  const Scenario c = GenerateScenario(params, 1235);
  ASSERT_EQ(a.traffic.size(), b.traffic.size());
  EXPECT_EQ(a.name, b.name);
  for (int i = 0; i < a.traffic.size(); ++i) {
    EXPECT_EQ(a.traffic.uavs[i].east_m, b.traffic.uavs[i].east_m);
    EXPECT_EQ(a.traffic.uavs[i].north_m, b.traffic.uavs[i].north_m);
    EXPECT_EQ(a.traffic.uavs[i].track_deg, b.traffic.uavs[i].track_deg);
    EXPECT_EQ(a.traffic.uavs[i].speed_mps, b.traffic.uavs[i].speed_mps);
  }
  for (size_t k = 0; k < a.intended.size(); ++k) {
    EXPECT_EQ(a.intended[k].target, b.intended[k].target);
    EXPECT_EQ(a.intended[k].severity, b.intended[k].severity);
  }
  EXPECT_NE(a.traffic.uavs[0].track_deg, c.traffic.uavs[0].track_deg);
}

TEST(GenerateScenarioTest, ChosenUavIsDrawnAmongAllCreated) {
  // With 8 UAVs, targets other than the reference and the last created must appear.
  ScenarioParams params;
  params.target = 8;
  std::set<int> targets;
  for (uint64_t seed = 0; seed < 50; ++seed) {
    for (const IntendedConflict& c : GenerateScenario(params, seed).intended) {
      targets.insert(c.target);
    }
  }
  EXPECT_EQ(targets.size(), 7u);
}

TEST(GenerateScenarioTest, LastUavsAreNonCooperative) {
  ScenarioParams params;
  params.target = 4;
  params.non_cooperative = 2;
  const Scenario s = GenerateScenario(params, 5);
  EXPECT_TRUE(s.traffic.uavs[0].cooperative);
  EXPECT_TRUE(s.traffic.uavs[1].cooperative);
  EXPECT_FALSE(s.traffic.uavs[2].cooperative);
  EXPECT_FALSE(s.traffic.uavs[3].cooperative);
}

TEST(GenerateScenarioTest, RejectsInvalidParameters) {
  ScenarioParams params;
  params.target = 1;
  EXPECT_THROW(GenerateScenario(params, 1), std::invalid_argument);
  params = {};
  params.spd_min_mps = 20.0;
  EXPECT_THROW(GenerateScenario(params, 1), std::invalid_argument);
  params = {};
  params.non_cooperative = 4;
  EXPECT_THROW(GenerateScenario(params, 1), std::invalid_argument);
  params = {};
  params.severity_max = 1.5;
  EXPECT_THROW(GenerateScenario(params, 1), std::invalid_argument);
}

}  // namespace
}  // namespace uavcr
