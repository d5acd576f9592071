// The whole service in one object: public port (ResolutionAdvisory, health, reflection),
// admin port (ModelAdmin), metrics port, model registry, source and loader. main.cc runs
// one from flags; tests run one in process on 127.0.0.1:0 ports and read the ports back.
#ifndef UAVCR_SERVER_SERVER_H_
#define UAVCR_SERVER_SERVER_H_

#include <functional>
#include <memory>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "core/mutex.h"
#include "absl/time/time.h"
#include "server/clock.h"
#include "server/config.h"
#include "server/metrics.h"
#include "server/model_loader.h"
#include "server/model_registry.h"
#include "server/model_source.h"
#include "server/serving_state.h"
#include "server/tls.h"

namespace grpc {
class Server;
}  // namespace grpc

namespace uavcr::server {

class AdvisoryPipeline;
class AdvisoryService;
class AdminService;
class MetricsHttpServer;
class WorkPool;

// "0.1.0 (git abcdef123456)".
std::string ServerVersion();

class Server {
 public:
  struct Options {
    ServerConfig config;
    // Test seams: null = the DGN loader, the model store's scan, absl::Now. The clock times
    // what the server reports (start, loads, activations, snapshot ages; server/clock.h).
    std::shared_ptr<const ModelLoader> loader;
    ModelSource::ScanFn scan;
    ClockFn clock;
  };

  // Binds every port and starts serving; the first model poll runs in the background
  // (health says SERVING once it is done, see server/serving_state.h). Errors name the flag
  // or file at fault.
  static absl::StatusOr<std::unique_ptr<Server>> Start(Options options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Bound ports (0 when the port is disabled) and "host:port" addresses.
  int port() const { return port_; }
  int admin_port() const { return admin_port_; }
  int metrics_port() const { return metrics_port_; }
  std::string address() const;
  std::string admin_address() const;
  std::string metrics_address() const;

  // Health NOT_SERVING, stop polling, let calls in flight finish for up to `drain_deadline`
  // (then cancel them), stop every port. Idempotent; blocks until done.
  void Shutdown(absl::Duration drain_deadline) ABSL_LOCKS_EXCLUDED(shutdown_mu_);

  ModelRegistry& registry() { return *registry_; }
  ModelSource& source() { return *source_; }
  Metrics& metrics() { return *metrics_; }
  const ServingState& serving_state() const { return *serving_; }

 private:
  class Observer;
  explicit Server(Options options);
  // Start's steps, in order; the first error stops it (Start then shuts down what runs).
  absl::Status Init();
  absl::Status StartMetrics();
  void CreateModelLifecycle();
  void CreateAdvisoryService();
  absl::Status StartPublicPort(const std::shared_ptr<grpc::ServerCredentials>& creds);
  absl::Status StartAdminPort(const std::shared_ptr<grpc::ServerCredentials>& creds,
                              const std::string& token);
  void StartModelPolling();
  void LogStarted(const TlsFiles& tls, const std::string& token) const;
  absl::Status WritePortFile() const;

  Options options_;
  absl::Time started_ = absl::InfinitePast();  // by options_.clock, when Init began
  std::unique_ptr<Metrics> metrics_;
  std::unique_ptr<MetricsHttpServer> exposer_;
  std::unique_ptr<ServingState> serving_;
  std::unique_ptr<Observer> observer_;
  std::unique_ptr<ModelRegistry> registry_;
  std::unique_ptr<ModelSource> source_;
  std::unique_ptr<AdvisoryPipeline> pipeline_;
  std::unique_ptr<WorkPool> pool_;
  std::unique_ptr<AdvisoryService> advisory_service_;
  std::unique_ptr<AdminService> admin_service_;
  std::unique_ptr<grpc::Server> public_server_;
  std::unique_ptr<grpc::Server> admin_server_;
  int port_ = 0;
  int admin_port_ = 0;
  int metrics_port_ = 0;
  Mutex shutdown_mu_;  // held for the whole of Shutdown
  bool shut_down_ ABSL_GUARDED_BY(shutdown_mu_) = false;
};

}  // namespace uavcr::server

#endif  // UAVCR_SERVER_SERVER_H_
