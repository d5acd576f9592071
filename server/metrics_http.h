// /metrics over HTTP: the Prometheus text exposition (format 0.0.4) of one registry.
//
// A deliberately small HTTP/1.1 server: one thread, one connection at a time (Prometheus
// scrapes a target every few seconds), "Connection: close", GET and HEAD of /metrics only,
// 5 s socket timeouts so a stuck client cannot hold it, and a stop that returns at once
// (a self-pipe wakes the accept loop). Only the registry's own families are served:
// prometheus-cpp's Exposer would add exposer_* metrics outside the uavcr_ namespace.
//
// Thread safety: Start/destructor from one thread; scrapes run on the server's thread and
// Registry::Collect is thread-safe.
#ifndef UAVCR_SERVER_METRICS_HTTP_H_
#define UAVCR_SERVER_METRICS_HTTP_H_

#include <prometheus/registry.h>

#include <memory>
#include <string>
#include <thread>

#include "absl/status/statusor.h"

namespace uavcr::server {

class MetricsHttpServer {
 public:
  // `address` "host:port" (port 0 = any free port; host may be a name, an IPv4 literal or
  // a bracketed IPv6 literal). Unavailable when it cannot listen.
  static absl::StatusOr<std::unique_ptr<MetricsHttpServer>> Start(
      const std::string& address, std::shared_ptr<prometheus::Registry> registry);
  ~MetricsHttpServer();
  MetricsHttpServer(const MetricsHttpServer&) = delete;
  MetricsHttpServer& operator=(const MetricsHttpServer&) = delete;

  int port() const { return port_; }

 private:
  MetricsHttpServer() = default;
  void Run();
  void Serve(int fd);

  std::shared_ptr<prometheus::Registry> registry_;
  int listen_fd_ = -1;
  int wake_read_ = -1;
  int wake_write_ = -1;
  int port_ = 0;
  std::thread thread_;
};

}  // namespace uavcr::server

#endif  // UAVCR_SERVER_METRICS_HTTP_H_
