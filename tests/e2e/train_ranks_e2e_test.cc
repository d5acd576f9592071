// `uavcr-train train --ranks 2` on the real binary: the launcher starts its second rank
// itself, both end with the same checkpoint bit for bit (also under --preset), and rank 0 alone
// writes the log, the figures and the published model, also of a mixed stage. A rank that
// loses its peer fails with exit 1.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"

namespace uavcr {
namespace {

namespace fs = std::filesystem;
using test_support::ChildProcess;

std::string Bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

class TrainRanksTest : public ::testing::Test {
 protected:
  void SetUp() override {
    binary_ = fs::path(UAVCR_BINARY_DIR) / "bin" / "uavcr-train";
    if (!fs::exists(binary_)) GTEST_SKIP() << binary_ << " not built";
  }
  // Exit code (-1: killed or hung) and stderr of `uavcr-train train <args>`.
  int Run(std::vector<std::string> args, std::string* err) {
    args.insert(args.begin(), {binary_.string(), "train"});
    auto child = ChildProcess::Spawn(args);
    EXPECT_TRUE(child.ok()) << child.status();
    if (!child.ok()) return -1;
    const std::optional<int> status = (*child)->Wait(absl::Seconds(120));
    (*child)->WaitForLine([](const std::string&) { return false; }, absl::Seconds(2));
    *err = (*child)->Stderr();
    return status && WIFEXITED(*status) ? WEXITSTATUS(*status) : -1;
  }
  fs::path binary_;
};

TEST_F(TrainRanksTest, TwoLocalRanksEndWithTheSameWeights) {
  test_support::ScopedTempDir dir("uavcr-ranks-e2e");
  const fs::path out = dir.path() / "out";
  std::string err;
  // With a preset too: the launched rank expands it itself and must agree with rank 0.
  ASSERT_EQ(Run({"--ranks=2", "--preset=paper", "--curriculum=3:16", "--hidden=16",
                 "--encoder-hidden=0", "--heads=2", "--head-dim=8", "--learn-start=60",
                 "--batch=16", "--lookahead=20", "--stage-eval-episodes=2", "--progress=false",
                 "--out=" + out.string(), "--model-root=" + (dir.path() / "models").string()},
                &err),
            0)
      << err;
  const std::string rank0 = Bytes(out / "checkpoint" / "learner.bin");
  ASSERT_FALSE(rank0.empty()) << err;
  EXPECT_TRUE(rank0 == Bytes(out / "rank1" / "checkpoint" / "learner.bin"));
  EXPECT_TRUE(fs::exists(dir.path() / "models" / "dgn" / "1" / "model.json"));
  EXPECT_TRUE(fs::exists(out / "episodes.csv"));
  EXPECT_FALSE(fs::exists(out / "rank1" / "episodes.csv"));
  EXPECT_TRUE(absl::StrContains(Bytes(out / "speed.txt"), "with 2 rank(s)"));
}

// Issue 13: a mixed stage through the binary on two ranks (the launched rank parses the same
// curriculum), validated on the validation domain, which the published model.json names.
TEST_F(TrainRanksTest, TwoLocalRanksTrainAMixedStageAndRecordItsDomains) {
  test_support::ScopedTempDir dir("uavcr-ranks-mix-e2e");
  const fs::path out = dir.path() / "out";
  std::string err;
  ASSERT_EQ(
      Run({"--ranks=2", "--curriculum=2-5:12:nc-share=0.3:city=0.5", "--hidden=16",
           "--encoder-hidden=0", "--heads=2", "--head-dim=8", "--learn-start=60", "--batch=16",
           "--lookahead=20", "--stage-eval-episodes=2", "--validation-seed=4", "--progress=false",
           "--out=" + out.string(), "--model-root=" + (dir.path() / "models").string()},
          &err),
      0)
      << err;
  const std::string rank0 = Bytes(out / "checkpoint" / "learner.bin");
  ASSERT_FALSE(rank0.empty()) << err;
  EXPECT_TRUE(rank0 == Bytes(out / "rank1" / "checkpoint" / "learner.bin"));
  const std::string json = Bytes(dir.path() / "models" / "dgn" / "1" / "model.json");
  EXPECT_TRUE(absl::StrContains(json, "\"validation_seed\": \"4\"")) << json;
  EXPECT_TRUE(absl::StrContains(json, "\"domain\": \"validate\"")) << json;
  EXPECT_TRUE(absl::StrContains(json, "\"stage\": \"2-5:2:nc-share=0.3:city=0.5\"")) << json;
  EXPECT_TRUE(absl::StrContains(json, "\"agents_max\": 5")) << json;
  EXPECT_TRUE(absl::StrContains(Bytes(out / "stage1_eval.txt"), "validation domain (seed 4)"));
}

// Selection on two ranks: rank 0 scores the checks, both follow its outcome (the same stop,
// the same best weights imported at each stage's end), so the ranks still end bit for bit
// alike.
TEST_F(TrainRanksTest, TwoLocalRanksSelectAndStopTogether) {
  test_support::ScopedTempDir dir("uavcr-ranks-select-e2e");
  const fs::path out = dir.path() / "out";
  std::string err;
  ASSERT_EQ(Run({"--ranks=2", "--curriculum=3:60,4:40", "--hidden=16", "--encoder-hidden=0",
                 "--heads=2", "--head-dim=8", "--learn-start=60", "--batch=16", "--lookahead=20",
                 "--stage-eval-episodes=2", "--select-every=10", "--select-episodes=4",
                 "--patience=2", "--progress=false", "--out=" + out.string(),
                 "--model-root=" + (dir.path() / "models").string()},
                &err),
            0)
      << err;
  const std::string rank0 = Bytes(out / "checkpoint" / "learner.bin");
  ASSERT_FALSE(rank0.empty()) << err;
  EXPECT_TRUE(rank0 == Bytes(out / "rank1" / "checkpoint" / "learner.bin"));
  const std::string checks = Bytes(out / "selection.csv");
  EXPECT_TRUE(absl::StartsWith(checks, "stage,stage_episode,episode,solved_rate")) << checks;
  EXPECT_FALSE(fs::exists(out / "rank1" / "selection.csv"));
  for (const char* version : {"1", "2"}) {
    const std::string json = Bytes(dir.path() / "models" / "dgn" / version / "model.json");
    EXPECT_TRUE(absl::StrContains(json, "validation checks")) << json;
  }
}

TEST_F(TrainRanksTest, ARankWhosePeerNeverComesTimesOut) {
  std::string err;
  EXPECT_EQ(
      Run({"--ranks=2", "--rank=0", "--store=127.0.0.1:0", "--rank-timeout=1s", "--progress=false"},
          &err),
      1);
  EXPECT_TRUE(absl::StrContains(err, "the other ranks did not all join")) << err;
}

}  // namespace
}  // namespace uavcr
