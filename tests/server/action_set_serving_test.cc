// A model with its own action set, served (issue 13): every advisory scores the set's actions,
// names the action, and carries the target speed where the action sets it; a version whose
// action_specs do not fit its network is refused and the serving version stays.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "core/action_set.h"
#include "model/model_store.h"
#include "tests/support/server_harness.h"
#include "tests/support/temp_dir.h"
#include "tests/support/test_models.h"

namespace uavcr {
namespace {

namespace fs = std::filesystem;
using test_support::ContextWithDeadline;
using test_support::FourUavRequest;
using test_support::TestServer;
using test_support::TestServerConfig;

TEST(ActionSetServingTest, SpeedModelAnswersWithItsActionsAndRefusesAMismatchedVersion) {
  test_support::ScopedTempDir dir;
  const fs::path root = dir.path() / "models";
  const ActionSet& speed = *ActionSet::Builtin("paper_speed");
  ASSERT_TRUE(test_support::WriteRandomModel(root, "dgn", 1, 11, speed).ok());
  auto s = TestServer::Start(TestServerConfig(root.string()));
  ASSERT_TRUE(s.ok()) << s.status();
  std::unique_ptr<TestServer> server = *std::move(s);
  ASSERT_TRUE(server->WaitActive("dgn", 1));

  // The model alone: no shield, no resumption, so every advisory is its greedy action.
  uavcr::v1::GetAdvisoriesRequest plain = FourUavRequest();
  plain.mutable_options()->set_shield(uavcr::v1::SHIELD_MODE_OFF);
  plain.mutable_options()->set_resume(uavcr::v1::RESUME_MODE_OFF);
  const auto ask = [&](uavcr::v1::GetAdvisoriesResponse* r) {
    auto ctx = ContextWithDeadline();
    return server->Advisory()->GetAdvisories(ctx.get(), plain, r);
  };
  uavcr::v1::GetAdvisoriesResponse r;
  const grpc::Status st = ask(&r);
  ASSERT_TRUE(st.ok()) << st.error_message();
  EXPECT_EQ(r.source().model_version(), 1);
  // The response names the whole set, in index order.
  ASSERT_EQ(r.source().action_names_size(), speed.size());
  for (int a = 0; a < speed.size(); ++a) {
    EXPECT_EQ(r.source().action_names(a), speed.Name(a));
  }
  ASSERT_EQ(r.advisories_size(), 4);
  const uavcr::v1::GetAdvisoriesRequest four = FourUavRequest();
  const auto& request = four.snapshot();
  for (int k = 0; k < r.advisories_size(); ++k) {
    const uavcr::v1::Advisory& a = r.advisories(k);
    EXPECT_FALSE(a.shield_changed());
    EXPECT_EQ(a.scores_size(), speed.size());
    ASSERT_GE(a.action_index(), 0);
    ASSERT_LT(a.action_index(), speed.size());
    EXPECT_EQ(a.action_name(), speed.Name(a.action_index()));
    // The greedy action: the highest score, ties to the lowest index.
    for (int b = 0; b < a.scores_size(); ++b) {
      if (b < a.action_index()) {
        EXPECT_LT(a.scores(b), a.scores(a.action_index()));
      } else if (b > a.action_index()) {
        EXPECT_LE(a.scores(b), a.scores(a.action_index()));
      }
    }
    const ActionSpec& spec = speed[a.action_index()];
    if (a.action_index() >= 3) {
      EXPECT_EQ(a.action(), uavcr::v1::ADVISORY_ACTION_SET_ACTION);
    } else {
      EXPECT_NE(a.action(), uavcr::v1::ADVISORY_ACTION_SET_ACTION);
    }
    EXPECT_EQ(a.has_target_speed_mps(), spec.speed_change_mps != 0.0);
    if (a.has_target_speed_mps()) {
      double own = 0.0;
      for (const auto& u : request.uavs()) {
        if (u.id() == a.uav_id()) own = u.ground_speed_mps();
      }
      EXPECT_NEAR(a.target_speed_mps(), AdvisedSpeedMps(own, spec.speed_change_mps), 1e-9);
    }
    EXPECT_FALSE(a.has_target_vertical_speed_mps());
  }

  // Version 2 declares five actions on a three-output network: refused, version 1 serves on.
  const fs::path staging = dir.path() / "staging";
  auto built = test_support::WriteRandomModel(staging, "dgn", 2, 22);
  ASSERT_TRUE(built.ok()) << built.status();
  {
    auto info = model::ReadModelInfo(*built);
    ASSERT_TRUE(info.ok());
    model::SetActionSet(speed, &*info);
    std::ofstream(*built / "model.json", std::ios::trunc) << *model::ModelInfoToJson(*info);
  }
  fs::rename(*built, root / "dgn" / "2");
  server->server().source().PollNow();
  bool refused = false;
  for (int attempt = 0; attempt < 200 && !refused; ++attempt) {
    for (const auto& v : server->server().registry().List()) {
      if (v.id.version == 2 && !v.error.empty()) {
        refused = true;
        EXPECT_NE(v.error.find("num_actions=3 but the action set has 5"), std::string::npos)
            << v.error;
      }
    }
    if (!refused) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(refused);
  EXPECT_EQ(server->server().registry().Active()->id.version, 1);
  uavcr::v1::GetAdvisoriesResponse again;
  ASSERT_TRUE(ask(&again).ok());
  EXPECT_EQ(again.source().model_version(), 1);
}

}  // namespace
}  // namespace uavcr
