// The model source with a fake clock and a fake scan: the model root's state after each
// poll, and what an operator reads while no model can come from it (a warning at start, again
// at most once a minute while nothing changes, at once when the state changes, and an info
// line when a version appears). Then the real scan on directories of each kind.
#include "server/model_source.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/match.h"
#include "core/mutex.h"
#include "server/log.h"
#include "tests/support/fake_clock.h"
#include "tests/support/temp_dir.h"
#include "tests/support/test_models.h"

namespace uavcr::server {
namespace {

namespace fs = std::filesystem;
using RootState = ModelSource::RootState;

// Loads whatever it is given, calling `on_load` (when set) first.
class AcceptingLoader final : public ModelLoader {
 public:
  AcceptingLoader() = default;
  explicit AcceptingLoader(std::function<void()> on_load) : on_load_(std::move(on_load)) {}
  absl::StatusOr<std::shared_ptr<const ServableModel>> Load(
      const ModelVersionPath& version) const override {
    if (on_load_) on_load_();
    auto s = std::make_shared<ServableModel>();
    s->id = version.id;
    s->dir = version.dir;
    return std::shared_ptr<const ServableModel>(s);
  }
  absl::StatusOr<uavcr::v1::ModelInfo> ReadInfo(const ModelVersionPath& version) const override {
    uavcr::v1::ModelInfo info;
    info.set_name(version.id.name);
    info.set_version(version.id.version);
    return info;
  }

 private:
  std::function<void()> on_load_;
};

ModelSource::Scan Unusable(RootState state, const std::string& reason) {
  ModelSource::Scan scan;
  scan.state = state;
  scan.reason = reason;
  return scan;
}

ModelSource::Scan WithVersion(int64_t version) {
  ModelSource::Scan scan;
  scan.state = RootState::kOk;
  scan.versions.push_back(ModelVersionPath{ModelVersionId{"dgn", version},
                                           fs::path("/models/dgn") / std::to_string(version)});
  return scan;
}

class ModelSourceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    saved_level_ = GetLogLevel();
    SetLogLevel(LogLevel::kInfo);
    SetLogSink([this](std::string_view line) {
      uavcr::MutexLock lock(&mu_);
      lines_.emplace_back(line);
    });
  }
  void TearDown() override {
    SetLogSink(nullptr);
    SetLogLevel(saved_level_);
  }

  std::unique_ptr<ModelSource> MakeSource(const fs::path& root = "/models") {
    ModelSource::Options options;
    options.model_root = root;
    options.clock = clock_.AsFunction();
    return std::make_unique<ModelSource>(options, &registry_, [this](const fs::path&) {
      uavcr::MutexLock lock(&mu_);
      return scan_;
    });
  }
  void SetScan(ModelSource::Scan scan) {
    uavcr::MutexLock lock(&mu_);
    scan_ = std::move(scan);
  }
  // The log lines of `event`.
  std::vector<std::string> Lines(const std::string& event) {
    uavcr::MutexLock lock(&mu_);
    std::vector<std::string> out;
    for (const std::string& l : lines_) {
      if (absl::StrContains(l, " event=" + event + " ") || absl::EndsWith(l, " event=" + event)) {
        out.push_back(l);
      }
    }
    return out;
  }

  test_support::FakeClock clock_;
  ModelRegistry registry_{ModelRegistry::Options{}, std::make_shared<AcceptingLoader>()};
  LogLevel saved_level_ = LogLevel::kInfo;
  uavcr::Mutex mu_;
  ModelSource::Scan scan_;
  std::vector<std::string> lines_;
};

TEST_F(ModelSourceTest, AnUnusableRootWarnsAtStartThenAtMostOnceAMinute) {
  SetScan(Unusable(RootState::kMissing, "/models does not exist"));
  auto source = MakeSource();
  const absl::Time start = clock_.Now();
  source->PollNow();
  std::vector<std::string> warnings = Lines("model_root_unusable");
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_TRUE(absl::StrContains(warnings[0], " level=warn ")) << warnings[0];
  EXPECT_TRUE(absl::StrContains(warnings[0], " root=/models ")) << warnings[0];
  EXPECT_TRUE(absl::StrContains(warnings[0], " state=MISSING ")) << warnings[0];
  EXPECT_TRUE(absl::StrContains(warnings[0], "reason=\"/models does not exist\"")) << warnings[0];
  EXPECT_TRUE(absl::StrContains(warnings[0], " active=none ")) << warnings[0];

  clock_.Advance(absl::Seconds(30));
  source->PollNow();
  clock_.Advance(absl::Seconds(29));
  source->PollNow();
  EXPECT_EQ(Lines("model_root_unusable").size(), 1u) << "repeated within a minute";

  clock_.Advance(absl::Seconds(1));
  source->PollNow();
  EXPECT_EQ(Lines("model_root_unusable").size(), 2u) << "not repeated after a minute";
  clock_.Advance(absl::Seconds(2));
  source->PollNow();
  EXPECT_EQ(Lines("model_root_unusable").size(), 2u);

  const ModelSource::RootStatus status = source->root_status();
  EXPECT_EQ(status.state, RootState::kMissing);
  EXPECT_EQ(status.reason, "/models does not exist");
  EXPECT_EQ(status.since, start);
}

TEST_F(ModelSourceTest, AChangeOfStateWarnsAtOnce) {
  SetScan(Unusable(RootState::kMissing, "/models does not exist"));
  auto source = MakeSource();
  source->PollNow();
  clock_.Advance(absl::Seconds(4));
  SetScan(Unusable(RootState::kNoCompleteVersion, "/models holds no complete version"));
  source->PollNow();
  const std::vector<std::string> warnings = Lines("model_root_unusable");
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_TRUE(absl::StrContains(warnings[1], " state=NO_COMPLETE_VERSION ")) << warnings[1];
  EXPECT_EQ(source->root_status().state, RootState::kNoCompleteVersion);
  EXPECT_EQ(source->root_status().since, clock_.Now());
}

TEST_F(ModelSourceTest, AVersionAppearingIsAnInfoLineAndEndsTheWarnings) {
  SetScan(Unusable(RootState::kNoCompleteVersion, "/models holds no complete version"));
  auto source = MakeSource();
  source->PollNow();
  clock_.Advance(absl::Seconds(10));
  SetScan(WithVersion(1));
  source->PollNow();
  const std::vector<std::string> usable = Lines("model_root_usable");
  ASSERT_EQ(usable.size(), 1u);
  EXPECT_TRUE(absl::StrContains(usable[0], " level=info ")) << usable[0];
  EXPECT_TRUE(absl::StrContains(usable[0], " versions=1")) << usable[0];
  ASSERT_NE(registry_.Active(), nullptr);
  EXPECT_EQ(registry_.Active()->id.version, 1);
  EXPECT_EQ(source->root_status().state, RootState::kOk);
  EXPECT_EQ(source->root_status().reason, "");

  clock_.Advance(absl::Minutes(3));
  source->PollNow();
  EXPECT_EQ(Lines("model_root_unusable").size(), 1u);
  EXPECT_EQ(Lines("model_root_usable").size(), 1u);
}

TEST_F(ModelSourceTest, ARootThatGoesAwayWarnsAndNamesTheVersionStillServing) {
  SetScan(WithVersion(1));
  auto source = MakeSource();
  source->PollNow();
  EXPECT_TRUE(Lines("model_root_unusable").empty());
  EXPECT_TRUE(Lines("model_root_usable").empty()) << "a root usable from the start is quiet";
  SetScan(Unusable(RootState::kMissing, "/models does not exist"));
  source->PollNow();
  const std::vector<std::string> warnings = Lines("model_root_unusable");
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_TRUE(absl::StrContains(warnings[0], " active=dgn/1 ")) << warnings[0];
}

TEST_F(ModelSourceTest, AFlappingRootWarnsAtMostOnceAMinute) {
  SetScan(Unusable(RootState::kMissing, "/models does not exist"));
  auto source = MakeSource();
  source->PollNow();
  // Back, away, back, away every 5 s for 55 s: the same problem each time.
  for (int i = 0; i < 11; ++i) {
    clock_.Advance(absl::Seconds(5));
    if (i % 2 == 0) {
      SetScan(WithVersion(1));
    } else {
      SetScan(Unusable(RootState::kMissing, "/models does not exist"));
    }
    source->PollNow();
  }
  EXPECT_EQ(Lines("model_root_unusable").size(), 1u);
  EXPECT_EQ(Lines("model_root_usable").size(), 1u) << "only the recovery after the warning";
  EXPECT_EQ(source->root_status().state, RootState::kOk);

  // A minute after the warning the same problem is worth a line again, and so is the
  // recovery after it.
  clock_.Advance(absl::Seconds(5));
  SetScan(Unusable(RootState::kMissing, "/models does not exist"));
  source->PollNow();
  EXPECT_EQ(Lines("model_root_unusable").size(), 2u);
  clock_.Advance(absl::Seconds(5));
  SetScan(WithVersion(1));
  source->PollNow();
  EXPECT_EQ(Lines("model_root_usable").size(), 2u);

  // Another problem is news at once.
  clock_.Advance(absl::Seconds(5));
  SetScan(Unusable(RootState::kUnreadable, "/models: permission denied"));
  source->PollNow();
  const std::vector<std::string> warnings = Lines("model_root_unusable");
  ASSERT_EQ(warnings.size(), 3u);
  EXPECT_TRUE(absl::StrContains(warnings[2], " state=UNREADABLE ")) << warnings[2];
}

TEST_F(ModelSourceTest, WithoutAModelRootNothingIsWarned) {
  auto source = MakeSource("");
  EXPECT_EQ(source->root_status().state, RootState::kNotPolled);
  source->PollNow();
  EXPECT_EQ(source->root_status().state, RootState::kNotConfigured);
  EXPECT_TRUE(Lines("model_root_unusable").empty());
}

// Whoever sees a model serving from a poll must also see the root usable: the root's state
// is reported before the registry loads from it.
TEST(ModelSourceOrder, TheRootIsUsableBeforeAVersionFromItLoads) {
  bool usable = false;
  bool usable_at_load = false;
  ModelRegistry registry(ModelRegistry::Options{}, std::make_shared<AcceptingLoader>(
                                                       [&] { usable_at_load = usable; }));
  ModelSource::Options options;
  options.model_root = "/models";
  options.on_root_state = [&usable](RootState state) { usable = state == RootState::kOk; };
  ModelSource::Scan scan = Unusable(RootState::kNoCompleteVersion, "none yet");
  ModelSource source(options, &registry, [&scan](const fs::path&) { return scan; });
  source.PollNow();
  EXPECT_FALSE(usable);
  scan = WithVersion(3);
  source.PollNow();
  ASSERT_NE(registry.Active(), nullptr);
  EXPECT_TRUE(usable_at_load);
}

TEST(ModelSourceScan, TellsMissingUnreadableIncompleteAndUsableRoots) {
  test_support::ScopedTempDir dir;
  using Scan = ModelSource::Scan;

  const Scan missing = ModelSource::ScanModelStore(dir.path() / "absent");
  EXPECT_EQ(missing.state, RootState::kMissing);
  EXPECT_TRUE(absl::StrContains(missing.reason, "does not exist")) << missing.reason;
  EXPECT_TRUE(absl::StrContains(missing.reason, (dir.path() / "absent").string()));

  const fs::path file = dir.path() / "a-file";
  std::ofstream(file) << "not a directory\n";
  const Scan not_dir = ModelSource::ScanModelStore(file);
  EXPECT_EQ(not_dir.state, RootState::kUnreadable);
  EXPECT_TRUE(absl::StrContains(not_dir.reason, "not a directory")) << not_dir.reason;

  const fs::path root = dir.path() / "models";
  fs::create_directories(root / "dgn" / "1");  // no model.json, no weights
  const Scan incomplete = ModelSource::ScanModelStore(root);
  EXPECT_EQ(incomplete.state, RootState::kNoCompleteVersion);
  EXPECT_TRUE(absl::StrContains(incomplete.reason, "no complete version")) << incomplete.reason;
  EXPECT_TRUE(incomplete.versions.empty());

  ASSERT_TRUE(test_support::WriteRandomModel(root, "dgn", 2, 7).ok());
  const Scan usable = ModelSource::ScanModelStore(root);
  EXPECT_EQ(usable.state, RootState::kOk);
  EXPECT_EQ(usable.reason, "");
  ASSERT_EQ(usable.versions.size(), 1u);
  EXPECT_EQ(usable.versions[0].id.version, 2);
}

}  // namespace
}  // namespace uavcr::server
