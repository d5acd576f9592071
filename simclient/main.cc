// uavcr-sim: the simulated-traffic client (load tests, closed-loop flights through the
// service, scenario files). See simclient/commands.h.
#include <iostream>

#include "absl/synchronization/mutex.h"
#include "simclient/commands.h"

int main(int argc, char** argv) {
  // As in uavcr-server: Debian's abseil checks every lock for deadlock cycles, a cost the
  // load test would otherwise take from the two cores it shares with the server.
  absl::SetMutexDeadlockDetectionMode(absl::OnDeadlockCycle::kIgnore);
  return uavcr::sim::SimMain(argc, argv, std::cout, std::cerr);
}
