// `uavcr-sim health`: asks grpc.health.v1.Health once a second until the service reports
// SERVING or --wait runs out. The container HEALTHCHECK and the scripts use it, since Debian
// ships no grpc_health_probe.
#include <chrono>
#include <iostream>
#include <string>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/time/time.h"
#include "cli/flag_table.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "simclient/channels.h"
#include "simclient/commands.h"

namespace uavcr::sim {
namespace {

struct HealthOptions {
  std::string target = "127.0.0.1:50051";
  std::string service;
  absl::Duration wait = absl::ZeroDuration();
  absl::Duration timeout = absl::Seconds(2);
  ChannelOptions tls;
};

const cli::FlagTable<HealthOptions>& HealthFlags() {
  static const auto* table = [] {
    auto* t = new cli::FlagTable<HealthOptions>(
        "uavcr-sim health",
        "uavcr-sim health: exit 0 once the service's health check says SERVING.");
    t->String("target", "HOST:PORT", "the service", &HealthOptions::target)
        .String("service", "NAME", "health service name (\"\" = the whole server)",
                &HealthOptions::service)
        .Duration("wait", "how long to keep asking until SERVING (0 = ask once)",
                  &HealthOptions::wait)
        .Duration("timeout", "deadline of each check", &HealthOptions::timeout);
    AddTlsFlags(*t, &HealthOptions::tls);
    return t;
  }();
  return *table;
}

std::chrono::system_clock::time_point FromNow(absl::Duration d) {
  return std::chrono::system_clock::now() + absl::ToChronoNanoseconds(d);
}

int RunHealth(const HealthOptions& o, std::ostream& out, std::ostream& err) {
  auto channel = MakeChannel(o.target, o.tls);
  if (!channel.ok()) {
    err << "uavcr-sim health: " << channel.status().message() << "\n";
    return cli::kExitFailed;
  }
  auto stub = grpc::health::v1::Health::NewStub(*channel);
  const auto give_up = std::chrono::steady_clock::now() + absl::ToChronoNanoseconds(o.wait);
  std::string last;
  while (true) {
    grpc::ClientContext context;
    context.set_deadline(FromNow(o.timeout));
    grpc::health::v1::HealthCheckRequest request;
    request.set_service(o.service);
    grpc::health::v1::HealthCheckResponse response;
    const grpc::Status status = stub->Check(&context, request, &response);
    if (status.ok() && response.status() == grpc::health::v1::HealthCheckResponse::SERVING) {
      out << "SERVING\n";
      return cli::kExitOk;
    }
    last = status.ok()
               ? grpc::health::v1::HealthCheckResponse::ServingStatus_Name(response.status())
               : absl::StrCat("rpc failed: ", status.error_message());
    if (std::chrono::steady_clock::now() >= give_up) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  err << "uavcr-sim health: " << o.target << " is not serving (" << last << ")\n";
  return cli::kExitFailed;
}

}  // namespace

int HealthCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  return cli::Main(HealthFlags(), argc, argv, 1, out, err, RunHealth);
}

}  // namespace uavcr::sim
