// The command-line convention on the real binaries: every one of the five, and every
// sub-command, answers --help on stdout with exit 0, and refuses an undeclared flag with
// exit 2 and a message on stderr naming it. A binary that is not built is skipped.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cctype>
#include <filesystem>
#include <string>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_join.h"
#include "tests/support/subprocess.h"

namespace uavcr {
namespace {

namespace fs = std::filesystem;
using test_support::ChildProcess;

constexpr absl::Duration kWait = absl::Seconds(60);

struct Outcome {
  int code = -1;
  std::string output;  // stderr, and stdout too when asked
};

Outcome RunBinary(const std::vector<std::string>& argv, bool capture_stdout) {
  Outcome run;
  auto child = ChildProcess::Spawn(argv, {}, capture_stdout);
  EXPECT_TRUE(child.ok()) << child.status();
  if (!child.ok()) return run;
  const std::optional<int> status = (*child)->Wait(kWait);
  EXPECT_TRUE(status.has_value()) << argv[0] << " did not exit";
  if (status && WIFEXITED(*status)) run.code = WEXITSTATUS(*status);
  // Wait() returns once the child ends; its last lines are read by then or at EOF.
  (*child)->WaitForLine([](const std::string&) { return false; }, absl::Seconds(5));
  run.output = (*child)->Stderr();
  return run;
}

// A binary and the words of one of its commands.
struct Command {
  std::string binary;
  std::vector<std::string> words;
};

std::string Name(const Command& c) {
  std::vector<std::string> all{c.binary};
  all.insert(all.end(), c.words.begin(), c.words.end());
  return absl::StrJoin(all, " ");
}

// gtest names a parameter in the test list by this, not by its bytes.
void PrintTo(const Command& c, std::ostream* os) { *os << Name(c); }

class CommandLineTest : public ::testing::TestWithParam<Command> {
 protected:
  void SetUp() override {
    binary_ = fs::path(UAVCR_BINARY_DIR) / "bin" / GetParam().binary;
    if (!fs::exists(binary_)) GTEST_SKIP() << binary_ << " not built";
  }
  std::vector<std::string> Argv(const std::string& last) const {
    std::vector<std::string> argv{binary_.string()};
    argv.insert(argv.end(), GetParam().words.begin(), GetParam().words.end());
    argv.push_back(last);
    return argv;
  }
  fs::path binary_;
};

TEST_P(CommandLineTest, HelpGoesToStdoutWithExitZero) {
  const Outcome quiet = RunBinary(Argv("--help"), /*capture_stdout=*/false);
  EXPECT_EQ(quiet.code, 0) << Name(GetParam()) << "\n" << quiet.output;
  EXPECT_EQ(quiet.output, "") << Name(GetParam()) << ": --help wrote to stderr";
  const Outcome help = RunBinary(Argv("--help"), /*capture_stdout=*/true);
  EXPECT_EQ(help.code, 0);
  EXPECT_TRUE(absl::StrContains(absl::AsciiStrToLower(help.output), "usage")) << help.output;
  EXPECT_EQ(RunBinary(Argv("-h"), false).code, 0) << Name(GetParam());
}

TEST_P(CommandLineTest, AnUnknownFlagIsAUsageErrorNamingIt) {
  const Outcome run = RunBinary(Argv("--no-such-flag"), /*capture_stdout=*/false);
  EXPECT_EQ(run.code, 2) << Name(GetParam()) << "\n" << run.output;
  EXPECT_TRUE(absl::StrContains(run.output, "--no-such-flag")) << Name(GetParam()) << "\n"
                                                               << run.output;
}

INSTANTIATE_TEST_SUITE_P(
    EveryBinary, CommandLineTest,
    ::testing::Values(Command{"uavcr-server", {}}, Command{"uavcr-sim", {}},
                      Command{"uavcr-sim", {"load"}}, Command{"uavcr-sim", {"fly"}},
                      Command{"uavcr-sim", {"scenarios"}}, Command{"uavcr-sim", {"scn"}},
                      Command{"uavcr-sim", {"scn", "export"}},
                      Command{"uavcr-sim", {"scn", "import"}}, Command{"uavcr-sim", {"health"}},
                      Command{"uavcr-sim", {"admin", "status"}},
                      Command{"uavcr-sim", {"admin", "load"}}, Command{"uavcr-train", {}},
                      Command{"uavcr-train", {"train"}}, Command{"uavcr-train", {"eval"}},
                      Command{"uavcr-baselines", {}}, Command{"uavcr-model", {}},
                      Command{"uavcr-model", {"list"}}, Command{"uavcr-model", {"check"}},
                      Command{"uavcr-model", {"info"}}),
    [](const ::testing::TestParamInfo<Command>& info) {
      std::string name = Name(info.param);
      for (char& c : name) {
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      }
      return name;
    });

}  // namespace
}  // namespace uavcr
