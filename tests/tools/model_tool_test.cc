// uavcr-model, the real binary: it lists and checks the bundled models, and refuses a version
// whose weights were corrupted, naming the file.
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "tests/support/json_lite.h"
#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"

namespace uavcr {
namespace {

namespace fs = std::filesystem;
using test_support::ChildProcess;

const std::string kTool = std::string(UAVCR_BINARY_DIR) + "/bin/uavcr-model";
const fs::path kBundled = fs::path(UAVCR_SOURCE_DIR) / "deploy" / "models";

struct ToolRun {
  int exit_code = -1;
  std::string output;  // stdout and stderr, line by line
};

ToolRun RunTool(const std::vector<std::string>& args) {
  std::vector<std::string> argv = {kTool};
  argv.insert(argv.end(), args.begin(), args.end());
  auto child = ChildProcess::Spawn(argv, {}, /*capture_stdout=*/true);
  EXPECT_TRUE(child.ok()) << child.status();
  if (!child.ok()) return {};
  const std::optional<int> status = (*child)->Wait(absl::Seconds(60));
  EXPECT_TRUE(status.has_value()) << "uavcr-model did not finish";
  // The reader thread may still hold the last lines: wait for the end of the output.
  (*child)->WaitForLine([](const std::string&) { return false; }, absl::Seconds(10));
  ToolRun run;
  run.output = (*child)->Stderr();
  if (status && WIFEXITED(*status)) run.exit_code = WEXITSTATUS(*status);
  return run;
}

TEST(ModelToolTest, ListsEveryBundledVersion) {
  const ToolRun run = RunTool({"list", kBundled.string()});
  EXPECT_EQ(run.exit_code, 0) << run.output;
  for (const auto& entry : fs::directory_iterator(kBundled / "dgn")) {
    if (!entry.is_directory()) continue;
    EXPECT_NE(run.output.find("dgn " + entry.path().filename().string() + " "), std::string::npos)
        << run.output;
  }
}

TEST(ModelToolTest, ChecksTheBundledVersionsGoldenCases) {
  for (const auto& entry : fs::directory_iterator(kBundled / "dgn")) {
    if (!entry.is_directory()) continue;
    const ToolRun run = RunTool({"check", entry.path().string()});
    EXPECT_EQ(run.exit_code, 0) << entry.path() << ": " << run.output;
    EXPECT_NE(run.output.find("golden cases reproduced"), std::string::npos) << run.output;
  }
}

// A model.json without action_specs (version 4) is shown with the paper's three it is read
// as; one with them (version 12) with its own seven.
TEST(ModelToolTest, InfoShowsTheActionSetAsRead) {
  const auto names_of = [](const std::string& version) {
    const ToolRun run = RunTool({"info", (kBundled / "dgn" / version).string()});
    EXPECT_EQ(run.exit_code, 0) << run.output;
    std::vector<std::string> names;
    const test_support::Json info = test_support::Json::Parse(run.output);
    for (const test_support::Json& spec : info["action_specs"].AsArray()) {
      names.push_back(spec["name"].AsString());
    }
    return names;
  };
  EXPECT_EQ(names_of("4"), (std::vector<std::string>{"LEFT", "NONE", "RIGHT"}));
  EXPECT_EQ(names_of("12").size(), 7u);
}

TEST(ModelToolTest, RefusesCorruptedWeightsNamingTheFile) {
  test_support::ScopedTempDir tmp;
  const fs::path version = fs::path(tmp.path()) / "dgn" / "1";
  fs::create_directories(version.parent_path());
  fs::copy(kBundled / "dgn" / "1", version, fs::copy_options::recursive);
  {
    std::fstream weights(version / "weights.bin", std::ios::in | std::ios::out | std::ios::binary);
    weights.seekp(100);
    weights.put('\x7f');
  }
  const ToolRun run = RunTool({"check", version.string()});
  EXPECT_NE(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("weights.bin"), std::string::npos) << run.output;
}

TEST(ModelToolTest, AMissingArgumentIsAUsageError) {
  const ToolRun run = RunTool({"check"});
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("usage"), std::string::npos) << run.output;
}

}  // namespace
}  // namespace uavcr
