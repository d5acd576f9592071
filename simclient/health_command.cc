// `uavcr-sim health`: asks grpc.health.v1.Health once a second until the service reports
// SERVING or --wait runs out. The container HEALTHCHECK and the scripts use it, since Debian
// ships no grpc_health_probe.
#include <chrono>
#include <iostream>
#include <string>
#include <thread>

#include "absl/strings/str_cat.h"
#include "cli/flags.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "simclient/channels.h"
#include "simclient/commands.h"

namespace uavcr::sim {

int HealthCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  cli::Flags flags;
  flags.Define("target", "127.0.0.1:50051", "HOST:PORT of the service");
  flags.Define("service", "", "health service name (\"\" = the whole server)");
  flags.Define("wait", "0", "seconds to keep asking until SERVING (0 = ask once)");
  flags.Define("timeout", "2", "deadline of each check, seconds");
  DefineTls(&flags);
  if (auto s = flags.Parse(argc, argv, 1); !s.ok()) {
    err << "uavcr-sim health: " << s.message() << "\n" << flags.Help();
    return 2;
  }
  if (flags.help()) {
    out << "uavcr-sim health: exit 0 once the service's health check says SERVING\n\n"
        << flags.Help();
    return 0;
  }
  double wait_s = 0, timeout_s = 2;
  if (auto s = flags.Double("wait", &wait_s); !s.ok()) {
    err << "uavcr-sim health: " << s.message() << "\n";
    return 2;
  }
  if (auto s = flags.Double("timeout", &timeout_s); !s.ok()) {
    err << "uavcr-sim health: " << s.message() << "\n";
    return 2;
  }
  auto channel = MakeChannel(flags.Str("target"), TlsOptions(flags));
  if (!channel.ok()) {
    err << "uavcr-sim health: " << channel.status().message() << "\n";
    return 1;
  }
  auto stub = grpc::health::v1::Health::NewStub(*channel);
  const auto give_up = std::chrono::steady_clock::now() +
                       std::chrono::milliseconds(static_cast<long>(wait_s * 1000));
  std::string last;
  while (true) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() +
                         std::chrono::milliseconds(static_cast<long>(timeout_s * 1000)));
    grpc::health::v1::HealthCheckRequest request;
    request.set_service(flags.Str("service"));
    grpc::health::v1::HealthCheckResponse response;
    const grpc::Status status = stub->Check(&context, request, &response);
    if (status.ok() && response.status() == grpc::health::v1::HealthCheckResponse::SERVING) {
      out << "SERVING\n";
      return 0;
    }
    last = status.ok()
               ? grpc::health::v1::HealthCheckResponse::ServingStatus_Name(response.status())
               : absl::StrCat("rpc failed: ", status.error_message());
    if (std::chrono::steady_clock::now() >= give_up) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  err << "uavcr-sim health: " << flags.Str("target") << " is not serving (" << last << ")\n";
  return 1;
}

}  // namespace uavcr::sim
