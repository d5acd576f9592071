// Per-episode draws of a stage (trainer/episode_mix.h): properties over many episodes.
#include "trainer/episode_mix.h"

#include <set>
#include <string>

#include "core/city_patch.h"
#include "gtest/gtest.h"

namespace uavcr::trainer {
namespace {

Stage Parse(const std::string& text) {
  auto stages = ParseCurriculum(text);
  EXPECT_TRUE(stages.ok()) << stages.status();
  return stages->at(0);
}

TEST(EpisodeMix, AStageThatDoesNotMixFliesAlgorithmOneAsBefore) {
  const Stage stage = Parse("4:100:1");
  for (uint64_t i = 0; i < 20; ++i) {
    ScenarioParams sp;
    sp.target = 4;
    sp.non_cooperative = 1;
    const Scenario expected = GenerateScenario(sp, ScenarioSeed(SeedDomain::kTrain, 5, i));
    const Scenario s = StageScenario(stage, SeedDomain::kTrain, 5, i);
    EXPECT_EQ(s.name, expected.name);
    ASSERT_EQ(s.traffic.size(), 4);
    for (int u = 0; u < 4; ++u) {
      EXPECT_EQ(s.traffic.uavs[u].east_m, expected.traffic.uavs[u].east_m);
      EXPECT_EQ(s.traffic.uavs[u].cooperative, expected.traffic.uavs[u].cooperative);
    }
  }
}

TEST(EpisodeMix, UavCountsCoverTheRangeAndNothingElse) {
  const Stage stage = Parse("2-10:1000");
  std::set<int> counts;
  for (uint64_t i = 0; i < 400; ++i) {
    const Scenario s = StageScenario(stage, SeedDomain::kTrain, 1, i);
    EXPECT_GE(s.traffic.size(), 2);
    EXPECT_LE(s.traffic.size(), 10);
    EXPECT_EQ(s.traffic.non_cooperative(), 0);
    EXPECT_FALSE(IsCityPatch(s));
    counts.insert(s.traffic.size());
  }
  EXPECT_EQ(counts.size(), 9u);
}

TEST(EpisodeMix, TheNonCooperativeShareConverges) {
  const Stage stage = Parse("2-10:1000:nc-share=0.3");
  int uavs = 0;
  int non_cooperative = 0;
  for (uint64_t i = 0; i < 2000; ++i) {
    const Scenario s = StageScenario(stage, SeedDomain::kTrain, 2, i);
    const int n = s.traffic.size();
    const int k = s.traffic.non_cooperative();
    // Rounded down or up: floor(0.3 n) or one more, and a UAV that takes advice is left.
    EXPECT_GE(k, static_cast<int>(0.3 * n)) << n;
    EXPECT_LE(k, static_cast<int>(0.3 * n) + 1) << n;
    EXPECT_LT(k, n);
    // The last ones are those that take no advice.
    for (int u = 0; u < n; ++u) EXPECT_EQ(s.traffic.uavs[u].cooperative, u < n - k);
    uavs += n;
    non_cooperative += k;
  }
  EXPECT_NEAR(static_cast<double>(non_cooperative) / uavs, 0.3, 0.01);
}

TEST(EpisodeMix, TheCityShareConvergesAndPatchesFollowTheStage) {
  const Stage stage = Parse("3-6:1000:1:city=0.4");
  int patches = 0;
  const int episodes = 1000;
  for (uint64_t i = 0; i < episodes; ++i) {
    const Scenario s = StageScenario(stage, SeedDomain::kTrain, 3, i);
    patches += IsCityPatch(s) ? 1 : 0;
    EXPECT_GE(s.traffic.size(), 3);
    EXPECT_LE(s.traffic.size(), 6);
    EXPECT_EQ(s.traffic.non_cooperative(), 1);
    EXPECT_EQ(s.intended.empty(), IsCityPatch(s)) << s.name;
  }
  EXPECT_NEAR(static_cast<double>(patches) / episodes, 0.4, 0.05);
}

TEST(EpisodeMix, SameSeedSameEpisodesOtherSeedOthers) {
  const Stage stage = Parse("2-10:100:nc-share=0.3:city=0.5");
  for (uint64_t i = 0; i < 50; ++i) {
    const Scenario a = StageScenario(stage, SeedDomain::kTrain, 9, i);
    const Scenario b = StageScenario(stage, SeedDomain::kTrain, 9, i);
    const Scenario c = StageScenario(stage, SeedDomain::kTrain, 10, i);
    EXPECT_EQ(a.name, b.name);
    ASSERT_EQ(a.traffic.size(), b.traffic.size());
    for (int u = 0; u < a.traffic.size(); ++u) {
      EXPECT_EQ(a.traffic.uavs[u].east_m, b.traffic.uavs[u].east_m);
      EXPECT_EQ(a.traffic.uavs[u].cooperative, b.traffic.uavs[u].cooperative);
    }
    EXPECT_NE(a.seed, c.seed);
  }
}

// Rank r of n flies episodes g + r of each round of n (trainer/train.h): every episode index
// of a run goes to one rank, so ranks fly different scenarios.
TEST(EpisodeMix, RanksDrawDisjointEpisodes) {
  const Stage stage = Parse("2-10:100:nc-share=0.3:city=0.5");
  const int ranks = 3;
  std::set<uint64_t> seeds;
  std::set<std::string> names;
  int drawn = 0;
  for (int round = 0; round < 40; ++round) {
    for (int r = 0; r < ranks; ++r) {
      const uint64_t index = static_cast<uint64_t>(round * ranks + r);
      const Scenario s = StageScenario(stage, SeedDomain::kTrain, 1, index);
      seeds.insert(s.seed);
      names.insert(s.name);
      ++drawn;
    }
  }
  EXPECT_EQ(static_cast<int>(seeds.size()), drawn);
  EXPECT_EQ(static_cast<int>(names.size()), drawn);
}

TEST(EpisodeMix, ValidationEpisodesAreNeverTrainingOrEvaluationEpisodes) {
  const Stage stage = Parse("2-10:100:nc-share=0.3:city=0.5");
  std::set<uint64_t> seen;
  const std::vector<Scenario> validate = StageScenarios(stage, SeedDomain::kValidate, 1, 300);
  ASSERT_EQ(validate.size(), 300u);
  for (const Scenario& s : validate) {
    EXPECT_EQ(SeedDomainOf(s.seed), SeedDomain::kValidate);
    seen.insert(s.seed);
  }
  for (SeedDomain d : {SeedDomain::kTrain, SeedDomain::kEval}) {
    for (const Scenario& s : StageScenarios(stage, d, 1, 300)) {
      EXPECT_EQ(SeedDomainOf(s.seed), d);
      seen.insert(s.seed);
    }
  }
  EXPECT_EQ(seen.size(), 900u);
}

}  // namespace
}  // namespace uavcr::trainer
