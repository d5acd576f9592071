// End to end with the real binaries: `uavcr-sim fly` through a spawned `uavcr-server` gives
// the figures of the in-process evaluations, `uavcr-train eval` for the model and
// `uavcr-baselines` for mvp, on the same seeds (one pipeline, three front doors), unshielded
// and with the verifying shield ("dgn+shield", "mvp+shield"), with the paper's three actions
// and with a model of seven, whose set the service's baselines then fly as eval's do. A
// comparison whose binary is not built is skipped.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/action_set.h"
#include "io/text_file.h"
#include "tests/support/json_lite.h"
#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"
#include "tests/support/test_models.h"

namespace uavcr::sim {
namespace {

namespace fs = std::filesystem;
using test_support::ChildProcess;
using test_support::Json;

const fs::path kBin = fs::path(UAVCR_BINARY_DIR) / "bin";

// Runs a binary to completion; true when it exits 0 (its stderr goes to the test log).
bool RunToExit(const std::vector<std::string>& argv) {
  auto child = ChildProcess::Spawn(argv);
  EXPECT_TRUE(child.ok()) << child.status();
  if (!child.ok()) return false;
  const std::optional<int> status = (*child)->Wait(absl::Seconds(300));
  const bool ok = status && WIFEXITED(*status) && WEXITSTATUS(*status) == 0;
  if (!ok) ADD_FAILURE() << argv[0] << " failed:\n" << (*child)->Stderr();
  return ok;
}

Json ReadJson(const fs::path& path) { return Json::Parse(*io::ReadTextFile(path.string())); }

// The figures both front doors print with 10 significant digits or more.
void ExpectSameFigures(const Json& fly, const Json& eval, const std::string& what) {
  for (const char* key :
       {"solved_rate", "los_per_episode", "los_steps_per_episode", "mean_abs_deviation_deg",
        "back_on_route_rate", "time_to_route_s", "extra_path_fraction",
        "final_abs_deviation_deg"}) {
    const double a = fly[key].AsNumber(), b = eval[key].AsNumber();
    EXPECT_NEAR(a, b, 1e-9 * std::max(1.0, std::abs(b))) << what << " " << key;
  }
  EXPECT_EQ(fly["nmac_episodes"].AsNumber(), eval["nmac_episodes"].AsNumber()) << what;
  EXPECT_EQ(fly["solved"].AsNumber(), eval["solved"].AsNumber()) << what;
  EXPECT_EQ(fly["total_actions"].AsNumber(), eval["total_actions"].AsNumber()) << what;
  EXPECT_EQ(fly["resumes"].AsNumber(), eval["resumes"].AsNumber()) << what;
  EXPECT_EQ(fly["advised_uavs"].AsNumber(), eval["advised_uavs"].AsNumber()) << what;
  EXPECT_EQ(fly["shield_overrides"].AsNumber(), eval["shield_overrides"].AsNumber()) << what;
  EXPECT_EQ(fly["unresolvable_components"].AsNumber(),
            eval["unresolvable_components"].AsNumber())
      << what;
}

class FlyEvalE2eTest : public ::testing::Test {
 protected:
  // The served model's action set.
  virtual const ActionSet& Actions() const { return ActionSet::Paper(); }

  void SetUp() override {
    if (!fs::exists(kBin / "uavcr-server") || !fs::exists(kBin / "uavcr-sim")) {
      GTEST_SKIP() << "uavcr-server / uavcr-sim not built in " << kBin;
    }
    ASSERT_TRUE(
        test_support::WriteRandomModel(dir_.path() / "models", "dgn", 1, 21, Actions()).ok());
    const fs::path ports = dir_.path() / "ports";
    auto server = ChildProcess::Spawn({(kBin / "uavcr-server").string(), "--model-dir",
                                       (dir_.path() / "models").string(), "--listen", "127.0.0.1:0",
                                       "--admin-listen", "", "--metrics-listen", "", "--port-file",
                                       ports.string()});
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = *std::move(server);
    ASSERT_TRUE(server_->WaitForLine(
        [](const std::string& l) { return l.find("event=model_activated") != std::string::npos; },
        absl::Seconds(60)))
        << server_->Stderr();
    const std::string text = io::ReadTextFile(ports.string()).value_or("");
    const size_t at = text.find("listen=");
    ASSERT_NE(at, std::string::npos) << text;
    target_ = text.substr(at + 7, text.find('\n', at) - at - 7);
  }

  Json Fly(const std::string& policy, const std::string& name,
           const std::vector<std::string>& extra = {}) {
    const fs::path out = dir_.path() / (name + ".json");
    std::vector<std::string> argv = {(kBin / "uavcr-sim").string(),
                                     "fly",
                                     "--target",
                                     target_,
                                     "--episodes",
                                     "30",
                                     "--json",
                                     out.string(),
                                     "--quiet"};
    // A scenario file brings its own UAVs: fly refuses --agents and --seed beside it.
    if (std::find(extra.begin(), extra.end(), "--scenarios") == extra.end()) {
      argv.insert(argv.end(), {"--agents", agents_, "--seed", "5"});
    }
    if (!policy.empty()) {
      argv.push_back("--policy");
      argv.push_back(policy);
    }
    argv.insert(argv.end(), extra.begin(), extra.end());
    EXPECT_TRUE(RunToExit(argv));
    return ReadJson(out);
  }

  test_support::ScopedTempDir dir_{"uavcr-simclient-e2e"};
  std::unique_ptr<ChildProcess> server_;
  std::string target_;
  std::string agents_ = "3";
};

TEST_F(FlyEvalE2eTest, FlyThroughTheServiceEqualsTrainEvalForTheModel) {
  if (!fs::exists(kBin / "uavcr-train")) GTEST_SKIP() << "uavcr-train not built";
  const Json fly = Fly("", "fly_dgn");
  EXPECT_EQ(fly["decided_by"]["dgn"].AsNumber(), fly["requests"].AsNumber());
  const fs::path out = dir_.path() / "eval.json";
  ASSERT_TRUE(RunToExit({(kBin / "uavcr-train").string(), "eval", "--model",
                         (dir_.path() / "models" / "dgn" / "1").string(), "--agents", "3",
                         "--episodes", "30", "--seed", "5", "--json", out.string()}));
  const Json eval = ReadJson(out);
  EXPECT_EQ(eval["episodes"].AsNumber(), fly["episodes"].AsNumber());
  ExpectSameFigures(fly, eval["policies"]["dgn"], "dgn");
  EXPECT_GT(fly["resumes"].AsNumber(), 0);  // resumption ran on both sides: not vacuous
}

// The shield in the service and in the in-process evaluation is one implementation: fly with
// "NAME+shield" equals eval's "NAME+shield" keys, and the plain names stay unshielded.
TEST_F(FlyEvalE2eTest, ShieldedFlightsThroughTheServiceEqualTrainEval) {
  if (!fs::exists(kBin / "uavcr-train")) GTEST_SKIP() << "uavcr-train not built";
  const fs::path out = dir_.path() / "eval_shield.json";
  ASSERT_TRUE(RunToExit({(kBin / "uavcr-train").string(), "eval", "--model",
                         (dir_.path() / "models" / "dgn" / "1").string(), "--agents", "3",
                         "--episodes", "30", "--seed", "5", "--json", out.string()}));
  const Json eval = ReadJson(out);
  double overrides = 0;
  for (const char* policy : {"dgn+shield", "mvp+shield"}) {
    const Json fly = Fly(policy, std::string("fly_") + policy);
    EXPECT_EQ(fly["decided_by"][policy].AsNumber(), fly["requests"].AsNumber()) << policy;
    ExpectSameFigures(fly, eval["policies"][policy], policy);
    overrides += fly["shield_overrides"].AsNumber();
  }
  EXPECT_GT(overrides, 0);  // the shield acted: the comparison is not vacuous
  const Json plain = Fly("mvp", "fly_mvp_plain");
  EXPECT_EQ(plain["shield_overrides"].AsNumber(), 0);
  ExpectSameFigures(plain, eval["policies"]["mvp"], "mvp unshielded");
}

// --episode-length sets the simulated time of both front doors alike, and is recorded: the
// same longer episodes, whose figures are not those of the paper's 60 s.
TEST_F(FlyEvalE2eTest, LongerEpisodesAreTheSameEpisodesOnBothFrontDoors) {
  if (!fs::exists(kBin / "uavcr-train")) GTEST_SKIP() << "uavcr-train not built";
  const std::string model = (dir_.path() / "models" / "dgn" / "1").string();
  const auto eval = [&](const std::string& seconds) {
    const fs::path out = dir_.path() / ("eval_" + seconds + ".json");
    EXPECT_TRUE(RunToExit({(kBin / "uavcr-train").string(), "eval", "--model", model, "--agents",
                           "3", "--episodes", "30", "--seed", "5", "--episode-length", seconds,
                           "--json", out.string()}));
    return ReadJson(out);
  };
  const Json long_eval = eval("120");
  const Json paper_eval = eval("60");
  const Json fly = Fly("mvp", "fly_mvp_120", {"--episode-length", "2m"});
  EXPECT_EQ(long_eval["episode_length_s"].AsNumber(), 120);
  EXPECT_EQ(paper_eval["episode_length_s"].AsNumber(), 60);
  EXPECT_EQ(fly["episode_length_s"].AsNumber(), 120);
  ExpectSameFigures(fly, long_eval["policies"]["mvp"], "mvp over 120 s");
  // Where the UAVs are at the end differs: the flag reached the simulator.
  EXPECT_NE(long_eval["policies"]["mvp"]["final_abs_deviation_deg"].AsNumber(),
            paper_eval["policies"]["mvp"]["final_abs_deviation_deg"].AsNumber());
}

// A scenario file written by `uavcr-sim scenarios` is one scenario set for both front doors:
// 4 UAVs with one non-cooperative, a set neither the flags above nor eval's defaults make.
TEST_F(FlyEvalE2eTest, FlyAndTrainEvalFlyTheSameScenarioFile) {
  if (!fs::exists(kBin / "uavcr-train")) GTEST_SKIP() << "uavcr-train not built";
  const fs::path file = dir_.path() / "set.json";
  ASSERT_TRUE(RunToExit({(kBin / "uavcr-sim").string(), "scenarios", "--agents", "4", "--count",
                         "12", "--seed", "9", "--non-cooperative", "1", "--out", file.string()}));
  const Json fly = Fly("", "fly_file", {"--scenarios", file.string()});
  const fs::path out = dir_.path() / "eval_file.json";
  ASSERT_TRUE(RunToExit({(kBin / "uavcr-train").string(), "eval", "--model",
                         (dir_.path() / "models" / "dgn" / "1").string(), "--scenarios",
                         file.string(), "--json", out.string()}));
  const Json eval = ReadJson(out);
  EXPECT_EQ(fly["episodes"].AsNumber(), 12);
  EXPECT_EQ(eval["episodes"].AsNumber(), 12);
  EXPECT_EQ(eval["agents"].AsNumber(), 4);
  EXPECT_EQ(eval["non_cooperative"].AsNumber(), 1);
  EXPECT_EQ(fly["non_cooperative"].AsNumber(), 1);
  EXPECT_EQ(fly["agents"].AsNumber(), 4);
  EXPECT_EQ(eval["scenarios"].AsString(), file.string());
  EXPECT_EQ(fly["scenarios"].AsString(), file.string());
  ExpectSameFigures(fly, eval["policies"]["dgn"], "dgn on the file");
}

TEST_F(FlyEvalE2eTest, FlyThroughTheServiceEqualsTheBaselineEvaluationForMvp) {
  if (!fs::exists(kBin / "uavcr-baselines")) GTEST_SKIP() << "uavcr-baselines not built";
  // uavcr-baselines flies the policies alone, without resumption.
  const Json fly = Fly("mvp", "fly_mvp", {"--resume", "off"});
  EXPECT_EQ(fly["decided_by"]["mvp"].AsNumber(), fly["requests"].AsNumber());
  EXPECT_EQ(fly["resumes"].AsNumber(), 0);
  const fs::path out = dir_.path() / "baselines.json";
  ASSERT_TRUE(RunToExit({(kBin / "uavcr-baselines").string(), "--agents", "3", "--episodes", "30",
                         "--seed", "5", "--policies", "mvp", "--json", out.string()}));
  ExpectSameFigures(fly, ReadJson(out)["policies"]["mvp"], "mvp");
  const Json shielded = Fly("mvp+shield", "fly_mvp_shield", {"--resume", "off"});
  const fs::path out2 = dir_.path() / "baselines_shield.json";
  ASSERT_TRUE(RunToExit({(kBin / "uavcr-baselines").string(), "--agents", "3", "--episodes", "30",
                         "--seed", "5", "--policies", "mvp+shield", "--json", out2.string()}));
  ExpectSameFigures(shielded, ReadJson(out2)["policies"]["mvp+shield"], "mvp+shield");
}

class FlyEvalSevenActionsE2eTest : public FlyEvalE2eTest {
 protected:
  const ActionSet& Actions() const override { return *ActionSet::Builtin("turns15_45_speed"); }
};

// With a seven-action model served, "mvp", "mvp+shield" and "mvp_continuous+shield" through
// the service are eval's policies of those names (which fly the model's set), on 4 UAVs of
// which one is non-cooperative, where the shield has the most to do.
TEST_F(FlyEvalSevenActionsE2eTest, BaselinesThroughTheServiceFlyTheModelsActionSet) {
  if (!fs::exists(kBin / "uavcr-train")) GTEST_SKIP() << "uavcr-train not built";
  agents_ = "4";
  const fs::path out = dir_.path() / "eval_seven.json";
  ASSERT_TRUE(RunToExit({(kBin / "uavcr-train").string(), "eval", "--model",
                         (dir_.path() / "models" / "dgn" / "1").string(), "--agents", "4",
                         "--non-cooperative", "1", "--episodes", "30", "--seed", "5", "--json",
                         out.string()}));
  const Json eval = ReadJson(out);
  double overrides = 0, speed_actions = 0;
  for (const char* policy : {"mvp", "mvp+shield", "mvp_continuous+shield"}) {
    const Json fly = Fly(policy, std::string("fly_seven_") + policy, {"--non-cooperative", "1"});
    EXPECT_EQ(fly["decided_by"][policy].AsNumber(), fly["requests"].AsNumber()) << policy;
    ExpectSameFigures(fly, eval["policies"][policy], policy);
    // Every action of the set is counted, also those no advisory used.
    const auto& frequencies = eval["policies"][policy]["action_frequency"].AsObject();
    EXPECT_EQ(frequencies.size(), 7u) << policy;
    EXPECT_EQ(fly["action_frequency"].AsObject().size(), frequencies.size()) << policy;
    for (const auto& [name, share] : frequencies) {
      EXPECT_EQ(fly["action_frequency"][name].AsNumber(), share.AsNumber()) << policy << name;
    }
    overrides += fly["shield_overrides"].AsNumber();
    speed_actions +=
        fly["action_frequency"]["FASTER"].AsNumber() + fly["action_frequency"]["SLOWER"].AsNumber();
  }
  EXPECT_GT(overrides, 0);      // the shield acted
  EXPECT_GT(speed_actions, 0);  // and the set's speed steps were flown: not the paper's three
}

}  // namespace
}  // namespace uavcr::sim
