#include "core/random.h"

#include <gtest/gtest.h>

#include <array>
#include <stdexcept>

#include "core/city.h"
#include "core/dgn_eigen.h"
#include "core/scenario.h"

namespace uavcr {
namespace {

TEST(RandomTest, SplitMix64IsTheReferenceGenerator) {
  // splitmix64.c (Vigna) from state 0.
  uint64_t state = 0;
  EXPECT_EQ(SplitMix64(&state), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(SplitMix64(&state), 0x6e789e6aa1b965f4ULL);
  EXPECT_EQ(SplitMix64(&state), 0x06c45d188009454fULL);
  EXPECT_EQ(state, 3 * 0x9e3779b97f4a7c15ULL);
  EXPECT_EQ(SplitMix64Hash(0), 0xe220a8397b1dcdafULL);
}

TEST(RandomTest, UnitMappingsUseTheTopBits) {
  EXPECT_EQ(UnitDouble(0), 0.0);
  EXPECT_EQ(UnitDouble(~0ULL), 1.0 - 0x1.0p-53);
  EXPECT_EQ(UnitDouble(1ULL << 63), 0.5);
  EXPECT_EQ(UnitFloat(0), 0.0f);
  EXPECT_EQ(UnitFloat(~0ULL), 1.0f - 0x1.0p-24f);
  EXPECT_EQ(UnitFloat(1ULL << 63), 0.5f);
}

TEST(RandomTest, UniformHelpersAreInRangeAndUnbiased) {
  std::mt19937_64 rng(42);
  std::array<int, 7> counts{};
  for (int i = 0; i < 70000; ++i) {
    const double x = UniformReal(rng, -10.0, 10.0);
    ASSERT_GE(x, -10.0);
    ASSERT_LT(x, 10.0);
    const int k = UniformIndex(rng, 7);
    ASSERT_GE(k, 0);
    ASSERT_LT(k, 7);
    ++counts[k];
  }
  for (int c : counts) EXPECT_NEAR(c, 10000, 500);
  EXPECT_THROW(UniformIndex(rng, 0), std::invalid_argument);

  // Same generator state, same numbers.
  std::mt19937_64 a(7), b(7);
  for (int i = 0; i < 100; ++i) ASSERT_EQ(UniformReal(a, 0.0, 1.0), UniformReal(b, 0.0, 1.0));
}

// The values below were drawn by the generators as they stood before core/random.h took them
// over (scenario.cc, city.cc, dgn_eigen.cc each had their own copy): the same seeds still give
// the same scenarios, traffic and weights, so held-out figures do not move.
TEST(RandomTest, UniformDrawsKeepTheirValues) {
  std::mt19937_64 rng(7);
  EXPECT_EQ(UniformReal(rng, -3.0, 5.0), 0x1.847d94c7ad9b6p+1);
  EXPECT_EQ(UniformReal(rng, 0.0, 1.0), 0x1.e60acea8f4698p-1);
  EXPECT_EQ(UniformIndex(rng, 3), 0);
  EXPECT_EQ(UniformIndex(rng, 1000), 46);
}

TEST(RandomTest, ScenarioSeedsKeepTheirValues) {
  EXPECT_EQ(ScenarioSeed(SeedDomain::kEval, 1, 0), 0xde41ab087439611eULL);
  EXPECT_EQ(ScenarioSeed(SeedDomain::kTrain, 1, 5), 0x31441d254bd86cd7ULL);
  EXPECT_EQ(ScenarioSeed(SeedDomain::kEval, 2026, 999), 0xf71b76ec7cb95172ULL);
}

TEST(RandomTest, GeneratedScenarioKeepsItsValues) {
  const Scenario s = GenerateScenario(ScenarioParams{.target = 4}, 12345);
  ASSERT_EQ(s.traffic.size(), 4);
  const std::array<std::array<double, 4>, 4> expected = {{
      {0x0p+0, 0x0p+0, 0x1.21848e7a4c8bep+7, 0x1.127106e2daaa8p+3},
      {0x1.3d31b933e1d3fp+6, -0x1.3b38253e7fad3p+8, 0x1.93d07f6252031p+6, 0x1.525818bdca4e5p+2},
      {0x1.6458d6e062482p+8, -0x1.9a004f74d3aa7p+7, 0x1.442550f76c8dfp+8, 0x1.4856c9b610d22p+2},
      {0x1.377752e65f17cp+8, 0x1.3b10e9b65af76p+8, 0x1.79d301dc4eb8bp+7, 0x1.db6b6e1374f54p+3},
  }};
  for (int i = 0; i < 4; ++i) {
    const UavState& u = s.traffic.uavs[i];
    EXPECT_EQ(u.east_m, expected[i][0]) << i;
    EXPECT_EQ(u.north_m, expected[i][1]) << i;
    EXPECT_EQ(u.track_deg, expected[i][2]) << i;
    EXPECT_EQ(u.speed_mps, expected[i][3]) << i;
  }
}

TEST(RandomTest, CityTrafficKeepsItsValues) {
  CityParams params;
  params.uavs = 3;
  const Traffic t = GenerateCityTraffic(params, 42);
  ASSERT_EQ(t.size(), 3);
  const std::array<std::array<double, 5>, 3> expected = {{
      {0x1.3ef1c542777e6p+12, 0x1.5b941791b40d4p+11, 0x1.0ec5b3a2ac34ep+8, 0x1.9736ea9ed943p+2,
       0x1.c8c8d8656862cp+6},
      {-0x1.fb6a23e67fda8p+12, 0x1.74d9fd400cd7p+10, 0x1.0c7aa927d064bp+7, 0x1.ef47886774d0fp+2,
       0x1.4daa3e323d51p+6},
      {-0x1.30c2c1b1c6571p+13, 0x1.da1c9d949828p+8, 0x1.ed65341d13e61p+7, 0x1.6bf2bd999ead2p+3,
       0x1.b65f378d1528ap+6},
  }};
  for (int i = 0; i < 3; ++i) {
    const UavState& u = t.uavs[i];
    EXPECT_EQ(u.east_m, expected[i][0]) << i;
    EXPECT_EQ(u.north_m, expected[i][1]) << i;
    EXPECT_EQ(u.track_deg, expected[i][2]) << i;
    EXPECT_EQ(u.speed_mps, expected[i][3]) << i;
    EXPECT_EQ(u.alt_m, expected[i][4]) << i;
  }
}

TEST(RandomTest, RandomDgnWeightsKeepTheirValues) {
  DgnConfig c;
  c.obs_dim = 2;
  c.encoder_hidden_dim = 0;
  c.hidden_dim = 2;
  c.heads = 1;
  c.head_dim = 2;
  c.relation_layers = 0;
  const NamedTensors t = RandomDgnTensors(c, 99);
  const auto values = [&t](const char* name) {
    const FeatureMatrix& m = t.at(name);
    return std::vector<float>(m.data(), m.data() + m.size());
  };
  EXPECT_EQ(values("encoder_0.weight"), (std::vector<float>{-0x1.59573ep-2f, -0x1.531db2p-1f,
                                                            0x1.e4c8aap-2f, -0x1.1ff398p-1f}));
  EXPECT_EQ(values("encoder_0.bias"), (std::vector<float>{-0x1.ddce44p-2f, -0x1.803f2cp-2f}));
  EXPECT_EQ(values("q_head.bias"),
            (std::vector<float>{-0x1.6303d6p-2f, -0x1.4033b4p-4f, -0x1.1d2ap-1f}));
}

}  // namespace
}  // namespace uavcr
