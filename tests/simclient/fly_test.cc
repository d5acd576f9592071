// `fly` through an in-process uavcr-server gives exactly the figures of the in-process
// episode loop (one pipeline, three front doors): for mvp and for a DGN model version.
#include "simclient/fly.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/mvp.h"
#include "core/resume.h"
#include "core/shield.h"
#include "io/text_file.h"
#include "model/model_store.h"
#include "simclient/commands.h"
#include "tests/support/json_lite.h"
#include "tests/support/server_harness.h"
#include "tests/support/temp_dir.h"
#include "tests/support/test_models.h"

namespace uavcr::sim {
namespace {

using test_support::Json;
using test_support::TestServer;

std::vector<Traffic> Initial(const std::vector<Scenario>& scenarios) {
  std::vector<Traffic> out;
  for (const Scenario& s : scenarios) out.push_back(s.traffic);
  return out;
}

FlyRun FlyLocal(const std::vector<Traffic>& initial, const Policy& policy, const SimOptions& sim) {
  EpisodeLoopOptions loop;
  loop.sim = sim;
  auto run = FlyEpisodes(
      initial, [&policy](const ConflictGraph& g, const Traffic& t) { return policy.Decide(g, t); },
      loop);
  EXPECT_TRUE(run.ok());
  return *run;
}

FlyRun FlyRemote(RemoteDecider* remote, const std::vector<Traffic>& initial,
                 const SimOptions& sim) {
  EpisodeLoopOptions loop;
  loop.sim = sim;
  auto run =
      FlyEpisodes(initial, remote->AsDecideFn(), loop, [remote] { return remote->status(); });
  EXPECT_TRUE(run.ok()) << run.status();
  return run.ok() ? *run : FlyRun{};
}

void ExpectSameEpisodes(const FlyRun& remote, const FlyRun& local) {
  ASSERT_EQ(remote.episodes.size(), local.episodes.size());
  for (size_t i = 0; i < local.episodes.size(); ++i) {
    const EpisodeStats& a = remote.episodes[i].stats;
    const EpisodeStats& b = local.episodes[i].stats;
    EXPECT_EQ(a.los_events, b.los_events) << "episode " << i;
    EXPECT_EQ(a.los_steps, b.los_steps) << "episode " << i;
    EXPECT_EQ(a.nmac_events, b.nmac_events) << "episode " << i;
    EXPECT_EQ(a.action_counts, b.action_counts) << "episode " << i;
    EXPECT_EQ(a.decisions, b.decisions) << "episode " << i;
    EXPECT_EQ(a.deviation_samples, b.deviation_samples) << "episode " << i;
    // A continuous policy's target track crosses WGS84 twice (about 1e-13 degrees each way):
    // the same standard as the printed figures, ten significant digits.
    EXPECT_NEAR(a.deviation_sum_deg, b.deviation_sum_deg, 1e-9 * std::abs(b.deviation_sum_deg))
        << "episode " << i;
    EXPECT_NEAR(a.min_separation_m, b.min_separation_m, 1e-6) << "episode " << i;
    EXPECT_EQ(a.shield_overrides, b.shield_overrides) << "episode " << i;
    EXPECT_EQ(a.unresolvable_components, b.unresolvable_components) << "episode " << i;
    EXPECT_EQ(a.resumes, b.resumes) << "episode " << i;
    EXPECT_EQ(a.advised_uavs, b.advised_uavs) << "episode " << i;
    EXPECT_EQ(a.back_on_route_uavs, b.back_on_route_uavs) << "episode " << i;
    // Ten significant digits, as above.
    const auto near = [](double x, double y) {
      return std::abs(x - y) <= 1e-9 * std::max(1.0, std::abs(y));
    };
    EXPECT_PRED2(near, a.time_to_route_sum_s, b.time_to_route_sum_s) << "episode " << i;
    EXPECT_PRED2(near, a.advised_flown_m, b.advised_flown_m) << "episode " << i;
    EXPECT_PRED2(near, a.advised_progress_m, b.advised_progress_m) << "episode " << i;
    EXPECT_PRED2(near, a.final_deviation_sum_deg, b.final_deviation_sum_deg) << "episode " << i;
  }
  EXPECT_EQ(remote.summary.resumes, local.summary.resumes);
  EXPECT_EQ(remote.summary.solved, local.summary.solved);
  EXPECT_EQ(remote.summary.los_per_episode, local.summary.los_per_episode);
  EXPECT_EQ(remote.summary.los_steps_per_episode, local.summary.los_steps_per_episode);
  EXPECT_EQ(remote.summary.nmac_episodes, local.summary.nmac_episodes);
  EXPECT_NEAR(remote.summary.mean_abs_deviation_deg, local.summary.mean_abs_deviation_deg,
              1e-9 * std::abs(local.summary.mean_abs_deviation_deg));
  EXPECT_EQ(remote.new_conflicts, local.new_conflicts);
}

class FlyTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new test_support::ScopedTempDir("uavcr-simclient-models");
    ASSERT_TRUE(test_support::WriteRandomModel(root_->path(), "dgn", 1, 17).ok());
    auto server = TestServer::Start(test_support::TestServerConfig(root_->path().string()));
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = server->release();
    ASSERT_TRUE(server_->WaitServing());
    ASSERT_TRUE(server_->WaitActive("dgn", 1));
  }
  static void TearDownTestSuite() {
    delete server_;
    delete root_;
  }
  static test_support::ScopedTempDir* root_;
  static TestServer* server_;
};
test_support::ScopedTempDir* FlyTest::root_ = nullptr;
TestServer* FlyTest::server_ = nullptr;

TEST_F(FlyTest, MvpThroughTheServiceGivesTheInProcessFigures) {
  for (int non_coop : {0, 1}) {
    const std::vector<Traffic> initial = Initial(EvalScenarios(4, 25, 7, non_coop));
    RemoteDecider remote(server_->channel(), RemoteOptions{"mvp", 30.0, false});
    auto separation = remote.ProbeSeparation(initial.front());
    ASSERT_TRUE(separation.ok()) << separation.status();
    SimOptions sim;
    sim.separation = *separation;
    const FlyRun through = FlyRemote(&remote, initial, sim);
    ASSERT_TRUE(remote.status().ok()) << remote.status();
    EXPECT_EQ(remote.graph_mismatches(), 0);
    EXPECT_EQ(remote.policies().at("mvp"), remote.requests());

    const FlyRun local = FlyLocal(initial, ResumePolicy(std::make_shared<MvpPolicy>()), sim);
    ExpectSameEpisodes(through, local);
    EXPECT_GT(through.summary.resumes, 0);

    // Not vacuous: advisories were given, and they changed the outcome.
    EXPECT_GT(through.summary.total_actions, 0);
    const FlyRun none = FlyLocal(initial, NonePolicy(), sim);
    EXPECT_LT(through.summary.los_per_episode, none.summary.los_per_episode);
  }
}

TEST_F(FlyTest, DgnModelThroughTheServiceGivesTheInProcessFigures) {
  auto loaded = model::LoadModel(root_->path() / "dgn" / "1");
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  const std::vector<Traffic> initial = Initial(EvalScenarios(3, 20, 5, 0));
  RemoteDecider remote(server_->channel(), RemoteOptions{"", 30.0, false});
  auto separation = remote.ProbeSeparation(initial.front());
  ASSERT_TRUE(separation.ok());
  EXPECT_EQ(separation->radius_m, loaded->separation.radius_m);
  EXPECT_EQ(separation->half_height_m, loaded->separation.half_height_m);
  EXPECT_EQ(separation->lookahead_s, loaded->separation.lookahead_s);
  SimOptions sim;
  sim.separation = loaded->separation;
  const FlyRun through = FlyRemote(&remote, initial, sim);
  ASSERT_TRUE(remote.status().ok()) << remote.status();
  EXPECT_EQ(remote.policies().at("dgn"), remote.requests());
  EXPECT_EQ(remote.versions().at(1), remote.requests());
  const FlyRun local = FlyLocal(initial, ResumePolicy(loaded->policy), sim);
  ExpectSameEpisodes(through, local);
  EXPECT_GT(through.summary.total_actions, 0);
}

TEST_F(FlyTest, ResumeOffThroughTheServiceGivesThePlainPolicysFigures) {
  const std::vector<Traffic> initial = Initial(EvalScenarios(4, 20, 9, 0));
  RemoteOptions options{"mvp", 30.0, false};
  options.resume = v1::RESUME_MODE_OFF;
  RemoteDecider remote(server_->channel(), options);
  SimOptions sim;
  sim.separation = *remote.ProbeSeparation(initial.front());
  const FlyRun through = FlyRemote(&remote, initial, sim);
  ASSERT_TRUE(remote.status().ok()) << remote.status();
  const FlyRun local = FlyLocal(initial, MvpPolicy(), sim);
  ExpectSameEpisodes(through, local);
  EXPECT_EQ(through.summary.resumes, 0);
  EXPECT_GT(through.summary.advised_uavs, 0);
}

TEST_F(FlyTest, ShieldedPoliciesThroughTheServiceGiveTheInProcessFigures) {
  auto loaded = model::LoadModel(root_->path() / "dgn" / "1");
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  const std::vector<Traffic> initial = Initial(EvalScenarios(4, 20, 8, 0));
  int64_t overrides = 0;
  for (const char* name : {"", "mvp", "mvp_continuous"}) {
    RemoteDecider remote(server_->channel(), RemoteOptions{name, 30.0, false, v1::SHIELD_MODE_ON});
    auto separation = remote.ProbeSeparation(initial.front());
    ASSERT_TRUE(separation.ok()) << separation.status();
    SimOptions sim;
    sim.separation = *separation;
    const FlyRun through = FlyRemote(&remote, initial, sim);
    ASSERT_TRUE(remote.status().ok()) << remote.status();
    const std::string inner = *name ? name : "dgn";
    EXPECT_EQ(remote.policies().at(inner + "+shield"), remote.requests()) << inner;
    const std::shared_ptr<const Policy> base =
        *name ? std::shared_ptr<const Policy>(PolicyRegistry::Baselines().Make(name, *separation))
              : loaded->policy;
    const FlyRun local = FlyLocal(initial, ResumePolicy(MakeShielded(base)), sim);
    SCOPED_TRACE(inner + "+shield");
    ExpectSameEpisodes(through, local);
    overrides += through.summary.shield_overrides;
  }
  // Not vacuous: the shield changed advisories somewhere.
  EXPECT_GT(overrides, 0);
}

TEST_F(FlyTest, CommandWritesFiguresJsonAndOnePicturePerEpisode) {
  test_support::ScopedTempDir dir("uavcr-simclient");
  const std::string json_path = (dir.path() / "fly.json").string();
  const std::string svg_dir = (dir.path() / "svg").string();
  const std::string target = server_->server().address();
  const char* argv[] = {"fly",        "--target", target.c_str(),    "--agents", "3",
                        "--episodes", "6",        "--seed",          "4",        "--policy",
                        "mvp",        "--json",   json_path.c_str(), "--svg",    svg_dir.c_str(),
                        "--quiet"};
  std::ostringstream out, err;
  ASSERT_EQ(FlyCommand(static_cast<int>(std::size(argv)), argv, out, err), 0) << err.str();
  EXPECT_NE(out.str().find("service:mvp"), std::string::npos) << out.str();

  auto text = io::ReadTextFile(json_path);
  ASSERT_TRUE(text.ok());
  const Json j = Json::Parse(*text);
  EXPECT_EQ(j["agents"].AsNumber(), 3);
  EXPECT_EQ(j["episodes"].AsNumber(), 6);
  EXPECT_EQ(j["seed"].AsNumber(), 4);

  const FlyRun local = FlyLocal(Initial(EvalScenarios(3, 6, 4, 0)),
                                ResumePolicy(std::make_shared<MvpPolicy>()), SimOptions{});
  EXPECT_EQ(j["solved_rate"].AsNumber(), local.summary.solved_rate);
  EXPECT_EQ(j["los_per_episode"].AsNumber(), local.summary.los_per_episode);
  EXPECT_EQ(j["los_steps_per_episode"].AsNumber(), local.summary.los_steps_per_episode);
  EXPECT_EQ(j["nmac_episodes"].AsNumber(), local.summary.nmac_episodes);
  EXPECT_DOUBLE_EQ(j["mean_abs_deviation_deg"].AsNumber(), local.summary.mean_abs_deviation_deg);

  int svgs = 0;
  for (const auto& e : std::filesystem::directory_iterator(svg_dir)) {
    svgs += e.path().extension() == ".svg";
  }
  EXPECT_EQ(svgs, 6);
}

TEST_F(FlyTest, CommandFliesAScenarioFile) {
  test_support::ScopedTempDir dir("uavcr-simclient");
  const std::string file = (dir.path() / "set.json").string();
  const std::string json_path = (dir.path() / "fly.json").string();
  const char* gen[] = {"scenarios", "--agents", "4",     "--count",   "5",
                       "--seed",    "12",       "--out", file.c_str()};
  std::ostringstream out, err;
  ASSERT_EQ(ScenariosCommand(static_cast<int>(std::size(gen)), gen, out, err), 0) << err.str();
  const std::string target = server_->server().address();
  const char* fly[] = {"fly",      "--target", target.c_str(), "--scenarios",     file.c_str(),
                       "--policy", "mvp",      "--json",       json_path.c_str(), "--quiet"};
  ASSERT_EQ(FlyCommand(static_cast<int>(std::size(fly)), fly, out, err), 0) << err.str();
  const Json j = Json::Parse(*io::ReadTextFile(json_path));
  EXPECT_EQ(j["episodes"].AsNumber(), 5);
  EXPECT_EQ(j["agents"].AsNumber(), 4);
  // The file holds exactly the generated evaluation scenarios.
  const FlyRun local = FlyLocal(Initial(EvalScenarios(4, 5, 12, 0)),
                                ResumePolicy(std::make_shared<MvpPolicy>()), SimOptions{});
  EXPECT_EQ(j["los_per_episode"].AsNumber(), local.summary.los_per_episode);
  EXPECT_EQ(j["solved_rate"].AsNumber(), local.summary.solved_rate);
}

TEST_F(FlyTest, CityRunReportsServiceAndUnmitigatedFigures) {
  test_support::ScopedTempDir dir("uavcr-simclient");
  const std::string json_path = (dir.path() / "city.json").string();
  const std::string target = server_->server().address();
  const char* argv[] = {"fly",      "--target",   target.c_str(), "--city",          "--uavs",
                        "300",      "--duration", "20",           "--episodes",      "1",
                        "--policy", "mvp",        "--json",       json_path.c_str(), "--quiet"};
  std::ostringstream out, err;
  ASSERT_EQ(FlyCommand(static_cast<int>(std::size(argv)), argv, out, err), 0) << err.str();
  EXPECT_NE(out.str().find("local:none"), std::string::npos) << out.str();
  const Json j = Json::Parse(*io::ReadTextFile(json_path));
  EXPECT_TRUE(j["city"].AsBool());
  EXPECT_EQ(j["agents"].AsNumber(), 300);
  for (const char* run : {"service", "unmitigated"}) {
    EXPECT_EQ(j[run]["decisions"].AsNumber(), 10) << run;
    EXPECT_GE(j[run]["conflicts_per_minute"].AsNumber(), 0.0) << run;
    EXPECT_TRUE(j[run].Has("los_events_per_minute")) << run;
  }
  // The same traffic at t = 0: both runs see its conflicts; only the service advises.
  EXPECT_GT(j["unmitigated"]["new_conflicts"].AsNumber(), 0);
  EXPECT_GT(j["service"]["total_actions"].AsNumber(), 0);
  EXPECT_EQ(j["unmitigated"]["action_frequency"]["LEFT"].AsNumber(), 0.0);
}

// City runs start with no pair in loss of separation (CityParams::start_apart): a square too
// small for that is a usage error naming the flags, before any request.
TEST_F(FlyTest, ACityTooDenseToStartApartIsAUsageError) {
  const std::string target = server_->server().address();
  const char* argv[] = {"fly",         "--target", target.c_str(), "--city", "--uavs", "300",
                        "--city-side", "600",      "--episodes",   "1",      "--quiet"};
  std::ostringstream out, err;
  EXPECT_EQ(FlyCommand(static_cast<int>(std::size(argv)), argv, out, err), 2);
  EXPECT_NE(err.str().find("--city-side 600"), std::string::npos) << err.str();
  EXPECT_NE(err.str().find("too dense"), std::string::npos) << err.str();
}

}  // namespace
}  // namespace uavcr::sim
