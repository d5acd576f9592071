// Structured logs: logfmt lines, quoting, levels.
#include "server/log.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace uavcr::server {
namespace {

class LogTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SetLogSink([this](std::string_view line) { lines_.emplace_back(line); });
    SetLogLevel(LogLevel::kInfo);
  }
  void TearDown() override {
    SetLogSink(nullptr);
    SetLogLevel(LogLevel::kInfo);
  }
  std::vector<std::string> lines_;
};

TEST_F(LogTest, OneLogfmtLinePerEvent) {
  LogInfo("model_activated").Kv("name", "dgn").Kv("version", 2).Kv("load_s", 0.5).Kv("ok", true);
  ASSERT_EQ(lines_.size(), 1u);
  const std::string& l = lines_[0];
  EXPECT_EQ(l.rfind("ts=", 0), 0u) << l;
  EXPECT_NE(l.find(" level=info event=model_activated name=dgn version=2 load_s=0.5 ok=true"),
            std::string::npos)
      << l;
  EXPECT_EQ(l.find('\n'), std::string::npos);
}

TEST_F(LogTest, ValuesThatNeedItAreQuotedAndEscaped) {
  LogWarn("x").Kv("error", "bad \"thing\"\nhere").Kv("empty", "").Kv("eq", "a=b");
  ASSERT_EQ(lines_.size(), 1u);
  EXPECT_NE(lines_[0].find("error=\"bad \\\"thing\\\"\\nhere\" empty=\"\" eq=\"a=b\""),
            std::string::npos)
      << lines_[0];
  EXPECT_EQ(LogfmtValue("plain"), "plain");
  EXPECT_EQ(LogfmtValue(std::string("\x01", 1)), "\"\\x01\"");
}

TEST_F(LogTest, LevelsBelowTheThresholdAreDropped) {
  LogDebug("request").Kv("n", 1);
  EXPECT_TRUE(lines_.empty());
  SetLogLevel(LogLevel::kDebug);
  LogDebug("request").Kv("n", 1);
  EXPECT_EQ(lines_.size(), 1u);
  SetLogLevel(LogLevel::kError);
  LogWarn("w");
  LogError("e");
  ASSERT_EQ(lines_.size(), 2u);
  EXPECT_NE(lines_[1].find("level=error event=e"), std::string::npos);
}

TEST(ParseLogLevel, KnowsTheNames) {
  EXPECT_EQ(ParseLogLevel("debug"), LogLevel::kDebug);
  EXPECT_EQ(ParseLogLevel("WARNING"), LogLevel::kWarn);
  EXPECT_EQ(ParseLogLevel("error"), LogLevel::kError);
  EXPECT_EQ(ParseLogLevel("loud"), std::nullopt);
}

}  // namespace
}  // namespace uavcr::server
