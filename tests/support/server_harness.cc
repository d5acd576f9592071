#include "tests/support/server_harness.h"

#include <chrono>
#include <cstdlib>
#include <limits>
#include <thread>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/time/clock.h"
#include "server/log.h"
#include "tests/support/http_get.h"

namespace uavcr::test_support {
namespace {

// Test output stays readable: the server logs warnings and errors only, unless
// UAVCR_TEST_LOG_LEVEL says otherwise (e.g. info, debug).
const bool kLogLevelSet = [] {
  const char* env = std::getenv("UAVCR_TEST_LOG_LEVEL");
  const auto level = server::ParseLogLevel(env != nullptr ? env : "warn");
  server::SetLogLevel(level.value_or(server::LogLevel::kWarn));
  return true;
}();

}  // namespace

bool WaitFor(const std::function<bool()>& done, absl::Duration timeout) {
  const absl::Time deadline = absl::Now() + timeout;
  while (true) {
    if (done()) return true;
    if (absl::Now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

server::ServerConfig TestServerConfig(const std::string& model_dir) {
  server::ServerConfig c;
  c.model_dir = model_dir;
  c.listen = "127.0.0.1:0";
  c.admin_listen = "127.0.0.1:0";
  c.metrics_listen = "127.0.0.1:0";
  c.poll_interval = absl::Milliseconds(50);
  c.drain_deadline = absl::Seconds(5);
  return c;
}

absl::StatusOr<std::unique_ptr<TestServer>> TestServer::Start(server::ServerConfig config) {
  server::Server::Options options;
  options.config = std::move(config);
  return Start(std::move(options));
}

absl::StatusOr<std::unique_ptr<TestServer>> TestServer::Start(server::Server::Options options) {
  const bool tls = !options.config.tls_cert.empty();
  absl::StatusOr<std::unique_ptr<server::Server>> s = server::Server::Start(std::move(options));
  if (!s.ok()) return s.status();
  auto t = std::unique_ptr<TestServer>(new TestServer());
  t->server_ = *std::move(s);
  if (!tls) {
    t->channel_ = grpc::CreateChannel(t->server_->address(), grpc::InsecureChannelCredentials());
    if (t->server_->admin_port() > 0) {
      t->admin_channel_ =
          grpc::CreateChannel(t->server_->admin_address(), grpc::InsecureChannelCredentials());
    }
  }
  return t;
}

TestServer::~TestServer() {
  if (server_) server_->Shutdown(absl::Seconds(5));
}

std::unique_ptr<uavcr::v1::ResolutionAdvisory::Stub> TestServer::Advisory() const {
  return uavcr::v1::ResolutionAdvisory::NewStub(channel_);
}

std::unique_ptr<uavcr::v1::ModelAdmin::Stub> TestServer::Admin() const {
  return uavcr::v1::ModelAdmin::NewStub(admin_channel_);
}

bool TestServer::WaitServing(absl::Duration timeout) const {
  return WaitFor(
      [this] {
        auto s = CheckHealth(channel_);
        return s.ok() && *s == grpc::health::v1::HealthCheckResponse::SERVING;
      },
      timeout);
}

bool TestServer::WaitActive(const std::string& name, int64_t version, absl::Duration timeout) {
  return WaitFor(
      [&] {
        auto active = server_->registry().Active();
        return active && active->id.name == name && active->id.version == version;
      },
      timeout);
}

absl::StatusOr<grpc::health::v1::HealthCheckResponse::ServingStatus> CheckHealth(
    const std::shared_ptr<grpc::Channel>& channel, const std::string& service) {
  auto stub = grpc::health::v1::Health::NewStub(channel);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  grpc::health::v1::HealthCheckRequest request;
  request.set_service(service);
  grpc::health::v1::HealthCheckResponse response;
  const grpc::Status st = stub->Check(&ctx, request, &response);
  if (!st.ok()) {
    return absl::Status(static_cast<absl::StatusCode>(st.error_code()), st.error_message());
  }
  return response.status();
}

std::unique_ptr<grpc::ClientContext> ContextWithDeadline(absl::Duration timeout) {
  auto ctx = std::make_unique<grpc::ClientContext>();
  ctx->set_deadline(absl::ToChronoTime(absl::Now() + timeout));
  return ctx;
}

uavcr::v1::TrafficSnapshot SnapshotAround(const GeoPoint& origin,
                                          const std::vector<LocalUav>& uavs) {
  const LocalFrame frame(origin);
  uavcr::v1::TrafficSnapshot snapshot;
  for (const LocalUav& u : uavs) {
    const GeoPoint g = frame.ToGeo(LocalPoint{u.east_m, u.north_m, u.alt_m});
    uavcr::v1::UavState* s = snapshot.add_uavs();
    s->set_id(u.id);
    s->set_latitude_deg(g.lat_deg);
    s->set_longitude_deg(g.lon_deg);
    s->set_altitude_m(u.alt_m);
    s->set_track_deg(u.track_deg);
    s->set_ground_speed_mps(u.speed_mps);
  }
  return snapshot;
}

uavcr::v1::GetAdvisoriesRequest FourUavRequest(const std::string& request_id) {
  uavcr::v1::GetAdvisoriesRequest r;
  r.set_request_id(request_id);
  // 150 m from the centre at 10 m/s: each head-on pair closes at 20 m/s from 300 m (LoS
  // after 3 s); the perpendicular neighbours are 212 m apart (already in LoS).
  *r.mutable_snapshot() = SnapshotAround(GeoPoint{41.4, 2.15, 0.0}, {{"A", -150, 0, 100, 90, 10},
                                                                     {"B", 150, 0, 100, 270, 10},
                                                                     {"C", 0, -150, 100, 0, 10},
                                                                     {"D", 0, 150, 100, 180, 10}});
  return r;
}

uavcr::v1::GetAdvisoriesRequest QuietRequest() {
  uavcr::v1::GetAdvisoriesRequest r;
  r.set_request_id("quiet");
  *r.mutable_snapshot() = SnapshotAround(
      GeoPoint{41.4, 2.15, 0.0}, {{"Q1", -2500, 0, 100, 270, 10}, {"Q2", 2500, 0, 100, 90, 10}});
  return r;
}

std::string SeriesKey(const std::string& name, const std::map<std::string, std::string>& labels) {
  if (labels.empty()) return name;
  std::string key = name + "{";
  bool first = true;
  for (const auto& [k, v] : labels) {
    absl::StrAppend(&key, first ? "" : ",", k, "=\"", v, "\"");
    first = false;
  }
  return key + "}";
}

std::map<std::string, double> ParsePrometheusText(const std::string& text) {
  std::map<std::string, double> out;
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    if (line.empty() || line[0] == '#') continue;
    std::string name;
    std::map<std::string, std::string> labels;
    absl::string_view rest;
    const size_t brace = line.find('{');
    const size_t space = line.find(' ');
    if (brace != absl::string_view::npos && brace < space) {
      name = std::string(line.substr(0, brace));
      const size_t close = line.find('}', brace);
      if (close == absl::string_view::npos) continue;
      // Label values in our metrics hold no quotes or commas (names, versions, codes).
      for (absl::string_view pair :
           absl::StrSplit(line.substr(brace + 1, close - brace - 1), ',', absl::SkipEmpty())) {
        const size_t eq = pair.find('=');
        if (eq == absl::string_view::npos || pair.size() < eq + 3) continue;
        labels[std::string(pair.substr(0, eq))] =
            std::string(pair.substr(eq + 2, pair.size() - eq - 3));
      }
      rest = line.substr(close + 1);
    } else {
      if (space == absl::string_view::npos) continue;
      name = std::string(line.substr(0, space));
      rest = line.substr(space);
    }
    rest = absl::StripLeadingAsciiWhitespace(rest);
    if (const size_t ts = rest.find(' '); ts != absl::string_view::npos) rest = rest.substr(0, ts);
    double v = 0;
    if (rest == "+Inf") {
      v = std::numeric_limits<double>::infinity();
    } else if (!absl::SimpleAtod(rest, &v)) {
      continue;
    }
    out[SeriesKey(name, labels)] = v;
  }
  return out;
}

absl::StatusOr<std::string> ScrapeMetrics(int port) {
  absl::StatusOr<test_support::HttpResponse> r =
      test_support::HttpGet("127.0.0.1", port, "/metrics", absl::Seconds(20));
  if (!r.ok()) return r.status();
  if (r->status != 200) return absl::InternalError(absl::StrCat("HTTP ", r->status));
  return r->body;
}

}  // namespace uavcr::test_support
