// The model registry's lifecycle with a fake loader: following the latest version, refusals,
// pinning, rollback, retiring, and that a request keeps the servable it started with.
#include "server/model_registry.h"

#include <gtest/gtest.h>

#include <map>
#include <mutex>
#include <set>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "tests/support/fake_clock.h"

namespace uavcr::server {
namespace {

using State = ModelRegistry::State;

class FakeLoader final : public ModelLoader {
 public:
  absl::StatusOr<std::shared_ptr<const ServableModel>> Load(
      const ModelVersionPath& version) const override {
    std::lock_guard<std::mutex> lock(mu_);
    ++loads_[version.id];
    if (bad_.count(version.id)) {
      return absl::DataLossError(absl::StrCat(version.dir.string(), ": checksum mismatch"));
    }
    auto s = std::make_shared<ServableModel>();
    s->id = version.id;
    s->dir = version.dir;
    s->info.set_name(version.id.name);
    s->info.set_version(version.id.version);
    return std::shared_ptr<const ServableModel>(s);
  }
  absl::StatusOr<uavcr::v1::ModelInfo> ReadInfo(const ModelVersionPath& version) const override {
    uavcr::v1::ModelInfo info;
    // LoadDir passes no identity: it comes from <name>/<version> of the directory.
    int64_t v = 0;
    if (!absl::SimpleAtoi(version.dir.filename().string(), &v)) {
      return absl::InvalidArgumentError("no version in the directory name");
    }
    info.set_name(version.dir.parent_path().filename().string());
    info.set_version(v);
    info.set_description("fake");
    return info;
  }
  void MarkBad(const ModelVersionId& id) {
    std::lock_guard<std::mutex> lock(mu_);
    bad_.insert(id);
  }
  int loads(const ModelVersionId& id) const {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = loads_.find(id);
    return it == loads_.end() ? 0 : it->second;
  }

 private:
  mutable std::mutex mu_;
  mutable std::map<ModelVersionId, int> loads_;
  std::set<ModelVersionId> bad_;
};

class CountingObserver final : public ModelRegistry::Observer {
 public:
  void OnActivated(const ServableModel& active, const ServableModel* previous) override {
    activated.push_back(active.id);
    previous_was_set.push_back(previous != nullptr);
  }
  void OnRefused(const ModelVersionId& id, const absl::Status& error) override {
    refused.push_back(id);
    errors.push_back(error);
  }
  std::vector<ModelVersionId> activated;
  std::vector<bool> previous_was_set;
  std::vector<ModelVersionId> refused;
  std::vector<absl::Status> errors;
};

ModelVersionId Id(int64_t v, const std::string& name = "dgn") { return ModelVersionId{name, v}; }
ModelVersionPath Path(int64_t v, const std::string& name = "dgn") {
  return ModelVersionPath{Id(v, name), std::filesystem::path("/models") / name / std::to_string(v)};
}

class ModelRegistryTest : public ::testing::Test {
 protected:
  void Make(ModelRegistry::Options options = {}) {
    registry_ = std::make_unique<ModelRegistry>(options, loader_, &observer_);
  }
  std::optional<State> StateOf(const ModelVersionId& id) const {
    for (const auto& v : registry_->List()) {
      if (v.id == id) return v.state;
    }
    return std::nullopt;
  }
  int64_t ActiveVersion() const {
    auto a = registry_->Active();
    return a ? a->id.version : 0;
  }

  std::shared_ptr<FakeLoader> loader_ = std::make_shared<FakeLoader>();
  CountingObserver observer_;
  std::unique_ptr<ModelRegistry> registry_;
};

TEST_F(ModelRegistryTest, NothingIsActiveBeforeAnyVersionAppears) {
  Make();
  registry_->Sync({});
  EXPECT_EQ(registry_->Active(), nullptr);
  EXPECT_TRUE(registry_->List().empty());
  EXPECT_FALSE(registry_->GetSummary().active.has_value());
}

TEST_F(ModelRegistryTest, FollowsTheHighestVersionAsVersionsAppear) {
  Make();
  registry_->Sync({Path(1)});
  EXPECT_EQ(ActiveVersion(), 1);
  registry_->Sync({Path(1), Path(2)});
  EXPECT_EQ(ActiveVersion(), 2);
  EXPECT_EQ(StateOf(Id(1)), State::kReady);
  EXPECT_EQ(StateOf(Id(2)), State::kActive);
  ASSERT_EQ(observer_.activated.size(), 2u);
  EXPECT_FALSE(observer_.previous_was_set[0]);
  EXPECT_TRUE(observer_.previous_was_set[1]);
  EXPECT_EQ(registry_->GetSummary().swaps, 2);
  EXPECT_TRUE(registry_->GetSummary().following_latest);
}

TEST_F(ModelRegistryTest, StartsOnTheHighestVersionThatLoads) {
  loader_->MarkBad(Id(3));
  Make();
  registry_->Sync({Path(1), Path(2), Path(3)});
  EXPECT_EQ(ActiveVersion(), 2);
  EXPECT_EQ(StateOf(Id(3)), State::kRefused);
  EXPECT_EQ(StateOf(Id(1)), State::kAvailable);  // never needed, never loaded
  EXPECT_EQ(loader_->loads(Id(1)), 0);
}

TEST_F(ModelRegistryTest, RefusedVersionKeepsTheOldOneServingAndIsNotRetriedByThePoller) {
  Make();
  registry_->Sync({Path(1)});
  loader_->MarkBad(Id(2));
  registry_->Sync({Path(1), Path(2)});
  registry_->Sync({Path(1), Path(2)});
  registry_->Sync({Path(1), Path(2)});
  EXPECT_EQ(ActiveVersion(), 1);
  EXPECT_EQ(StateOf(Id(2)), State::kRefused);
  EXPECT_EQ(loader_->loads(Id(2)), 1);
  EXPECT_EQ(registry_->GetSummary().refused_loads, 1);
  ASSERT_EQ(observer_.refused.size(), 1u);
  EXPECT_EQ(observer_.errors[0].code(), absl::StatusCode::kDataLoss);
  const auto list = registry_->List();
  const auto it =
      std::find_if(list.begin(), list.end(), [](const auto& v) { return v.id == Id(2); });
  ASSERT_NE(it, list.end());
  EXPECT_NE(it->error.find("checksum mismatch"), std::string::npos) << it->error;
}

TEST_F(ModelRegistryTest, ExplicitLoadRetriesARefusedVersion) {
  Make();
  loader_->MarkBad(Id(1));
  registry_->Sync({Path(1)});
  EXPECT_EQ(StateOf(Id(1)), State::kRefused);
  const auto again = registry_->Load(Id(1));
  EXPECT_EQ(again.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(again.status().message().find("dgn/1"), absl::string_view::npos);
  EXPECT_EQ(loader_->loads(Id(1)), 2);
}

TEST_F(ModelRegistryTest, ActivatePinsAndVersionZeroFollowsTheLatestAgain) {
  Make();
  registry_->Sync({Path(1), Path(2)});
  ASSERT_EQ(ActiveVersion(), 2);
  auto a = registry_->Activate("dgn", 1);
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->active.id, Id(1));
  ASSERT_TRUE(a->previous.has_value());
  EXPECT_EQ(a->previous->id, Id(2));
  EXPECT_FALSE(registry_->GetSummary().following_latest);
  registry_->Sync({Path(1), Path(2), Path(3)});
  EXPECT_EQ(ActiveVersion(), 1);  // pinned
  EXPECT_EQ(StateOf(Id(3)), State::kAvailable);
  a = registry_->Activate("dgn", 0);
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(ActiveVersion(), 3);
  EXPECT_TRUE(registry_->GetSummary().following_latest);
  registry_->Sync({Path(1), Path(2), Path(3), Path(4)});
  EXPECT_EQ(ActiveVersion(), 4);
}

TEST_F(ModelRegistryTest, ActivatingARefusedVersionFailsAndTheActiveOneStays) {
  Make();
  registry_->Sync({Path(1)});
  loader_->MarkBad(Id(2));
  registry_->Sync({Path(1), Path(2)});
  const auto a = registry_->Activate("dgn", 2);
  EXPECT_EQ(a.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(a.status().message().find("dgn/1 keeps serving"), absl::string_view::npos)
      << a.status();
  EXPECT_EQ(ActiveVersion(), 1);
}

TEST_F(ModelRegistryTest, UnknownVersionsAreNotFound) {
  Make();
  registry_->Sync({Path(1)});
  EXPECT_EQ(registry_->Activate("dgn", 9).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(registry_->Load(Id(9)).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(registry_->Activate("other", 0).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(registry_->Activate("dgn", -1).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST_F(ModelRegistryTest, RollbackStepsBackThroughTheActivationHistory) {
  Make();
  EXPECT_EQ(registry_->Rollback().status().code(), absl::StatusCode::kFailedPrecondition);
  registry_->Sync({Path(1)});
  EXPECT_EQ(registry_->Rollback().status().code(), absl::StatusCode::kFailedPrecondition);
  registry_->Sync({Path(1), Path(2)});
  registry_->Sync({Path(1), Path(2), Path(3)});
  ASSERT_EQ(ActiveVersion(), 3);
  auto r = registry_->Rollback();
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->active.id, Id(2));
  EXPECT_EQ(ActiveVersion(), 2);
  EXPECT_FALSE(registry_->GetSummary().following_latest);
  // A poll does not undo the rollback.
  registry_->Sync({Path(1), Path(2), Path(3)});
  EXPECT_EQ(ActiveVersion(), 2);
  r = registry_->Rollback();
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(ActiveVersion(), 1);
  EXPECT_EQ(registry_->Rollback().status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(ActiveVersion(), 1);
}

TEST_F(ModelRegistryTest, RetiresOldVersionsButKeepsTheRollbackTarget) {
  ModelRegistry::Options options;
  options.max_loaded = 2;
  Make(options);
  registry_->Sync({Path(1)});
  registry_->Sync({Path(1), Path(2)});
  registry_->Sync({Path(1), Path(2), Path(3)});
  EXPECT_EQ(StateOf(Id(3)), State::kActive);
  EXPECT_EQ(StateOf(Id(2)), State::kReady);  // the rollback target
  EXPECT_EQ(StateOf(Id(1)), State::kRetired);
  ASSERT_TRUE(registry_->Rollback().ok());
  EXPECT_EQ(loader_->loads(Id(2)), 1);  // still loaded: no reload
  ASSERT_TRUE(registry_->Activate("dgn", 1).ok());
  EXPECT_EQ(loader_->loads(Id(1)), 2);  // RETIRED -> LOADING -> READY -> ACTIVE
  EXPECT_EQ(ActiveVersion(), 1);
}

TEST_F(ModelRegistryTest, ARequestKeepsTheModelItStartedWith) {
  ModelRegistry::Options options;
  options.max_loaded = 2;
  Make(options);
  registry_->Sync({Path(1)});
  const std::shared_ptr<const ServableModel> held = registry_->Active();
  ASSERT_NE(held, nullptr);
  registry_->Sync({Path(1), Path(2)});
  registry_->Sync({Path(1), Path(2), Path(3)});  // v1 retired: the registry let go of it
  EXPECT_EQ(StateOf(Id(1)), State::kRetired);
  EXPECT_EQ(held->id, Id(1));
  EXPECT_EQ(held.use_count(), 1);  // only the request holds it now
  EXPECT_EQ(ActiveVersion(), 3);
}

TEST_F(ModelRegistryTest, VanishedVersionsAreForgottenUnlessLoaded) {
  Make();
  loader_->MarkBad(Id(3));
  registry_->Sync({Path(1), Path(2), Path(3)});
  ASSERT_EQ(ActiveVersion(), 2);
  registry_->Sync({Path(1)});  // 2 and 3 removed from disk
  EXPECT_EQ(StateOf(Id(3)), std::nullopt);
  EXPECT_EQ(StateOf(Id(2)), State::kActive);  // in memory: keeps serving
  EXPECT_EQ(ActiveVersion(), 2);
}

TEST_F(ModelRegistryTest, ModelNameSelectsWhatIsFollowed) {
  ModelRegistry::Options options;
  options.model_name = "alpha";
  Make(options);
  registry_->Sync({Path(1, "alpha"), Path(5, "beta")});
  ASSERT_NE(registry_->Active(), nullptr);
  EXPECT_EQ(registry_->Active()->id, Id(1, "alpha"));
}

TEST_F(ModelRegistryTest, WithoutModelNameTheLastNameInOrderIsServed) {
  Make();
  registry_->Sync({Path(7, "alpha"), Path(2, "beta")});
  ASSERT_NE(registry_->Active(), nullptr);
  EXPECT_EQ(registry_->Active()->id, Id(2, "beta"));
}

TEST_F(ModelRegistryTest, LoadAndActivationTimesComeFromTheInjectedClock) {
  test_support::FakeClock clock;
  ModelRegistry::Options options;
  options.clock = clock.AsFunction();
  Make(options);
  const absl::Time t0 = clock.Now();
  registry_->Sync({Path(1)});
  clock.Advance(absl::Minutes(5));
  registry_->Sync({Path(1), Path(2)});
  ModelRegistry::Summary s = registry_->GetSummary();
  ASSERT_TRUE(s.active.has_value());
  EXPECT_EQ(s.active->id, Id(2));
  EXPECT_EQ(s.active->loaded_at, t0 + absl::Minutes(5));
  EXPECT_EQ(s.active_since, t0 + absl::Minutes(5));
  for (const auto& v : registry_->List()) {
    if (v.id == Id(1)) {
      EXPECT_EQ(v.loaded_at, t0);
    }
  }
  clock.Advance(absl::Seconds(7));
  ASSERT_TRUE(registry_->Rollback().ok());
  s = registry_->GetSummary();
  EXPECT_EQ(s.active->id, Id(1));
  EXPECT_EQ(s.active->loaded_at, t0);  // still loaded: activated, not reloaded
  EXPECT_EQ(s.active_since, t0 + absl::Minutes(5) + absl::Seconds(7));
}

TEST_F(ModelRegistryTest, LoadDirRegistersByMetadataAndRefusesAConflictingDirectory) {
  Make();
  registry_->Sync({Path(1)});
  const auto loaded = registry_->LoadDir("/elsewhere/dgn/7");
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  EXPECT_EQ(loaded->id, Id(7));
  EXPECT_EQ(loaded->state, State::kReady);
  EXPECT_EQ(registry_->LoadDir("/other/dgn/1").status().code(), absl::StatusCode::kAlreadyExists);
}

}  // namespace
}  // namespace uavcr::server
