// An in-process uavcr-server for tests (tests/server, and any suite that needs a live
// service): every port on 127.0.0.1:0, read back after binding, so suites run in parallel.
// Plus the clients and helpers those tests share: channels and stubs, a health check, a
// traffic builder in a local frame, a Prometheus text parser and a polling wait.
#ifndef UAVCR_TESTS_SUPPORT_SERVER_HARNESS_H_
#define UAVCR_TESTS_SUPPORT_SERVER_HARNESS_H_

#include <grpcpp/grpcpp.h>

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "core/geodesy.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "server/config.h"
#include "server/server.h"
#include "uavcr/v1/admin_service.grpc.pb.h"
#include "uavcr/v1/advisory_service.grpc.pb.h"

namespace uavcr::test_support {

// Generous: the test machine may be shared with parallel builds.
inline constexpr absl::Duration kTestWait = absl::Seconds(60);

// Polls `done` (every few milliseconds) until it holds or `timeout` passes.
bool WaitFor(const std::function<bool()>& done, absl::Duration timeout = kTestWait);

// A config with every port on 127.0.0.1:0, a 50 ms model poll and `model_dir`.
server::ServerConfig TestServerConfig(const std::string& model_dir = "");

class TestServer {
 public:
  static absl::StatusOr<std::unique_ptr<TestServer>> Start(server::Server::Options options);
  static absl::StatusOr<std::unique_ptr<TestServer>> Start(server::ServerConfig config);
  ~TestServer();

  server::Server& server() { return *server_; }
  std::shared_ptr<grpc::Channel> channel() const { return channel_; }
  std::shared_ptr<grpc::Channel> admin_channel() const { return admin_channel_; }
  std::unique_ptr<uavcr::v1::ResolutionAdvisory::Stub> Advisory() const;
  std::unique_ptr<uavcr::v1::ModelAdmin::Stub> Admin() const;

  // Waits until health says SERVING (true) or the wait ends (false).
  bool WaitServing(absl::Duration timeout = kTestWait) const;
  // Waits until the active model is name/version.
  bool WaitActive(const std::string& name, int64_t version, absl::Duration timeout = kTestWait);

 private:
  std::unique_ptr<server::Server> server_;
  std::shared_ptr<grpc::Channel> channel_;
  std::shared_ptr<grpc::Channel> admin_channel_;
};

// grpc.health.v1.Health/Check of `service` ("" = the server).
absl::StatusOr<grpc::health::v1::HealthCheckResponse::ServingStatus> CheckHealth(
    const std::shared_ptr<grpc::Channel>& channel, const std::string& service = "");

// A client context with a deadline `timeout` from now.
std::unique_ptr<grpc::ClientContext> ContextWithDeadline(absl::Duration timeout = kTestWait);

// One UAV in a local east/north frame, for building snapshots.
struct LocalUav {
  std::string id;
  double east_m = 0.0;
  double north_m = 0.0;
  double alt_m = 100.0;
  double track_deg = 0.0;  // true track at the UAV (the frame's grid near the origin)
  double speed_mps = 10.0;
};

// A snapshot of `uavs` placed around `origin` (WGS84 from the local frame).
uavcr::v1::TrafficSnapshot SnapshotAround(const GeoPoint& origin,
                                          const std::vector<LocalUav>& uavs);

// Two head-on pairs near Barcelona crossing at the origin: four UAVs in one compound
// conflict (ids "A" to "D"), every pair with t_cpa within the default look-ahead.
uavcr::v1::GetAdvisoriesRequest FourUavRequest(const std::string& request_id = "four");

// Two UAVs 5 km apart, diverging: no conflict.
uavcr::v1::GetAdvisoriesRequest QuietRequest();

// The samples of a Prometheus text exposition, keyed SeriesKey(name, labels): labels sorted
// by name, `name{a="1",b="2"}`, or `name` without labels.
std::map<std::string, double> ParsePrometheusText(const std::string& text);
std::string SeriesKey(const std::string& name,
                      const std::map<std::string, std::string>& labels = {});

// The text of http://127.0.0.1:<port>/metrics.
absl::StatusOr<std::string> ScrapeMetrics(int port);

}  // namespace uavcr::test_support

#endif  // UAVCR_TESTS_SUPPORT_SERVER_HARNESS_H_
