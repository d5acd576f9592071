// The sub-commands of uavcr-sim, callable in-process (tests run them against in-process
// servers). argv[0] is the sub-command's name, flags follow. Reports go to `out`, progress
// and errors to `err`. Returns the process exit code: 0 done, 1 failed, 2 bad usage.
// Each is parse (its table, cli/flag_table.h) -> Options -> Run; the flags and their
// UAVCR_SIM_<COMMAND>_* variables are in `uavcr-sim <command> --help`.
//
//   load       load test (load_generator.h), optional --compare-health and hot-swap drill
//   fly        closed-loop episodes through the service (fly.h), --city, --svg
//   scenarios  write generated scenarios as a scenario file (scenario_file.h)
//   scn        export / import BlueSky .scn files (bluesky_scn.h)
//   health     wait for the service's health check
//   admin      status, list, load, activate, rollback on the ModelAdmin service
#ifndef UAVCR_SIMCLIENT_COMMANDS_H_
#define UAVCR_SIMCLIENT_COMMANDS_H_

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "absl/time/time.h"
#include "cli/flag_table.h"
#include "core/params.h"
#include "simclient/channels.h"
#include "simclient/request_pool.h"

namespace uavcr::sim {

// `uavcr-sim load`.
struct LoadCommandOptions {
  std::string target = "127.0.0.1:50051";
  LoadMethod method = LoadMethod::kAdvisories;
  PoolOptions pool;  // --uavs, --city, --city-side, --pool, --seed, --policy, ...
  int concurrency = 8;
  int connections = 1;
  double rps = 0.0;  // 0 = closed loop
  absl::Duration duration = absl::Seconds(10);
  absl::Duration warmup = absl::Seconds(1);
  absl::Duration deadline = absl::Seconds(5);  // per request; 0 = none
  std::string json_path;
  bool compare_health = false;
  bool compare_shield = false;  // alternate shield off / on rounds
  int compare_rounds = 5;
  absl::Duration swap_every = absl::ZeroDuration();  // > 0: the hot-swap drill
  std::string admin;
  std::string admin_token_file;
  std::string model_name;
  bool fail_on_errors = false;
  bool quiet = false;
  absl::Duration connect_timeout = absl::Seconds(10);
  ChannelOptions tls;
  ChannelOptions admin_tls;
};
const cli::FlagTable<LoadCommandOptions>& LoadFlags();
int RunLoadCommand(const LoadCommandOptions& options, std::ostream& out, std::ostream& err);

// `uavcr-sim fly`.
struct FlyCommandOptions {
  std::string target = "127.0.0.1:50051";
  int agents = 4;
  int episodes = 100;
  uint64_t seed = 1;
  int non_cooperative = 0;
  std::string policy;  // RequestOptions.policy; "" = the active model
  std::string scenarios_path;
  std::string json_path;
  std::string svg_dir;
  absl::Duration deadline = absl::Seconds(10);  // per request
  bool city = false;
  bool resume = true;  // RequestOptions.resume
  bool city_routes = false;
  int city_uavs = 1000;
  absl::Duration city_duration = absl::Seconds(120);  // simulated, per run
  // Simulated time per generated or file episode (the city's is city_duration).
  absl::Duration episode_length = absl::Seconds(kEpisodeLengthS);
  double city_side_m = 0.0;                           // 0 = the default density
  bool quiet = false;
  absl::Duration connect_timeout = absl::Seconds(10);
  ChannelOptions tls;
};
const cli::FlagTable<FlyCommandOptions>& FlyFlags();
int RunFlyCommand(const FlyCommandOptions& options, std::ostream& out, std::ostream& err);

int LoadCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err);
int FlyCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err);
int ScenariosCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err);
int ScnCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err);
// health: exit 0 once grpc.health.v1.Health says SERVING (health_command.cc).
int HealthCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err);
// admin status|list|load|activate|rollback: the ModelAdmin service (admin_command.cc).
int AdminCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

// Dispatches argv[1] to a sub-command (argv[0] is the program).
int SimMain(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace uavcr::sim

#endif  // UAVCR_SIMCLIENT_COMMANDS_H_
