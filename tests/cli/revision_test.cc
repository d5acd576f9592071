// The build's revision is the checkout's HEAD at build time, not at configure time: a commit
// after configuring is named by the next build.
#include "cli/revision.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <memory>
#include <string>

namespace uavcr::cli {
namespace {

// stdout of `command`, trailing newline removed; "" when it fails.
std::string Output(const std::string& command) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  if (!pipe) return "";
  std::string out;
  std::array<char, 256> buf{};
  while (fgets(buf.data(), buf.size(), pipe.get()) != nullptr) out += buf.data();
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

TEST(BuildRevision, IsTheCheckoutsHeadWhenBuilt) {
  const std::string revision = BuildRevision();
  const std::string head =
      Output("git -C '" UAVCR_SOURCE_DIR "' rev-parse --short=12 HEAD 2>/dev/null");
  if (head.empty()) {
    EXPECT_EQ(revision, "unknown");
    return;
  }
  // The tests run on the build they test: HEAD has not moved since.
  EXPECT_TRUE(revision == head || revision == head + "-dirty") << revision << " vs " << head;
}

}  // namespace
}  // namespace uavcr::cli
