#include "io/eval_set.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/scenario.h"
#include "io/scenario_file.h"
#include "tests/support/temp_dir.h"

namespace uavcr::io {
namespace {

EvalSetSpec Generated(int agents, int episodes, int non_cooperative) {
  EvalSetSpec spec;
  spec.agents = agents;
  spec.episodes = episodes;
  spec.seed = 7;
  spec.non_cooperative = non_cooperative;
  return spec;
}

TEST(EvalSetTest, GeneratedSetIsCoresEvalScenarios) {
  auto set = MakeEvalSet(Generated(4, 5, 1));
  ASSERT_TRUE(set.ok()) << set.status();
  const std::vector<Scenario> expected = EvalScenarios(4, 5, 7, 1);
  ASSERT_EQ(set->scenarios.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(set->scenarios[i].name, expected[i].name);
    EXPECT_EQ(set->scenarios[i].seed, expected[i].seed);
    ASSERT_EQ(set->scenarios[i].traffic.size(), 4);
    EXPECT_EQ(set->scenarios[i].traffic.uavs[2].east_m, expected[i].traffic.uavs[2].east_m);
  }
  EXPECT_EQ(set->source, "generated");
  EXPECT_EQ(set->agents, 4);
  EXPECT_EQ(set->non_cooperative, 1);
  EXPECT_EQ(set->seed, 7u);
}

TEST(EvalSetTest, GeneratedSetNeedsAUavThatTakesAdvice) {
  EXPECT_TRUE(MakeEvalSet(Generated(4, 2, 3)).ok());
  for (int k : {4, 5, -1}) {
    const absl::Status s = MakeEvalSet(Generated(4, 2, k)).status();
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << k;
    EXPECT_EQ(s.message(), "--non-cooperative=" + std::to_string(k) +
                               " must be in [0, --agents=4): a scenario needs a UAV that takes "
                               "advice");
  }
  EXPECT_EQ(MakeEvalSet(Generated(1, 2, 0)).status().message(), "--agents=1 is below 2");
}

TEST(EvalSetTest, CountErrorsNameTheFlagThatSetIt) {
  EXPECT_EQ(MakeEvalSet(Generated(3, 0, 0)).status().message(), "--episodes=0 must be positive");
  EvalSetSpec spec = Generated(3, -2, 0);
  spec.episodes_flag = "count";
  EXPECT_EQ(MakeEvalSet(spec).status().message(), "--count=-2 must be positive");
}

class EvalSetFileTest : public ::testing::Test {
 protected:
  std::string Write(const std::vector<Scenario>& scenarios) {
    const std::string path = (dir_.path() / "set.json").string();
    EXPECT_TRUE(WriteScenarioFile(path, scenarios).ok());
    return path;
  }
  test_support::ScopedTempDir dir_{"uavcr-eval-set"};
};

TEST_F(EvalSetFileTest, FileSetIsCappedAndDescribedByItsLargestScenarios) {
  std::vector<Scenario> in = {EvalScenarios(3, 1, 5, 0)[0], EvalScenarios(5, 1, 5, 2)[0],
                              EvalScenarios(6, 1, 5, 0)[0]};
  in[1].name = "";
  EvalSetSpec spec = Generated(99, 2, 98);  // agents, seed and non-cooperative do not apply
  spec.scenarios_file = Write(in);
  auto set = MakeEvalSet(spec);
  ASSERT_TRUE(set.ok()) << set.status();
  ASSERT_EQ(set->scenarios.size(), 2u);  // --episodes caps the file's three
  EXPECT_EQ(set->scenarios[0].name, in[0].name);
  EXPECT_EQ(set->scenarios[1].name, "scenario 1");
  EXPECT_EQ(set->agents, 5);
  EXPECT_EQ(set->non_cooperative, 2);
  EXPECT_EQ(set->source, spec.scenarios_file);
}

TEST_F(EvalSetFileTest, FileScenarioWithoutACooperativeUavIsRefused) {
  std::vector<Scenario> in = {EvalScenarios(3, 1, 5, 0)[0], EvalScenarios(3, 1, 6, 0)[0]};
  in[1].name = "all-blind";
  for (UavState& u : in[1].traffic.uavs) u.cooperative = false;
  EvalSetSpec spec = Generated(3, 10, 0);
  spec.scenarios_file = Write(in);
  const absl::Status s = MakeEvalSet(spec).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), "--scenarios " + spec.scenarios_file +
                             ": scenario[1] \"all-blind\": 3 of its 3 UAVs are non-cooperative: "
                             "a scenario needs a UAV that takes advice");
}

TEST_F(EvalSetFileTest, EmptyAndMissingFilesAreRefused) {
  EvalSetSpec spec = Generated(3, 10, 0);
  spec.scenarios_file = Write({});
  EXPECT_EQ(MakeEvalSet(spec).status().message(),
            "--scenarios " + spec.scenarios_file + ": no scenarios");
  spec.scenarios_file = (dir_.path() / "missing.json").string();
  EXPECT_EQ(MakeEvalSet(spec).status().code(), absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace uavcr::io
