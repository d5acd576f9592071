// uavcr-server: see `uavcr-server --help` (server/config.cc) and server/server.h.
#include <pthread.h>
#include <signal.h>

#include <iostream>
#include <string>

#include "absl/synchronization/mutex.h"
#include "cli/flag_table.h"
#include "server/config.h"
#include "server/log.h"
#include "server/server.h"

namespace uavcr::server {
namespace {

// Serves until SIGTERM/SIGINT (blocked in every thread by main, taken here by sigwait).
// Logs go to stderr through server/log.h, hence the unused streams.
int Run(const ServerConfig& config, std::ostream& /*out*/, std::ostream& /*err*/) {
  SetLogLevel(config.log_level);
  InstallGrpcLogBridge();
  LogInfo("starting")
      .Kv("version", ServerVersion())
      .Kv("model_dir", config.model_dir)
      .Kv("fallback", FallbackPolicyName(config.fallback))
      .Kv("shield", config.shield ? "on" : "off")
      .Kv("resume", config.resume ? "on" : "off")
      .Kv("pid", static_cast<int64_t>(getpid()));

  Server::Options options;
  options.config = config;
  absl::StatusOr<std::unique_ptr<Server>> server = Server::Start(std::move(options));
  if (!server.ok()) {
    LogError("start_failed").Kv("error", server.status().message());
    return 1;
  }

  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  int sig = 0;
  while (sigwait(&signals, &sig) != 0) {
  }
  LogInfo("signal").Kv("signal", sig == SIGTERM ? "SIGTERM" : "SIGINT");
  (*server)->Shutdown(config.drain_deadline);
  server->reset();
  LogInfo("exit").Kv("code", 0);
  return 0;
}

}  // namespace
}  // namespace uavcr::server

int main(int argc, char** argv) {
  // Debian's abseil is built without NDEBUG, so every absl::Mutex lock (gRPC's included)
  // would feed the deadlock detector's lock graph: a few per cent of the server's CPU under
  // load (measured with perf). The in-process tests keep the detector.
  absl::SetMutexDeadlockDetectionMode(absl::OnDeadlockCycle::kIgnore);
  // SIGTERM/SIGINT are taken synchronously by sigwait below; every thread (gRPC's included,
  // all created later) inherits the mask, so no handler runs on a random thread.
  // A disposition inherited as SIG_IGN would make a blocked signal vanish: reset it.
  signal(SIGTERM, SIG_DFL);
  signal(SIGINT, SIG_DFL);
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  signal(SIGPIPE, SIG_IGN);

  return uavcr::cli::Main(uavcr::server::ServerFlags(), argc, argv, 1, std::cout, std::cerr,
                          uavcr::server::Run);
}
