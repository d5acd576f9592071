// The hot-swap drill against an in-process uavcr-server: model versions are activated in turn
// while the load runs, and no request fails.
#include "simclient/swap_drill.h"

#include <gtest/gtest.h>

#include <fstream>

#include "io/text_file.h"
#include "simclient/channels.h"
#include "simclient/commands.h"
#include "simclient/load_generator.h"
#include "simclient/request_pool.h"
#include "tests/support/json_lite.h"
#include "tests/support/server_harness.h"
#include "tests/support/temp_dir.h"
#include "tests/support/test_models.h"

namespace uavcr::sim {
namespace {

using test_support::Json;
using test_support::TestServer;

std::unique_ptr<TestServer> StartServer(const std::filesystem::path& root,
                                        const std::string& token_file = "") {
  server::ServerConfig config = test_support::TestServerConfig(root.string());
  config.admin_token_file = token_file;
  auto server = TestServer::Start(config);
  EXPECT_TRUE(server.ok()) << server.status();
  if (!server.ok()) return nullptr;
  EXPECT_TRUE((*server)->WaitServing());
  return *std::move(server);
}

TEST(SwapDrillTest, TwoVersionsSwapInTurnWithZeroFailedRequests) {
  test_support::ScopedTempDir root("uavcr-simclient-models");
  ASSERT_TRUE(test_support::WriteRandomModel(root.path(), "dgn", 1, 1).ok());
  ASSERT_TRUE(test_support::WriteRandomModel(root.path(), "dgn", 2, 2).ok());
  auto server = StartServer(root.path());
  ASSERT_TRUE(server);
  ASSERT_TRUE(server->WaitActive("dgn", 2));

  test_support::ScopedTempDir dir("uavcr-simclient");
  const std::string json_path = (dir.path() / "swap.json").string();
  const std::string target = server->server().address();
  const std::string admin = server->server().admin_address();
  const char* argv[] = {"load",
                        "--target",
                        target.c_str(),
                        "--admin",
                        admin.c_str(),
                        "--swap-every",
                        "0.25",
                        "--duration",
                        "1.6",
                        "--warmup",
                        "0.1",
                        "--concurrency",
                        "4",
                        "--quiet",
                        "--json",
                        json_path.c_str(),
                        "--fail-on-errors"};
  std::ostringstream out, err;
  ASSERT_EQ(LoadCommand(static_cast<int>(std::size(argv)), argv, out, err), 0)
      << err.str() << out.str();
  EXPECT_NE(out.str().find("hot-swap drill:"), std::string::npos);
  const Json j = Json::Parse(*io::ReadTextFile(json_path));
  EXPECT_EQ(j["errors"].AsNumber(), 0);
  EXPECT_GT(j["ok"].AsNumber(), 0);
  EXPECT_EQ(j["failed_requests"].AsNumber(), 0);
  EXPECT_GE(j["swap"]["swaps"].AsNumber(), 3);
  EXPECT_EQ(j["swap"]["swap_failures"].AsNumber(), 0);
  // Both versions decided some of the replies.
  EXPECT_GT(j["versions_seen"]["1"].AsNumber(), 0);
  EXPECT_GT(j["versions_seen"]["2"].AsNumber(), 0);
  // The drill alternates: 2 was active, so 1 came first, then 2, ...
  const Json& records = j["swap"]["records"];
  ASSERT_GE(records.size(), 2u);
  EXPECT_EQ(records[0]["version"].AsNumber(), 1);
  EXPECT_EQ(records[1]["version"].AsNumber(), 2);
  // The drill leaves the server following the highest version, as it found it.
  EXPECT_TRUE(server->WaitActive("dgn", 2));
}

TEST(SwapDrillTest, OneVersionIsReloadedWithZeroFailedRequests) {
  test_support::ScopedTempDir root("uavcr-simclient-models");
  ASSERT_TRUE(test_support::WriteRandomModel(root.path(), "dgn", 1, 3).ok());
  auto server = StartServer(root.path());
  ASSERT_TRUE(server);
  ASSERT_TRUE(server->WaitActive("dgn", 1));

  SwapDrillOptions options;
  options.every_s = 0.2;
  SwapDrill drill(server->admin_channel(), options);
  ASSERT_TRUE(drill.Start().ok());
  auto channels = MakeChannels(server->server().address(), 1, ChannelOptions{});
  ASSERT_TRUE(channels.ok());
  auto pool = BuildRequestPool(LoadMethod::kAdvisories, PoolOptions{});
  ASSERT_TRUE(pool.ok());
  LoadOptions load;
  load.concurrency = 4;
  load.duration_s = 1.0;
  load.warmup_s = 0.1;
  load.parse_responses = true;
  auto report = RunLoad(*channels, *pool, load);
  drill.Stop();
  ASSERT_TRUE(report.ok()) << report.status();
  const SwapDrillReport swaps = drill.report();
  EXPECT_GE(swaps.swaps, 2);
  EXPECT_EQ(swaps.failures, 0);
  for (const SwapRecord& r : swaps.records) {
    EXPECT_TRUE(r.reload);
    EXPECT_EQ(r.version, 1);
  }
  EXPECT_EQ(report->errors, 0);
  ASSERT_EQ(report->versions_seen.size(), 1u);
  EXPECT_EQ(report->versions_seen.begin()->first, 1);
  EXPECT_EQ(report->versions_seen.begin()->second, report->ok);
}

TEST(SwapDrillTest, AdminTokenIsSentAndAMissingOneIsReported) {
  test_support::ScopedTempDir root("uavcr-simclient-models");
  ASSERT_TRUE(test_support::WriteRandomModel(root.path(), "dgn", 1, 4).ok());
  const std::string token_file = (root.path() / "token").string();
  std::ofstream(token_file) << "s3cret\n";
  auto server = StartServer(root.path(), token_file);
  ASSERT_TRUE(server);

  SwapDrill without(server->admin_channel(), SwapDrillOptions{});
  const absl::Status refused = without.Start();
  EXPECT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("ListModels"), std::string::npos) << refused;

  auto token = ReadToken(token_file);
  ASSERT_TRUE(token.ok());
  SwapDrillOptions options;
  options.token = *token;
  options.every_s = 60.0;
  SwapDrill with(server->admin_channel(), options);
  ASSERT_TRUE(with.Start().ok());
  const SwapRecord r = with.SwapOnce();
  EXPECT_TRUE(r.ok) << r.error;
  with.Stop();
}

}  // namespace
}  // namespace uavcr::sim
