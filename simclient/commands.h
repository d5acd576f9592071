// The sub-commands of uavcr-sim, callable in-process (tests run them against in-process
// servers). argv[0] is the sub-command's name, flags follow. Reports go to `out`, progress
// and errors to `err`. Returns the process exit code: 0 done, 1 failed, 2 bad usage.
//
//   load       load test (load_generator.h), optional --compare-health and hot-swap drill
//   fly        closed-loop episodes through the service (fly.h), --city, --svg
//   scenarios  write generated scenarios as a scenario file (scenario_file.h)
//   scn        export / import BlueSky .scn files (bluesky_scn.h)
//   health     wait for the service's health check
//   admin      status, list, load, activate, rollback on the ModelAdmin service
#ifndef UAVCR_SIMCLIENT_COMMANDS_H_
#define UAVCR_SIMCLIENT_COMMANDS_H_

#include <ostream>

namespace uavcr::sim {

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
