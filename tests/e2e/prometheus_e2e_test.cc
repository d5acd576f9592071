// End to end with a real Prometheus: the real uavcr-server binary and a real Prometheus
// server (Debian package `prometheus`) on loopback ports chosen at run time, Prometheus
// scraping the service every second and evaluating deploy/prometheus/alerts.yml. The test
// drives the request counter and reads it back through Prometheus' HTTP API; it also runs
// `promtool check metrics` on the service's /metrics text and checks that every metric the
// deployment files (alert rules, Grafana dashboard) use is exported.
//
// Skipped when prometheus or promtool is not installed.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "tests/support/http_get.h"
#include "tests/support/json_lite.h"
#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"
#include "tests/support/test_models.h"
#include "uavcr/v1/advisory_service.grpc.pb.h"

namespace uavcr {
namespace {

namespace fs = std::filesystem;
using test_support::ChildProcess;
using test_support::HttpGet;
using test_support::Json;
using test_support::ScopedTempDir;
using test_support::UrlEncode;

// Generous: the machine may be shared with parallel builds.
constexpr absl::Duration kStartTimeout = absl::Seconds(60);
constexpr absl::Duration kScrapeTimeout = absl::Seconds(90);

std::string FindInPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  for (const absl::string_view dir : absl::StrSplit(path ? path : "", ':')) {
    if (dir.empty()) continue;
    const fs::path candidate = fs::path(std::string(dir)) / name;
    if (access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  return "";
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A free loopback TCP port (bound, read back and released; the caller binds it next).
int FreePort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof(addr);
  int port = 0;
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0 &&
      getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0) {
    port = ntohs(addr.sin_port);
  }
  close(fd);
  return port;
}

// Two UAVs head-on 300 m apart near Barcelona: one conflict.
uavcr::v1::GetAdvisoriesRequest HeadOnRequest(bool valid) {
  uavcr::v1::GetAdvisoriesRequest request;
  request.set_request_id(valid ? "head-on" : "bad-speed");
  auto* a = request.mutable_snapshot()->add_uavs();
  a->set_id("A");
  a->set_latitude_deg(41.4);
  a->set_longitude_deg(2.15);
  a->set_altitude_m(100.0);
  a->set_track_deg(90.0);
  a->set_ground_speed_mps(valid ? 10.0 : -2.0);
  auto* b = request.mutable_snapshot()->add_uavs();
  b->set_id("B");
  b->set_latitude_deg(41.4);
  b->set_longitude_deg(2.1536);
  b->set_altitude_m(100.0);
  b->set_track_deg(270.0);
  b->set_ground_speed_mps(10.0);
  return request;
}

class PrometheusE2eTest : public ::testing::Test {
 protected:
  void SetUp() override {
    prometheus_ = FindInPath("prometheus");
    promtool_ = FindInPath("promtool");
    if (prometheus_.empty() || promtool_.empty()) {
      GTEST_SKIP() << "prometheus/promtool not installed (Debian package prometheus)";
    }
    const fs::path server_bin = fs::path(UAVCR_BINARY_DIR) / "bin" / "uavcr-server";
    ASSERT_TRUE(fs::exists(server_bin)) << server_bin << " is not built";
    dir_ = std::make_unique<ScopedTempDir>("uavcr-prom-e2e");
    // A small real model version, written as the trainer publishes one.
    ASSERT_TRUE(test_support::WriteRandomModel(dir_->path() / "models", "dgn", 1, 5).ok());

    const fs::path port_file = dir_->path() / "ports";
    absl::StatusOr<std::unique_ptr<ChildProcess>> server = ChildProcess::Spawn(
        {server_bin.string(), "--model-dir=" + (dir_->path() / "models").string(),
         "--listen=127.0.0.1:0", "--admin-listen=127.0.0.1:0", "--metrics-listen=127.0.0.1:0",
         "--poll-interval=1s", "--port-file=" + port_file.string()});
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = *std::move(server);
    const absl::Time deadline = absl::Now() + kStartTimeout;
    while (!fs::exists(port_file) && absl::Now() < deadline) {
      absl::SleepFor(absl::Milliseconds(50));
    }
    ASSERT_TRUE(fs::exists(port_file)) << "no port file; server log:\n" << server_->Stderr();
    for (const absl::string_view line : absl::StrSplit(ReadFile(port_file), '\n')) {
      const std::vector<std::string> kv = absl::StrSplit(line, absl::MaxSplits('=', 1));
      if (kv.size() == 2) ports_[kv[0]] = kv[1];
    }
    ASSERT_TRUE(ports_.count("listen") && ports_.count("metrics")) << ReadFile(port_file);
    const std::string metrics = ports_["metrics"];
    metrics_port_ = std::stoi(metrics.substr(metrics.rfind(':') + 1));

    channel_ = grpc::CreateChannel(ports_["listen"], grpc::InsecureChannelCredentials());
    ASSERT_NO_FATAL_FAILURE(WaitServing());
  }

  void TearDown() override {
    if (prometheus_process_) {
      prometheus_process_->Signal(SIGTERM);
      prometheus_process_->Wait(absl::Seconds(10));
    }
    if (server_) {
      server_->Signal(SIGTERM);
      const std::optional<int> status = server_->Wait(absl::Seconds(20));
      EXPECT_TRUE(status && WIFEXITED(*status) && WEXITSTATUS(*status) == 0)
          << "server did not exit 0 on SIGTERM; log:\n"
          << server_->Stderr();
    }
  }

  void WaitServing() {
    auto health = grpc::health::v1::Health::NewStub(channel_);
    const absl::Time deadline = absl::Now() + kStartTimeout;
    while (absl::Now() < deadline) {
      grpc::ClientContext ctx;
      ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(2));
      grpc::health::v1::HealthCheckRequest request;
      grpc::health::v1::HealthCheckResponse response;
      if (health->Check(&ctx, request, &response).ok() &&
          response.status() == grpc::health::v1::HealthCheckResponse::SERVING) {
        return;
      }
      absl::SleepFor(absl::Milliseconds(100));
    }
    FAIL() << "server never SERVING; log:\n" << server_->Stderr();
  }

  // Starts Prometheus scraping the server every second, with the deployment's alert rules.
  void StartPrometheus() {
    const fs::path alerts = fs::path(UAVCR_SOURCE_DIR) / "deploy" / "prometheus" / "alerts.yml";
    prometheus_port_ = FreePort();
    ASSERT_GT(prometheus_port_, 0);
    const fs::path config = dir_->path() / "prometheus.yml";
    std::ofstream(config) << "global:\n"
                          << "  scrape_interval: 1s\n"
                          << "  scrape_timeout: 900ms\n"
                          << "  evaluation_interval: 1s\n"
                          << "rule_files:\n"
                          << "  - " << alerts.string() << "\n"
                          << "scrape_configs:\n"
                          << "  - job_name: uavcr\n"
                          << "    static_configs:\n"
                          << "      - targets: ['127.0.0.1:" << metrics_port_ << "']\n";
    absl::StatusOr<std::unique_ptr<ChildProcess>> prometheus = ChildProcess::Spawn(
        {prometheus_, "--config.file=" + config.string(),
         "--storage.tsdb.path=" + (dir_->path() / "tsdb").string(),
         "--web.listen-address=127.0.0.1:" + std::to_string(prometheus_port_), "--log.level=warn"});
    ASSERT_TRUE(prometheus.ok()) << prometheus.status();
    prometheus_process_ = *std::move(prometheus);
    const absl::Time deadline = absl::Now() + kStartTimeout;
    while (absl::Now() < deadline) {
      absl::StatusOr<test_support::HttpResponse> ready =
          HttpGet("127.0.0.1", prometheus_port_, "/-/ready", absl::Seconds(2));
      if (ready.ok() && ready->status == 200) return;
      absl::SleepFor(absl::Milliseconds(200));
    }
    FAIL() << "Prometheus not ready; log:\n" << prometheus_process_->Stderr();
  }

  // Instant query: the result vector, or nullopt when the API call failed.
  std::optional<Json> Query(const std::string& promql) {
    absl::StatusOr<test_support::HttpResponse> r =
        HttpGet("127.0.0.1", prometheus_port_, "/api/v1/query?query=" + UrlEncode(promql));
    if (!r.ok() || r->status != 200) return std::nullopt;
    Json json = Json::Parse(r->body);
    if (json["status"].AsString() != "success") return std::nullopt;
    return json["data"]["result"];
  }

  // The value of a query whose result is a single sample, once `accept` holds for it.
  std::optional<double> WaitForValue(const std::string& promql,
                                     const std::function<bool(double)>& accept) {
    const absl::Time deadline = absl::Now() + kScrapeTimeout;
    std::optional<double> last;
    while (absl::Now() < deadline) {
      if (std::optional<Json> result = Query(promql); result && result->AsArray().size() == 1) {
        double v = 0;
        if (absl::SimpleAtod((*result).AsArray()[0]["value"].AsArray()[1].AsString(), &v)) {
          last = v;
          if (accept(v)) return v;
        }
      }
      absl::SleepFor(absl::Milliseconds(250));
    }
    ADD_FAILURE() << "query " << promql << " never satisfied; last value "
                  << (last ? std::to_string(*last) : "none") << "; Prometheus log:\n"
                  << prometheus_process_->Stderr();
    return last;
  }

  grpc::Status SendAdvisories(bool valid) {
    auto stub = uavcr::v1::ResolutionAdvisory::NewStub(channel_);
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    uavcr::v1::GetAdvisoriesResponse response;
    return stub->GetAdvisories(&ctx, HeadOnRequest(valid), &response);
  }

  std::string prometheus_;
  std::string promtool_;
  std::unique_ptr<ScopedTempDir> dir_;
  std::unique_ptr<ChildProcess> server_;
  std::unique_ptr<ChildProcess> prometheus_process_;
  std::map<std::string, std::string> ports_;
  int metrics_port_ = 0;
  int prometheus_port_ = 0;
  std::shared_ptr<grpc::Channel> channel_;
};

TEST_F(PrometheusE2eTest, PrometheusSeesTheRequestCounterTheTestDrove) {
  ASSERT_NO_FATAL_FAILURE(StartPrometheus());
  const std::string ok =
      "sum(uavcr_requests_total{job=\"uavcr\",method=\"GetAdvisories\",code=\"OK\"})";
  const std::string bad =
      "sum(uavcr_requests_total{job=\"uavcr\",method=\"GetAdvisories\",code=\"INVALID_ARGUMENT\"})";
  // Scraped once at zero before any request: the series exist from the start.
  ASSERT_EQ(WaitForValue("up{job=\"uavcr\"}", [](double v) { return v == 1.0; }), 1.0);
  ASSERT_EQ(WaitForValue(ok, [](double v) { return v == 0.0; }), 0.0);

  constexpr int kOk = 7;
  constexpr int kBad = 2;
  for (int i = 0; i < kOk; ++i) ASSERT_TRUE(SendAdvisories(true).ok());
  for (int i = 0; i < kBad; ++i) {
    EXPECT_EQ(SendAdvisories(false).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  }

  EXPECT_EQ(WaitForValue(ok, [](double v) { return v >= kOk; }), kOk);
  EXPECT_EQ(WaitForValue(bad, [](double v) { return v >= kBad; }), kBad);
  // The active model, as the dashboards and the version-skew alert read it.
  EXPECT_EQ(WaitForValue("uavcr_model_info{job=\"uavcr\",name=\"dgn\",version=\"1\"}",
                         [](double v) { return v == 1.0; }),
            1.0);
  EXPECT_EQ(WaitForValue("uavcr_serving{job=\"uavcr\"}", [](double v) { return v == 1.0; }), 1.0);
  // The recording rules of alerts.yml evaluate on the real series: the request rate rose and
  // no server-side error happened (INVALID_ARGUMENT is the caller's).
  EXPECT_TRUE(WaitForValue("sum(uavcr:requests:rate5m{method=\"GetAdvisories\",code=\"OK\"})",
                           [](double v) { return v > 0.0; })
                  .has_value());
  EXPECT_EQ(WaitForValue("uavcr:request_errors:ratio_rate5m", [](double v) { return v == 0.0; }),
            0.0);
  EXPECT_TRUE(
      WaitForValue("uavcr:request_duration_seconds:p99_5m{method=\"GetAdvisories\"}", [](double v) {
        return v > 0.0 && v < 10.0;
      }).has_value());
}

TEST_F(PrometheusE2eTest, MetricsPassPromtoolAndExportEveryNameTheDeployFilesUse) {
  ASSERT_TRUE(SendAdvisories(true).ok());
  absl::StatusOr<test_support::HttpResponse> metrics =
      HttpGet("127.0.0.1", metrics_port_, "/metrics");
  ASSERT_TRUE(metrics.ok()) << metrics.status();
  ASSERT_EQ(metrics->status, 200);
  const fs::path text = dir_->path() / "metrics.txt";
  std::ofstream(text) << metrics->body;

  const std::string command = absl::StrCat(promtool_, " check metrics < ", text.string(), " 2>&1");
  FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string lint;
  char buffer[4096];
  while (size_t n = fread(buffer, 1, sizeof(buffer), pipe)) lint.append(buffer, n);
  const int status = pclose(pipe);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "promtool check metrics:\n" << lint;
  EXPECT_EQ(lint, "") << "promtool check metrics:\n" << lint;

  // Families the service exports ("# TYPE name type").
  std::map<std::string, std::string> families;
  for (const absl::string_view line : absl::StrSplit(metrics->body, '\n')) {
    const std::vector<std::string> w = absl::StrSplit(line, ' ', absl::SkipEmpty());
    if (w.size() == 4 && w[0] == "#" && w[1] == "TYPE") families[w[2]] = w[3];
  }
  auto exported = [&](const std::string& name) {
    if (families.count(name)) return true;
    for (const char* suffix : {"_bucket", "_sum", "_count"}) {
      if (absl::EndsWith(name, suffix)) {
        const std::string base = name.substr(0, name.size() - std::strlen(suffix));
        if (families.count(base) && families[base] == "histogram") return true;
      }
    }
    return false;
  };
  // Every uavcr_ metric the alert rules and the dashboard use (recording rules, which have a
  // colon, are not metrics of the service).
  const std::regex metric_name("uavcr_[a-z_]+");
  for (const fs::path& file :
       {fs::path(UAVCR_SOURCE_DIR) / "deploy/prometheus/alerts.yml",
        fs::path(UAVCR_SOURCE_DIR) / "deploy/grafana/dashboards/uavcr.json"}) {
    const std::string content = ReadFile(file);
    ASSERT_FALSE(content.empty()) << file;
    std::set<std::string> used;
    for (auto it = std::sregex_iterator(content.begin(), content.end(), metric_name);
         it != std::sregex_iterator(); ++it) {
      used.insert(it->str());
    }
    EXPECT_GE(used.size(), 5u) << file;
    for (const std::string& name : used) {
      EXPECT_TRUE(exported(name)) << file.filename() << " uses " << name
                                  << ", which /metrics does not export";
    }
  }
}

}  // namespace
}  // namespace uavcr
