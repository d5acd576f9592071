// The flag parser of uavcr-sim and uavcr-train: both value forms, switches, positionals,
// --help, typed getters, and errors that name the flag.
#include "cli/flags.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace uavcr::cli {
namespace {

TEST(FlagsTest, ParsesBothFormsAndRefusesUnknown) {
  Flags f;
  f.Define("gamma", "0.96", "");
  f.Define("out", "x", "");
  const char* argv[] = {"prog", "train", "--gamma=0.9", "--out", "dir"};
  ASSERT_TRUE(f.Parse(5, argv, 2).ok());
  double g = 0;
  ASSERT_TRUE(f.Double("gamma", &g).ok());
  EXPECT_DOUBLE_EQ(g, 0.9);
  EXPECT_EQ(f.Str("out"), "dir");
  EXPECT_TRUE(f.IsSet("out"));
  const char* bad[] = {"prog", "train", "--nope", "1"};
  Flags f2;
  f2.Define("gamma", "0.96", "");
  const absl::Status unknown = f2.Parse(4, bad, 2);
  EXPECT_FALSE(unknown.ok());
  EXPECT_NE(unknown.message().find("nope"), std::string::npos) << unknown;
  EXPECT_FALSE(f2.IsSet("gamma"));
  const char* missing[] = {"prog", "train", "--gamma"};
  EXPECT_FALSE(f2.Parse(3, missing, 2).ok());
  Flags f3;
  f3.Define("batch", "x", "");
  long long b = 0;
  const absl::Status malformed = f3.Int("batch", &b);
  EXPECT_FALSE(malformed.ok());
  EXPECT_NE(malformed.message().find("--batch=x"), std::string::npos) << malformed;
}

TEST(FlagsTest, SwitchesStandAloneOrTakeABoolean) {
  Flags f;
  f.DefineSwitch("city", "");
  f.DefineSwitch("quiet", "");
  f.Define("n", "1", "");
  const char* argv[] = {"prog", "fly", "--city", "--quiet=false", "--n", "3"};
  ASSERT_TRUE(f.Parse(6, argv, 2).ok());
  EXPECT_TRUE(f.Switch("city"));
  EXPECT_FALSE(f.Switch("quiet"));
  Flags g;
  g.DefineSwitch("city", "");
  const char* bad[] = {"prog", "fly", "--city=maybe"};
  EXPECT_FALSE(g.Parse(3, bad, 2).ok());
}

TEST(FlagsTest, BoolAcceptsTheUsualSpellings) {
  Flags f;
  f.Define("a", "yes", "");
  f.Define("b", "0", "");
  f.Define("c", "perhaps", "");
  bool v = false;
  ASSERT_TRUE(f.Bool("a", &v).ok());
  EXPECT_TRUE(v);
  ASSERT_TRUE(f.Bool("b", &v).ok());
  EXPECT_FALSE(v);
  EXPECT_FALSE(f.Bool("c", &v).ok());
}

TEST(FlagsTest, PositionalsOnlyWhereAskedForAndHelpAnywhere) {
  Flags f;
  f.Define("out", "", "");
  const char* argv[] = {"prog", "import", "a.scn", "--out", "x.json", "b.scn"};
  EXPECT_FALSE(f.Parse(6, argv, 2).ok());
  std::vector<std::string> files;
  ASSERT_TRUE(f.Parse(6, argv, 2, &files).ok());
  EXPECT_EQ(files, (std::vector<std::string>{"a.scn", "b.scn"}));
  Flags h;
  h.Define("seed", "1", "the seed");
  const char* help[] = {"prog", "train", "--seed", "3", "--help"};
  ASSERT_TRUE(h.Parse(5, help, 2).ok());
  EXPECT_TRUE(h.help());
  EXPECT_NE(h.Help().find("--seed (default: 1)"), std::string::npos) << h.Help();
}

}  // namespace
}  // namespace uavcr::cli
