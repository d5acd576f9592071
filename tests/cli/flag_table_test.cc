// The flag table of every binary: each kind of flag, bounds errors naming flag and value,
// environment variables under the flags, switches in every accepted form, durations with
// units and bare units, unknown flags named (with the nearest one), positionals, provenance,
// and --help generated from the table and the default Options.
#include "cli/flag_table.h"

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/str_split.h"

namespace uavcr::cli {
namespace {

enum class Color { kRed, kGreen };
std::string_view ColorName(Color c) { return c == Color::kRed ? "red" : "green"; }

struct Inner {
  int depth = 3;
};

struct Options {
  std::string target = "127.0.0.1:50051";
  int count = 4;
  int64_t big = 10'000'000;
  uint64_t seed = 1;
  double ratio = 0.5;
  bool city = false;
  bool progress = true;
  absl::Duration wait = absl::Seconds(2);
  absl::Duration deadline = absl::Milliseconds(5000);
  Color color = Color::kRed;
  std::vector<int> list = {3, 4};
  Inner inner;
  std::vector<std::string> files;
  std::vector<std::string> provenance;
  std::set<std::string> given;
};

FlagTable<Options> Table(bool positionals = false) {
  FlagTable<Options> t("uavcr-test run", "uavcr-test run: a table for the tests.");
  t.String("target", "HOST:PORT", "where to", &Options::target)
      .Int("count", "N", "how many", &Options::count, {.lo = 1, .hi = 100})
      .Provenance()
      .Int("big", "N", "a large one", &Options::big, {.lo = 1})
      .Int("seed", "S", "the seed", &Options::seed)
      .Double("ratio", "R", "a share", &Options::ratio, {.lo = 0.0, .hi = 1.0})
      .Provenance()
      .Switch("city", "a switch", &Options::city)
      .Provenance()
      .Switch("progress", "on by default", &Options::progress)
      .Duration("wait", "how long", &Options::wait)
      .Provenance()
      .Duration("deadline", "per request; a plain number is milliseconds", &Options::deadline,
                {.bare_unit = absl::Milliseconds(1)})
      .Enum("color", "which", &Options::color, {Color::kRed, Color::kGreen}, ColorName)
      .Provenance()
      .Custom(
          "list", "A,B", "numbers",
          [](absl::string_view v, Options& o) -> absl::Status {
            o.list.clear();
            for (absl::string_view item : absl::StrSplit(v, ',')) {
              absl::StatusOr<int64_t> x = ParseInt(item, {.lo = 2});
              if (!x.ok()) return x.status();
              o.list.push_back(static_cast<int>(*x));
            }
            return absl::OkStatus();
          },
          [](const Options& o) { return absl::StrJoin(o.list, ","); })
      .Int("depth", "N", "nested", [](Options& o) -> int& { return o.inner.depth; })
      .DefaultMeans("(three levels)")
      .Finally([](const ParseContext& c, Options& o) {
        o.provenance = c.provenance;
        o.given = c.given;
        return absl::OkStatus();
      });
  if (positionals) t.Positionals("FILE...", "input files", &Options::files);
  return t;
}

absl::StatusOr<Options> Parse(std::vector<std::string> args,
                              std::map<std::string, std::string> env = {},
                              bool positionals = false) {
  args.insert(args.begin(), {"uavcr-test", "run"});
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  auto parsed = Table(positionals)
                    .Parse(static_cast<int>(argv.size()), argv.data(), 2,
                           [env](const char* name) -> const char* {
                             auto it = env.find(name);
                             return it == env.end() ? nullptr : it->second.c_str();
                           });
  if (!parsed.ok()) return parsed.status();
  EXPECT_FALSE(parsed->help);
  return parsed->options;
}

std::string ErrorOf(std::vector<std::string> args, std::map<std::string, std::string> env = {}) {
  auto o = Parse(std::move(args), std::move(env));
  EXPECT_FALSE(o.ok());
  return std::string(o.status().message());
}

TEST(FlagTable, DefaultsComeFromTheOptions) {
  auto o = Parse({});
  ASSERT_TRUE(o.ok()) << o.status();
  EXPECT_EQ(o->target, "127.0.0.1:50051");
  EXPECT_EQ(o->count, 4);
  EXPECT_TRUE(o->progress);
  EXPECT_EQ(o->inner.depth, 3);
  EXPECT_TRUE(o->given.empty());
}

TEST(FlagTable, EveryTypeInBothForms) {
  auto o =
      Parse({"--target=a:1", "--count", "7", "--big=123456789012", "--seed", "18446744",
             "--ratio=0.25", "--wait", "1m30s", "--color=green", "--list", "5,6,7", "--depth=9"});
  ASSERT_TRUE(o.ok()) << o.status();
  EXPECT_EQ(o->target, "a:1");
  EXPECT_EQ(o->count, 7);
  EXPECT_EQ(o->big, 123456789012);
  EXPECT_EQ(o->seed, 18446744u);
  EXPECT_DOUBLE_EQ(o->ratio, 0.25);
  EXPECT_EQ(o->wait, absl::Seconds(90));
  EXPECT_EQ(o->color, Color::kGreen);
  EXPECT_EQ(o->list, (std::vector<int>{5, 6, 7}));
  EXPECT_EQ(o->inner.depth, 9);
  EXPECT_EQ(o->given.count("count"), 1u);
  EXPECT_EQ(o->given.count("city"), 0u);
}

TEST(FlagTable, AValueMayStartWithADashAndTheLastOneWins) {
  auto o = Parse({"--target", "-x", "--count=2", "--count=3"});
  ASSERT_TRUE(o.ok()) << o.status();
  EXPECT_EQ(o->target, "-x");
  EXPECT_EQ(o->count, 3);
}

// Regression (acceptance): `--resume --agents 3` said `unexpected argument "3"`: the flag
// after a flag that lacks its value was taken for the value.
TEST(FlagTable, AFlagInPlaceOfAValueIsAMissingValue) {
  EXPECT_EQ(ErrorOf({"--target", "--count", "3"}), "--target needs a value");
  EXPECT_EQ(ErrorOf({"--count", "--city"}), "--count needs a value");
  EXPECT_EQ(ErrorOf({"--wait", "--"}), "--wait needs a value");
  EXPECT_EQ(ErrorOf({"--target", "--help=x"}), "--target needs a value");
  // A single dash is still a value: negative numbers, in both forms.
  auto o = Parse({"--seed", "5", "--target", "-5", "--ratio", "-0", "--count", "3"});
  ASSERT_TRUE(o.ok()) << o.status();
  EXPECT_EQ(o->target, "-5");
  EXPECT_EQ(o->count, 3);
  EXPECT_EQ(ErrorOf({"--count", "-5"}), "--count: \"-5\" is outside [1, 100]");
  EXPECT_EQ(ErrorOf({"--count=-5"}), "--count: \"-5\" is outside [1, 100]");
  // A value that starts with "--" takes the = form.
  o = Parse({"--target=--count", "--count", "3"});
  ASSERT_TRUE(o.ok()) << o.status();
  EXPECT_EQ(o->target, "--count");
  EXPECT_EQ(o->count, 3);
  // With positionals too (the flag is not taken for a positional either).
  auto p = Parse({"--target", "--count", "3", "a"}, {}, /*positionals=*/true);
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.status().message(), "--target needs a value");
}

TEST(FlagTable, BadValuesNameTheFlagAndTheValue) {
  EXPECT_EQ(ErrorOf({"--count=many"}), "--count: \"many\" is not an integer");
  EXPECT_EQ(ErrorOf({"--count", "0"}), "--count: \"0\" is outside [1, 100]");
  EXPECT_EQ(ErrorOf({"--big=0"}), "--big: \"0\" is below 1");
  EXPECT_EQ(ErrorOf({"--seed=-1"}), "--seed: \"-1\" is below 0");
  EXPECT_EQ(ErrorOf({"--ratio=1.5"}), "--ratio: \"1.5\" is outside [0, 1]");
  EXPECT_EQ(ErrorOf({"--ratio=nan"}), "--ratio: \"nan\" is not a number");
  EXPECT_EQ(ErrorOf({"--color=blue"}), "--color: \"blue\" is not one of red, green");
  EXPECT_EQ(ErrorOf({"--list=3,1"}), "--list: \"1\" is below 2");
  EXPECT_EQ(ErrorOf({"--count"}), "--count needs a value");
  EXPECT_EQ(ErrorOf({"--city=maybe"}),
            "--city: \"maybe\" is not a boolean (true/false, 1/0, yes/no)");
}

TEST(FlagTable, IntegersAreHeldToTheirFieldsType) {
  EXPECT_EQ(ErrorOf({"--depth=3000000000"}), "--depth: \"3000000000\" is above 2147483647");
}

TEST(FlagTable, EnvironmentVariablesSitBetweenDefaultAndFlag) {
  const std::map<std::string, std::string> env = {{"UAVCR_TEST_RUN_COUNT", "9"},
                                                  {"UAVCR_TEST_RUN_TARGET", "env:1"},
                                                  {"UAVCR_TEST_RUN_CITY", "yes"},
                                                  {"UAVCR_TEST_RUN_WAIT", "250ms"}};
  auto o = Parse({"--count=5"}, env);
  ASSERT_TRUE(o.ok()) << o.status();
  EXPECT_EQ(o->count, 5);         // the flag wins
  EXPECT_EQ(o->target, "env:1");  // the variable over the default
  EXPECT_TRUE(o->city);
  EXPECT_EQ(o->wait, absl::Milliseconds(250));
  EXPECT_EQ(o->given.count("target"), 1u);
  EXPECT_EQ(ErrorOf({}, {{"UAVCR_TEST_RUN_COUNT", "x"}}),
            "UAVCR_TEST_RUN_COUNT: \"x\" is not an integer");
  // A bad variable under a flag that overrides it is still an error: the variable is read.
  EXPECT_FALSE(Parse({"--count=5"}, {{"UAVCR_TEST_RUN_COUNT", "x"}}).ok());
}

TEST(FlagTable, EnvPrefixFollowsTheCommand) {
  EXPECT_EQ(EnvPrefix("uavcr-sim scn export"), "UAVCR_SIM_SCN_EXPORT_");
  EXPECT_EQ(EnvPrefix("uavcr-baselines"), "UAVCR_BASELINES_");
  FlagTable<Options> server("uavcr-server", "", "UAVCR_");
  server.Int("max-count", "N", "", &Options::count);
  EXPECT_NE(server.Help().find("[$UAVCR_MAX_COUNT]"), std::string::npos) << server.Help();
}

TEST(FlagTable, SwitchesInEveryAcceptedForm) {
  struct Case {
    std::vector<std::string> args;
    bool city;
    int count;
  };
  for (const Case& c : std::vector<Case>{{{"--city"}, true, 4},
                                         {{"--city=true"}, true, 4},
                                         {{"--city=1"}, true, 4},
                                         {{"--city=yes"}, true, 4},
                                         {{"--city=false"}, false, 4},
                                         {{"--city=0"}, false, 4},
                                         {{"--city", "true"}, true, 4},
                                         {{"--city", "false"}, false, 4},
                                         {{"--city", "no"}, false, 4},
                                         {{"--city", "--count", "6"}, true, 6}}) {
    auto o = Parse(c.args);
    ASSERT_TRUE(o.ok()) << o.status();
    EXPECT_EQ(o->city, c.city) << c.args[0] << " " << (c.args.size() > 1 ? c.args[1] : "");
    EXPECT_EQ(o->count, c.count);
  }
  auto off = Parse({"--progress=false"});
  ASSERT_TRUE(off.ok());
  EXPECT_FALSE(off->progress);
  off = Parse({"--progress", "false"});
  ASSERT_TRUE(off.ok());
  EXPECT_FALSE(off->progress);
}

TEST(FlagTable, WithPositionalsASwitchTakesNoSeparateWord) {
  auto o = Parse({"--city", "true", "a.scn"}, {}, /*positionals=*/true);
  ASSERT_TRUE(o.ok()) << o.status();
  EXPECT_TRUE(o->city);
  EXPECT_EQ(o->files, (std::vector<std::string>{"true", "a.scn"}));
  o = Parse({"a", "--count", "5", "b", "--", "--c"}, {}, true);
  ASSERT_TRUE(o.ok()) << o.status();
  EXPECT_EQ(o->files, (std::vector<std::string>{"a", "b", "--c"}));
  EXPECT_EQ(ErrorOf({"stray"}), "unexpected argument \"stray\" (flags start with --; see --help)");
}

TEST(FlagTable, DurationsTakeUnitsOrTheirBareUnit) {
  struct Case {
    std::string flag;
    absl::Duration wait;
    absl::Duration deadline;
  };
  for (const Case& c : std::vector<Case>{
           {"--wait=500ms", absl::Milliseconds(500), absl::Seconds(5)},
           {"--wait=5s", absl::Seconds(5), absl::Seconds(5)},
           {"--wait=1m30s", absl::Seconds(90), absl::Seconds(5)},
           {"--wait=2.5", absl::Milliseconds(2500), absl::Seconds(5)},     // seconds
           {"--deadline=250", absl::Seconds(2), absl::Milliseconds(250)},  // milliseconds
           {"--deadline=2s", absl::Seconds(2), absl::Seconds(2)},
           {"--deadline=0", absl::Seconds(2), absl::ZeroDuration()}}) {
    auto o = Parse({c.flag});
    ASSERT_TRUE(o.ok()) << o.status();
    EXPECT_EQ(o->wait, c.wait) << c.flag;
    EXPECT_EQ(o->deadline, c.deadline) << c.flag;
  }
  EXPECT_EQ(ErrorOf({"--wait=-1s"}), "--wait: \"-1s\" must be a finite duration >= 0");
  EXPECT_EQ(ErrorOf({"--wait=inf"}), "--wait: \"inf\" must be a finite duration >= 0");
  EXPECT_EQ(ErrorOf({"--wait=soon"}),
            "--wait: \"soon\" is not a duration (e.g. 10s, 500ms, 1m30s, or a number of seconds)");
  EXPECT_EQ(ErrorOf({"--deadline=soon"}),
            "--deadline: \"soon\" is not a duration (e.g. 10s, 500ms, 1m30s, or a number of "
            "milliseconds)");
}

TEST(FlagTable, DurationBounds) {
  EXPECT_EQ(ParseDuration("5ms", {.lo = absl::Milliseconds(10)}).status().message(),
            "\"5ms\" is below 10ms");
  EXPECT_EQ(ParseDuration("10ms", {.lo = absl::Milliseconds(10)}).value(), absl::Milliseconds(10));
}

TEST(FlagTable, AnUnknownFlagIsNamedWithTheNearestOne) {
  EXPECT_EQ(ErrorOf({"--cuont=3"}), "unknown flag --cuont; did you mean --count? (see --help)");
  EXPECT_EQ(ErrorOf({"--deadlines", "1"}),
            "unknown flag --deadlines; did you mean --deadline? (see --help)");
  EXPECT_EQ(ErrorOf({"--no-such-flag"}), "unknown flag --no-such-flag (see --help)");
}

TEST(FlagTable, ARetiredFlagSaysWhatReplacedIt) {
  FlagTable<Options> t = Table();
  t.Retired("eval-seed", "use --seed");
  std::vector<const char*> argv = {"uavcr-test", "--eval-seed=3"};
  auto parsed = t.Parse(static_cast<int>(argv.size()), argv.data(), 1);
  ASSERT_FALSE(parsed.ok());
  EXPECT_EQ(parsed.status().message(), "--eval-seed no longer exists: use --seed");
  EXPECT_EQ(t.Help().find("eval-seed"), std::string::npos) << t.Help();
}

TEST(FlagTable, HelpWinsAnywhereAndIgnoresTheRest) {
  for (const char* help : {"--help", "-h", "-help"}) {
    const char* argv[] = {"uavcr-test", "run", "--count=nope", help};
    auto parsed = Table().Parse(4, argv, 2, [](const char*) { return nullptr; });
    ASSERT_TRUE(parsed.ok()) << parsed.status();
    EXPECT_TRUE(parsed->help) << help;
  }
}

TEST(FlagTable, HelpIsTheTableWithDefaultsAndVariables) {
  const std::string help = Table(true).Help();
  for (const char* line :
       {"uavcr-test run: a table for the tests.", "Usage: uavcr-test run [flags] FILE...",
        "  --target=HOST:PORT   [$UAVCR_TEST_RUN_TARGET]  default: 127.0.0.1:50051",
        "  --count=N   [$UAVCR_TEST_RUN_COUNT]  default: 4  (provenance)\n      how many",
        "  --ratio=R   [$UAVCR_TEST_RUN_RATIO]  default: 0.5",
        "  --city   [$UAVCR_TEST_RUN_CITY]  default: false",
        "  --progress   [$UAVCR_TEST_RUN_PROGRESS]  default: true",
        "  --wait=DURATION   [$UAVCR_TEST_RUN_WAIT]  default: 2s",
        "  --deadline=DURATION   [$UAVCR_TEST_RUN_DEADLINE]  default: 5s",
        "  --color=red|green   [$UAVCR_TEST_RUN_COLOR]  default: red",
        "  --list=A,B   [$UAVCR_TEST_RUN_LIST]  default: 3,4",
        "  --depth=N   [$UAVCR_TEST_RUN_DEPTH]  default: 3 (three levels)",
        "  --help\n      This text.", "  FILE...\n      input files"}) {
    EXPECT_NE(help.find(line), std::string::npos) << line << "\n" << help;
  }
}

TEST(FlagTable, ProvenanceListsTaggedFlagsAsGivenOrByDefault) {
  auto o = Parse({"--ratio=5e-1", "--city", "--color", "green"});
  ASSERT_TRUE(o.ok()) << o.status();
  EXPECT_EQ(o->provenance, (std::vector<std::string>{"count=4", "ratio=5e-1", "city=true",
                                                     "wait=2s", "color=green"}));
  o = Parse({"--city", "false", "--count=7"});
  ASSERT_TRUE(o.ok()) << o.status();
  EXPECT_EQ(o->provenance, (std::vector<std::string>{"count=7", "ratio=0.5", "city=false",
                                                     "wait=2s", "color=red"}));
}

TEST(FlagTable, MainPrintsHelpOrOneUsageLineOrRuns) {
  const FlagTable<Options> table = Table();
  auto run = [](const Options& o, std::ostream& out, std::ostream&) {
    out << "count " << o.count;
    return 7;
  };
  auto main = [&](std::vector<const char*> argv, std::string* out_text, std::string* err_text) {
    std::ostringstream out, err;
    const int code = Main(table, static_cast<int>(argv.size()), argv.data(), 2, out, err, run,
                          [](const char*) { return nullptr; });
    *out_text = out.str();
    *err_text = err.str();
    return code;
  };
  std::string out, err;
  EXPECT_EQ(main({"uavcr-test", "run", "--count=3"}, &out, &err), 7);
  EXPECT_EQ(out, "count 3");
  EXPECT_EQ(main({"uavcr-test", "run", "--help"}, &out, &err), kExitOk);
  EXPECT_EQ(out, table.Help());
  EXPECT_EQ(err, "");
  EXPECT_EQ(main({"uavcr-test", "run", "--bogus"}, &out, &err), kExitUsage);
  EXPECT_EQ(out, "");
  EXPECT_EQ(err,
            "uavcr-test run: unknown flag --bogus (see --help)\n"
            "usage: uavcr-test run [flags]   (--help lists the flags)\n");
}

TEST(Values, DoublesPrintShortAndExact) {
  EXPECT_EQ(FormatDouble(0.96), "0.96");
  EXPECT_EQ(FormatDouble(1e-4), "0.0001");
  EXPECT_EQ(FormatDouble(200000.0), "200000");
  EXPECT_EQ(FormatDouble(0.1 + 0.2), "0.30000000000000004");
}

}  // namespace
}  // namespace uavcr::cli
