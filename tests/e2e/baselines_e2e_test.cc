// uavcr-baselines, the real binary: --action-set gives the baselines and the shield the set's
// actions (and the summary their names), --lookahead the graph's look-ahead; a set that does
// not exist is a usage error naming the ones that do.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"

namespace uavcr {
namespace {

namespace fs = std::filesystem;
using test_support::ChildProcess;

struct Outcome {
  int code = -1;
  std::string err;
};

class BaselinesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    binary_ = fs::path(UAVCR_BINARY_DIR) / "bin" / "uavcr-baselines";
    if (!fs::exists(binary_)) GTEST_SKIP() << binary_ << " not built";
  }
  Outcome Run(std::vector<std::string> args) {
    args.insert(args.begin(), binary_.string());
    Outcome o;
    auto child = ChildProcess::Spawn(args);
    EXPECT_TRUE(child.ok()) << child.status();
    if (!child.ok()) return o;
    const std::optional<int> status = (*child)->Wait(absl::Seconds(120));
    EXPECT_TRUE(status.has_value()) << "uavcr-baselines did not exit";
    if (status && WIFEXITED(*status)) o.code = WEXITSTATUS(*status);
    (*child)->WaitForLine([](const std::string&) { return false; }, absl::Seconds(5));
    o.err = (*child)->Stderr();
    return o;
  }
  // The JSON summary of mvp on 4-UAV encounters with `set` at a 20 s look-ahead.
  std::string Json(const std::string& set) {
    const fs::path out = dir_.path() / (set + ".json");
    const Outcome o = Run({"--agents=4", "--episodes=40", "--seed=2026", "--lookahead=20",
                           "--policies=mvp", "--action-set=" + set, "--json=" + out.string()});
    EXPECT_EQ(o.code, 0) << o.err;
    std::ifstream in(out);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }
  fs::path binary_;
  test_support::ScopedTempDir dir_;
};

TEST_F(BaselinesTest, TheActionSetGivesMvpItsActionsAndTheSummaryTheirNames) {
  const std::string wide = Json("turns15_45");
  const std::string paper = Json("paper");
  ASSERT_FALSE(wide.empty());
  ASSERT_FALSE(paper.empty());
  // Head-on 4-UAV encounters need more than 15 deg now and then: mvp takes a 45 deg turn.
  EXPECT_NE(wide.find("\"LEFT_45\""), std::string::npos) << wide;
  EXPECT_NE(wide.find("\"RIGHT_45\""), std::string::npos) << wide;
  EXPECT_EQ(paper.find("_45"), std::string::npos) << paper;
  EXPECT_NE(wide, paper);
}

TEST_F(BaselinesTest, AnUnknownSetOrLookaheadIsAUsageError) {
  Outcome o = Run({"--action-set=turns90"});
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("--action-set=turns90 is not one of"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("turns15_45"), std::string::npos) << o.err;
  o = Run({"--lookahead=0"});
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("--lookahead"), std::string::npos) << o.err;
}

}  // namespace
}  // namespace uavcr
