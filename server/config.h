// uavcr-server's configuration: a table of flags over the one parser of cli/flag_table.h,
// each with its UAVCR_* environment variable (the flag wins over the variable, the variable
// over the default). `uavcr-server --help` prints HelpText().
#ifndef UAVCR_SERVER_CONFIG_H_
#define UAVCR_SERVER_CONFIG_H_

#include <string>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "cli/flag_table.h"
#include "server/fallback_policy.h"
#include "server/log.h"
#include "server/validate.h"

namespace uavcr::server {

struct ServerConfig {
  // Model root (<root>/<name>/<version>); "" = serve the fallback only.
  std::string model_dir;
  std::string model_name;
  std::string listen = "0.0.0.0:50051";
  // "" disables the admin port; the metrics port likewise.
  std::string admin_listen = "127.0.0.1:50052";
  std::string metrics_listen = "127.0.0.1:9464";
  absl::Duration poll_interval = absl::Seconds(2);
  FallbackPolicy fallback = FallbackPolicy::kMvp;
  // The verifying shield checks every decision unless a request turns it off (and the
  // reverse when false): RequestOptions.shield overrides it per request.
  bool shield = true;
  // Resumption hands UAVs back to their routes unless a request turns it off (and the
  // reverse when false): RequestOptions.resume overrides it per request.
  bool resume = true;
  // Worker threads for snapshots of more than inline_max_uavs UAVs (smaller ones are
  // answered on gRPC's own threads); 0 = one per core.
  int threads = 0;
  int inline_max_uavs = 64;
  // Threads one large shielded snapshot spreads the shield's independent clusters over
  // (core/fork_join.h; the request's own thread included); 0 = one per core, 1 = none.
  int shield_threads = 0;
  int max_message_bytes = 16 << 20;
  int max_concurrent_streams = 100;
  ValidationLimits limits;
  absl::Duration drain_deadline = absl::Seconds(10);
  std::string tls_cert;
  std::string tls_key;
  std::string tls_client_ca;
  std::string admin_token_file;
  LogLevel log_level = LogLevel::kInfo;
  std::string port_file;
  int max_loaded_models = 3;

  bool help = false;  // --help was given
};

// The flags: every one with the variable UAVCR_<FLAG> (`--max-uavs`: UAVCR_MAX_UAVS).
const cli::FlagTable<ServerConfig>& ServerFlags();

// Reads `env` (null = the process environment) for each flag's variable, then argv[1..argc).
// Accepts --name=value and --name value. Errors name the flag or variable and the value.
using EnvLookup = cli::EnvLookup;
absl::StatusOr<ServerConfig> ParseServerConfig(int argc, const char* const* argv,
                                               const EnvLookup& env = nullptr);

std::string HelpText();

}  // namespace uavcr::server

#endif  // UAVCR_SERVER_CONFIG_H_
