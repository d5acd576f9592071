// /metrics as Prometheus scrapes it: the names, the counts a known sequence of requests
// gives, and `promtool check metrics` when promtool is installed.
#include "server/metrics.h"

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <set>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "server/status_util.h"
#include "tests/support/http_get.h"
#include "tests/support/server_harness.h"
#include "tests/support/temp_dir.h"
#include "tests/support/test_models.h"

namespace uavcr {
namespace {

using test_support::ContextWithDeadline;
using test_support::FourUavRequest;
using test_support::SeriesKey;
using test_support::TestServer;
using test_support::TestServerConfig;

std::string Requests(const char* method, const char* code) {
  return SeriesKey("uavcr_requests_total", {{"method", method}, {"code", code}});
}

class MetricsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto s = TestServer::Start(TestServerConfig());
    ASSERT_TRUE(s.ok()) << s.status();
    server_ = *std::move(s);
    ASSERT_TRUE(server_->WaitServing());
    ASSERT_GT(server_->server().metrics_port(), 0);
  }
  std::string Scrape() {
    auto text = test_support::ScrapeMetrics(server_->server().metrics_port());
    EXPECT_TRUE(text.ok()) << text.status();
    return text.ok() ? *text : "";
  }
  std::unique_ptr<TestServer> server_;
};

TEST_F(MetricsTest, EveryNamedSeriesExistsFromTheStart) {
  const auto m = test_support::ParsePrometheusText(Scrape());
  for (const char* method : {"GetAdvisories", "StreamAdvisories", "DetectConflicts"}) {
    for (int c = 0; c < server::kNumStatusCodes; ++c) {
      const std::string code(server::StatusCodeName(static_cast<grpc::StatusCode>(c)));
      EXPECT_EQ(m.count(Requests(method, code.c_str())), 1u) << method << " " << code;
    }
    EXPECT_EQ(m.at(SeriesKey("uavcr_request_duration_seconds_count", {{"method", method}})), 0);
  }
  for (const char* stage : {"validate", "detect", "policy", "shield"}) {
    EXPECT_EQ(m.at(SeriesKey("uavcr_stage_duration_seconds_count", {{"stage", stage}})), 0);
  }
  for (const char* name : {"uavcr_snapshot_uavs_count", "uavcr_snapshot_conflicts_count",
                           "uavcr_model_swaps_total", "uavcr_model_refused_loads_total",
                           "uavcr_fallback_decisions_total", "uavcr_inflight_requests",
                           "uavcr_shield_overrides_total",
                           "uavcr_unresolvable_components_total", "uavcr_resumes_total",
                           "uavcr_shield_overlapped_total"}) {
    EXPECT_EQ(m.at(name), 0.0) << name;
  }
  EXPECT_EQ(m.at("uavcr_serving"), 1.0);
  // No model root configured: the fallback is the operator's choice, nothing to warn of.
  EXPECT_EQ(m.at("uavcr_model_root_usable"), 1.0);
  // No model: no info series.
  for (const auto& [key, value] : m) EXPECT_NE(key.rfind("uavcr_model_info", 0), 0u) << key;
  // Explicit latency buckets from 100 us to 1 s.
  EXPECT_EQ(m.count(SeriesKey("uavcr_request_duration_seconds_bucket",
                              {{"method", "GetAdvisories"}, {"le", "0.0001"}})),
            1u);
  EXPECT_EQ(m.count(SeriesKey("uavcr_request_duration_seconds_bucket",
                              {{"method", "GetAdvisories"}, {"le", "1"}})),
            1u);
}

TEST_F(MetricsTest, CountsFollowTheRequests) {
  auto stub = server_->Advisory();
  uavcr::v1::GetAdvisoriesResponse r;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(stub->GetAdvisories(ContextWithDeadline().get(), FourUavRequest(), &r).ok());
  }
  auto bad = FourUavRequest();
  bad.mutable_snapshot()->mutable_uavs(0)->set_latitude_deg(123);
  for (int i = 0; i < 2; ++i) {
    EXPECT_FALSE(stub->GetAdvisories(ContextWithDeadline().get(), bad, &r).ok());
  }
  uavcr::v1::DetectConflictsRequest d;
  *d.mutable_snapshot() = FourUavRequest().snapshot();
  uavcr::v1::DetectConflictsResponse dr;
  ASSERT_TRUE(stub->DetectConflicts(ContextWithDeadline().get(), d, &dr).ok());
  {
    auto ctx = ContextWithDeadline();
    auto stream = stub->StreamAdvisories(ctx.get());
    for (int i = 0; i < 2; ++i) {
      ASSERT_TRUE(stream->Write(FourUavRequest()));
      ASSERT_TRUE(stream->Read(&r));
    }
    stream->WritesDone();
    ASSERT_TRUE(stream->Finish().ok());
  }
  const auto m = test_support::ParsePrometheusText(Scrape());
  EXPECT_EQ(m.at(Requests("GetAdvisories", "OK")), 3);
  EXPECT_EQ(m.at(Requests("GetAdvisories", "INVALID_ARGUMENT")), 2);
  EXPECT_EQ(m.at(Requests("DetectConflicts", "OK")), 1);
  EXPECT_EQ(m.at(Requests("StreamAdvisories", "OK")), 2);
  EXPECT_EQ(m.at(SeriesKey("uavcr_request_duration_seconds_count", {{"method", "GetAdvisories"}})),
            5);
  // Stages of the requests that got past validation: 3 + 1 + 2 validate/detect, 3 + 2 policy.
  EXPECT_EQ(m.at(SeriesKey("uavcr_stage_duration_seconds_count", {{"stage", "validate"}})), 6);
  EXPECT_EQ(m.at(SeriesKey("uavcr_stage_duration_seconds_count", {{"stage", "detect"}})), 6);
  EXPECT_EQ(m.at(SeriesKey("uavcr_stage_duration_seconds_count", {{"stage", "policy"}})), 5);
  // The shield is on by default: it checked every decision.
  EXPECT_EQ(m.at(SeriesKey("uavcr_stage_duration_seconds_count", {{"stage", "shield"}})), 5);
  EXPECT_EQ(m.at("uavcr_snapshot_uavs_count"), 6);
  EXPECT_EQ(m.at("uavcr_snapshot_uavs_sum"), 24);
  EXPECT_EQ(m.at("uavcr_snapshot_conflicts_sum"), 36);  // 6 conflicts each
  EXPECT_EQ(m.at(SeriesKey("uavcr_snapshot_conflicts_bucket", {{"le", "4"}})), 0);
  EXPECT_EQ(m.at(SeriesKey("uavcr_snapshot_conflicts_bucket", {{"le", "8"}})), 6);
  EXPECT_EQ(m.at("uavcr_fallback_decisions_total"), 5);  // no model: mvp decided
  EXPECT_EQ(m.at("uavcr_inflight_requests"), 0);
}

TEST_F(MetricsTest, ShieldOverridesAndUnresolvableComponentsAreCounted) {
  auto stub = server_->Advisory();
  const auto before = test_support::ParsePrometheusText(Scrape());
  // "none" holds the two head-on pairs: the shield turns them.
  auto req = FourUavRequest();
  req.mutable_options()->set_policy("none");
  uavcr::v1::GetAdvisoriesResponse r;
  ASSERT_TRUE(stub->GetAdvisories(ContextWithDeadline().get(), req, &r).ok());
  int changed = 0;
  for (const auto& a : r.advisories()) changed += a.shield_changed();
  ASSERT_GT(changed, 0);
  const int unresolvable = r.unresolvable_components();
  // Unshielded on request: nothing counted, no shield stage.
  req.mutable_options()->set_shield(uavcr::v1::SHIELD_MODE_OFF);
  ASSERT_TRUE(stub->GetAdvisories(ContextWithDeadline().get(), req, &r).ok());
  const auto after = test_support::ParsePrometheusText(Scrape());
  const std::string stage = SeriesKey("uavcr_stage_duration_seconds_count", {{"stage", "shield"}});
  EXPECT_EQ(after.at(stage) - before.at(stage), 1);
  EXPECT_EQ(after.at("uavcr_shield_overrides_total") - before.at("uavcr_shield_overrides_total"),
            changed);
  EXPECT_EQ(after.at("uavcr_unresolvable_components_total") -
                before.at("uavcr_unresolvable_components_total"),
            unresolvable);
}

TEST_F(MetricsTest, NoLabelCarriesAUavOrRequestIdentity) {
  auto stub = server_->Advisory();
  uavcr::v1::GetAdvisoriesResponse r;
  ASSERT_TRUE(stub->GetAdvisories(ContextWithDeadline().get(), FourUavRequest("rid-77"), &r).ok());
  const std::string text = Scrape();
  const std::regex label("([a-z_]+)=\"");
  std::set<std::string> names;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), label);
       it != std::sregex_iterator(); ++it) {
    names.insert((*it)[1]);
  }
  for (const std::string& n : names) {
    EXPECT_TRUE(n == "code" || n == "le" || n == "method" || n == "stage" || n == "name" ||
                n == "version")
        << "unexpected label " << n;
  }
  EXPECT_EQ(text.find("rid-77"), std::string::npos);
  EXPECT_EQ(text.find("\"A\""), std::string::npos);
}

TEST_F(MetricsTest, EveryFamilyIsAUavcrMetricAndOnlyMetricsIsServed) {
  const std::string text = Scrape();
  int families = 0;
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    if (!absl::StartsWith(line, "# TYPE ")) continue;
    ++families;
    EXPECT_TRUE(absl::StartsWith(line, "# TYPE uavcr_")) << line;
  }
  EXPECT_EQ(families, 15);  // the 16 of server/metrics.h but uavcr_model_info: no model
  auto other = test_support::HttpGet("127.0.0.1", server_->server().metrics_port(), "/");
  ASSERT_TRUE(other.ok()) << other.status();
  EXPECT_EQ(other->status, 404);
  auto with_query =
      test_support::HttpGet("127.0.0.1", server_->server().metrics_port(), "/metrics?x=1");
  ASSERT_TRUE(with_query.ok());
  EXPECT_EQ(with_query->status, 200);
  EXPECT_NE(with_query->headers.find("text/plain; version=0.0.4"), std::string::npos);
}

TEST_F(MetricsTest, PromtoolFindsNothingToComplainAbout) {
  if (std::system("command -v promtool >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "promtool is not on PATH (Debian package prometheus)";
  }
  auto stub = server_->Advisory();
  uavcr::v1::GetAdvisoriesResponse r;
  ASSERT_TRUE(stub->GetAdvisories(ContextWithDeadline().get(), FourUavRequest(), &r).ok());
  test_support::ScopedTempDir dir;
  const auto file = dir.path() / "metrics.txt";
  std::ofstream(file) << Scrape();
  const std::string command = absl::StrCat("promtool check metrics < '", file.string(), "' 2>&1");
  FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof(buf), pipe)) out.append(buf, n);
  const int status = pclose(pipe);
  EXPECT_EQ(status, 0) << out;
  EXPECT_EQ(out, "");
}

TEST(ModelMetrics, TheActiveModelIsAnInfoSeries) {
  test_support::ScopedTempDir dir;
  ASSERT_TRUE(test_support::WriteRandomModel(dir.path() / "m", "dgn", 3, 9).ok());
  auto s = TestServer::Start(TestServerConfig((dir.path() / "m").string()));
  ASSERT_TRUE(s.ok()) << s.status();
  ASSERT_TRUE((*s)->WaitServing());
  uavcr::v1::GetAdvisoriesResponse r;
  ASSERT_TRUE(
      (*s)->Advisory()->GetAdvisories(ContextWithDeadline().get(), FourUavRequest(), &r).ok());
  const auto text = test_support::ScrapeMetrics((*s)->server().metrics_port());
  ASSERT_TRUE(text.ok());
  const auto m = test_support::ParsePrometheusText(*text);
  EXPECT_EQ(m.at(SeriesKey("uavcr_model_info", {{"name", "dgn"}, {"version", "3"}})), 1);
  EXPECT_EQ(m.at("uavcr_model_swaps_total"), 1);
  EXPECT_EQ(m.at("uavcr_fallback_decisions_total"), 0);
}

}  // namespace
}  // namespace uavcr
