// The load generator against an in-process uavcr-server (no model: the mvp fallback decides).
#include "simclient/load_generator.h"

#include <gtest/gtest.h>

#include "io/text_file.h"
#include "simclient/channels.h"
#include "simclient/commands.h"
#include "simclient/request_pool.h"
#include "tests/support/json_lite.h"
#include "tests/support/server_harness.h"
#include "tests/support/temp_dir.h"
#include "tests/support/tls_certs.h"

namespace uavcr::sim {
namespace {

using test_support::Json;
using test_support::TestServer;

class LoadGeneratorTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto server = TestServer::Start(test_support::TestServerConfig());
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = server->release();
    ASSERT_TRUE(server_->WaitServing());
  }
  static void TearDownTestSuite() {
    delete server_;
    server_ = nullptr;
  }

  static std::vector<std::shared_ptr<grpc::Channel>> Channels(int k) {
    auto channels = MakeChannels(server_->server().address(), k, ChannelOptions{});
    EXPECT_TRUE(channels.ok()) << channels.status();
    EXPECT_TRUE(WaitConnected(*channels, server_->server().address(), 30.0).ok());
    return *channels;
  }

  static LoadOptions Short() {
    LoadOptions o;
    o.concurrency = 4;
    o.duration_s = 0.6;
    o.warmup_s = 0.1;
    o.deadline_ms = 20000;
    return o;
  }

  static void ExpectConsistent(const LoadReport& r) {
    EXPECT_EQ(r.requests, r.ok + r.errors);
    int64_t by_code = 0;
    for (const auto& [code, n] : r.errors_by_code) by_code += n;
    EXPECT_EQ(by_code, r.errors);
    EXPECT_EQ(r.latency.count(), static_cast<uint64_t>(r.requests));
    EXPECT_EQ(r.latency_ok.count(), static_cast<uint64_t>(r.ok));
    EXPECT_GE(r.sent_total, r.requests);
  }

  static TestServer* server_;
};
TestServer* LoadGeneratorTest::server_ = nullptr;

TEST_F(LoadGeneratorTest, AdvisoriesCountsAddUpAndInvalidRequestsAreCountedByCode) {
  PoolOptions p;
  p.uavs = 4;
  p.size = 20;
  p.invalid_every = 5;
  auto pool = BuildRequestPool(LoadMethod::kAdvisories, p);
  ASSERT_TRUE(pool.ok()) << pool.status();
  EXPECT_EQ(pool->invalid_requests, 4);
  LoadOptions o = Short();
  o.parse_responses = true;
  auto r = RunLoad(Channels(2), *pool, o);
  ASSERT_TRUE(r.ok()) << r.status();
  ExpectConsistent(*r);
  EXPECT_GT(r->ok, 0);
  EXPECT_GT(r->invalid_sent, 0);
  ASSERT_EQ(r->errors_by_code.size(), 1u);
  EXPECT_EQ(r->errors_by_code.at("INVALID_ARGUMENT"), r->invalid_sent);
  // Without a model the server's mvp fallback decided every valid request.
  EXPECT_EQ(r->policies_seen.size(), 1u);
  EXPECT_EQ(r->policies_seen.begin()->first, "mvp");
  EXPECT_EQ(r->policies_seen.begin()->second, r->ok);
  EXPECT_EQ(r->fallback_replies, r->ok);
  EXPECT_EQ(r->connections, 2);
}

TEST_F(LoadGeneratorTest, StreamReopensAfterAnInvalidMessageAndCountsIt) {
  PoolOptions p;
  p.uavs = 3;
  p.size = 10;
  p.invalid_every = 10;
  auto pool = BuildRequestPool(LoadMethod::kStream, p);
  ASSERT_TRUE(pool.ok());
  LoadOptions o = Short();
  o.deadline_ms = 50;  // shorter than the run: must not end the streams
  auto r = RunLoad(Channels(1), *pool, o);
  ASSERT_TRUE(r.ok()) << r.status();
  ExpectConsistent(*r);
  EXPECT_GT(r->ok, 0);
  ASSERT_EQ(r->errors_by_code.size(), 1u);
  EXPECT_EQ(r->errors_by_code.at("INVALID_ARGUMENT"), r->invalid_sent);
  EXPECT_GE(r->stream_restarts, r->invalid_sent);
}

TEST_F(LoadGeneratorTest, HealthAndDetectHaveNoErrors) {
  for (LoadMethod m : {LoadMethod::kHealth, LoadMethod::kDetect}) {
    PoolOptions p;
    p.uavs = 20;  // city mix for detect
    auto pool = BuildRequestPool(m, p);
    ASSERT_TRUE(pool.ok());
    auto r = RunLoad(Channels(1), *pool, Short());
    ASSERT_TRUE(r.ok()) << r.status();
    ExpectConsistent(*r);
    EXPECT_GT(r->ok, 0) << MethodName(m);
    EXPECT_EQ(r->errors, 0) << MethodName(m);
  }
}

TEST_F(LoadGeneratorTest, OpenLoopMeasuresExactlyTheScheduledRequests) {
  auto pool = BuildRequestPool(LoadMethod::kAdvisories, PoolOptions{});
  ASSERT_TRUE(pool.ok());
  LoadOptions o = Short();
  o.rps = 100.0;
  o.duration_s = 0.5;
  o.concurrency = 16;
  auto r = RunLoad(Channels(1), *pool, o);
  ASSERT_TRUE(r.ok()) << r.status();
  ExpectConsistent(*r);
  // Requests are due at i / rps; those due in [warm-up, warm-up + duration) are measured.
  EXPECT_EQ(r->requests, 50);
  EXPECT_EQ(r->errors, 0);
}

TEST_F(LoadGeneratorTest, RefusesBadOptions) {
  auto pool = BuildRequestPool(LoadMethod::kStream, PoolOptions{});
  ASSERT_TRUE(pool.ok());
  LoadOptions o = Short();
  o.rps = 10;
  EXPECT_FALSE(RunLoad(Channels(1), *pool, o).ok());
  o = Short();
  o.concurrency = 0;
  EXPECT_FALSE(RunLoad(Channels(1), *pool, o).ok());
  PoolOptions one;
  one.uavs = 1;
  EXPECT_FALSE(BuildRequestPool(LoadMethod::kAdvisories, one).ok());
}

TEST_F(LoadGeneratorTest, CommandWritesTheJsonReportWithTheHealthRatio) {
  test_support::ScopedTempDir dir("uavcr-simclient");
  const std::string json_path = (dir.path() / "load.json").string();
  const std::string target = server_->server().address();
  const char* argv[] = {"load",
                        "--target",
                        target.c_str(),
                        "--method",
                        "advisories",
                        "--uavs",
                        "4",
                        "--duration",
                        "0.5",
                        "--warmup",
                        "0.1",
                        "--concurrency",
                        "2",
                        "--connections",
                        "2",
                        "--invalid-every",
                        "7",
                        "--compare-health",
                        "--compare-rounds",
                        "3",
                        "--quiet",
                        "--json",
                        json_path.c_str()};
  std::ostringstream out, err;
  ASSERT_EQ(LoadCommand(static_cast<int>(std::size(argv)), argv, out, err), 0) << err.str();
  EXPECT_NE(out.str().find("latency histogram"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("advisories / health throughput"), std::string::npos);
  auto text = io::ReadTextFile(json_path);
  ASSERT_TRUE(text.ok());
  const Json j = Json::Parse(*text);
  EXPECT_EQ(j["method"].AsString(), "advisories");
  const double requests = j["requests"].AsNumber();
  EXPECT_GT(requests, 0);
  EXPECT_EQ(requests, j["ok"].AsNumber() + j["errors"].AsNumber());
  EXPECT_EQ(j["errors"].AsNumber(), j["errors_by_code"]["INVALID_ARGUMENT"].AsNumber());
  EXPECT_GT(j["rps"].AsNumber(), 0.0);
  for (const char* q : {"p50", "p90", "p99", "max"}) {
    EXPECT_GT(j["latency_ms"][q].AsNumber(), 0.0) << q;
  }
  EXPECT_LE(j["latency_ms"]["p50"].AsNumber(), j["latency_ms"]["p99"].AsNumber());
  EXPECT_LE(j["latency_ms"]["p99"].AsNumber(), j["latency_ms"]["max"].AsNumber());
  EXPECT_EQ(j["health"]["method"].AsString(), "health");
  EXPECT_EQ(j["health"]["errors"].AsNumber(), 0.0);
  // Three alternating rounds of 0.5 / 3 s each, added up on both sides.
  EXPECT_EQ(j["compare_rounds"].AsNumber(), 3);
  ASSERT_EQ(j["ratio_per_round"].size(), 3u);
  EXPECT_NEAR(j["duration_s"].AsNumber(), 0.5, 1e-9);
  EXPECT_NEAR(j["health"]["duration_s"].AsNumber(), 0.5, 1e-9);
  EXPECT_NEAR(j["rps"].AsNumber(), requests / 0.5, 1e-6 * requests);
  EXPECT_NEAR(j["ratio_to_health"].AsNumber(), j["rps"].AsNumber() / j["health"]["rps"].AsNumber(),
              1e-9);
  EXPECT_GT(j["ratio_to_health"].AsNumber(), 0.0);
  EXPECT_NE(out.str().find("3 alternating rounds"), std::string::npos) << out.str();
}

TEST(MergeLoadReportTest, CountsMapsAndHistogramsAddUp) {
  LoadReport a;
  a.method = "advisories";
  a.duration_s = 1.0;
  a.requests = 10;
  a.ok = 8;
  a.errors = 2;
  a.errors_by_code["INVALID_ARGUMENT"] = 2;
  a.versions_seen[1] = 8;
  a.latency.Record(1000000, 10);
  LoadReport b = a;
  b.duration_s = 3.0;
  b.requests = 30;
  b.ok = 29;
  b.errors = 1;
  b.errors_by_code = {{"UNAVAILABLE", 1}};
  b.versions_seen = {{2, 29}};
  b.latency = LatencyHistogram();
  b.latency.Record(4000000, 30);
  LoadReport total;
  MergeLoadReport(a, &total);
  MergeLoadReport(b, &total);
  EXPECT_EQ(total.method, "advisories");
  EXPECT_EQ(total.requests, 40);
  EXPECT_EQ(total.requests, total.ok + total.errors);
  EXPECT_EQ(total.errors_by_code["INVALID_ARGUMENT"], 2);
  EXPECT_EQ(total.errors_by_code["UNAVAILABLE"], 1);
  EXPECT_EQ(total.versions_seen[1], 8);
  EXPECT_EQ(total.versions_seen[2], 29);
  EXPECT_DOUBLE_EQ(total.duration_s, 4.0);
  EXPECT_DOUBLE_EQ(total.rps, 10.0);
  EXPECT_EQ(total.latency.count(), 40u);
  EXPECT_EQ(total.latency.max_ns(), 4000000u);
}

TEST_F(LoadGeneratorTest, CommandReportsAnUnreachableTarget) {
  const char* argv[] = {"load", "--target", "127.0.0.1:1",       "--duration",
                        "0.2",  "--quiet",  "--connect-timeout", "0.5"};
  std::ostringstream out, err;
  EXPECT_EQ(LoadCommand(static_cast<int>(std::size(argv)), argv, out, err), 1);
  EXPECT_NE(err.str().find("127.0.0.1:1"), std::string::npos) << err.str();
}

TEST(LoadTlsTest, MutualTlsWithTheClientCertificateAndRefusedWithout) {
  if (!test_support::HaveOpenssl()) GTEST_SKIP() << "no openssl to make certificates";
  test_support::ScopedTempDir dir("uavcr-simclient-tls");
  auto certs = test_support::MakeTestCertificates(dir.path());
  ASSERT_TRUE(certs.ok()) << certs.status();
  server::ServerConfig config = test_support::TestServerConfig();
  config.tls_cert = certs->server_cert.string();
  config.tls_key = certs->server_key.string();
  config.tls_client_ca = certs->ca_cert.string();
  auto server = TestServer::Start(config);
  ASSERT_TRUE(server.ok()) << server.status();
  const std::string target = (*server)->server().address();
  const std::string json_path = (dir.path() / "tls.json").string();
  const std::string ca = certs->ca_cert.string();
  const std::string cert = certs->client_cert.string();
  const std::string key = certs->client_key.string();

  const char* with[] = {"load",       "--target", target.c_str(),   "--method",   "health",
                        "--duration", "0.3",      "--warmup",       "0",          "--quiet",
                        "--tls-ca",   ca.c_str(), "--tls-cert",     cert.c_str(), "--tls-key",
                        key.c_str(),  "--json",   json_path.c_str()};
  std::ostringstream out, err;
  ASSERT_EQ(LoadCommand(static_cast<int>(std::size(with)), with, out, err), 0) << err.str();
  const Json j = Json::Parse(*io::ReadTextFile(json_path));
  EXPECT_GT(j["ok"].AsNumber(), 0);
  EXPECT_EQ(j["errors"].AsNumber(), 0);

  // Without a client certificate the server refuses the connection.
  const char* without[] = {"load",       "--target", target.c_str(), "--method",          "health",
                           "--duration", "0.3",      "--quiet",      "--connect-timeout", "2",
                           "--tls-ca",   ca.c_str()};
  EXPECT_EQ(LoadCommand(static_cast<int>(std::size(without)), without, out, err), 1);
  // A key without its certificate is a usage error named as such.
  const char* half[] = {"load", "--target", target.c_str(), "--tls-key", key.c_str(), "--quiet"};
  std::ostringstream err2;
  EXPECT_EQ(LoadCommand(static_cast<int>(std::size(half)), half, out, err2), 1);
  EXPECT_NE(err2.str().find("--tls-cert and --tls-key go together"), std::string::npos)
      << err2.str();
}

}  // namespace
}  // namespace uavcr::sim
