// uavcr-server: see `uavcr-server --help` (server/config.cc) and server/server.h.
#include <pthread.h>
#include <signal.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "absl/synchronization/mutex.h"
#include "server/config.h"
#include "server/log.h"
#include "server/server.h"

int main(int argc, char** argv) {
  using uavcr::server::LogInfo;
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

  absl::StatusOr<uavcr::server::ServerConfig> config = uavcr::server::ParseServerConfig(argc, argv);
  if (!config.ok()) {
    std::fprintf(stderr, "uavcr-server: %s\n", std::string(config.status().message()).c_str());
    return 2;
  }
  if (config->help) {
    std::fputs(uavcr::server::HelpText().c_str(), stdout);
    return 0;
  }
  uavcr::server::SetLogLevel(config->log_level);
  uavcr::server::InstallGrpcLogBridge();
  LogInfo("starting")
      .Kv("version", uavcr::server::ServerVersion())
      .Kv("model_dir", config->model_dir)
      .Kv("fallback", uavcr::server::FallbackPolicyName(config->fallback))
      .Kv("shield", config->shield ? "on" : "off")
      .Kv("pid", static_cast<int64_t>(getpid()));

  uavcr::server::Server::Options options;
  options.config = *config;
  absl::StatusOr<std::unique_ptr<uavcr::server::Server>> server =
      uavcr::server::Server::Start(std::move(options));
  if (!server.ok()) {
    uavcr::server::LogError("start_failed").Kv("error", server.status().message());
    return 1;
  }

  int sig = 0;
  while (sigwait(&signals, &sig) != 0) {
  }
  LogInfo("signal").Kv("signal", sig == SIGTERM ? "SIGTERM" : "SIGINT");
  (*server)->Shutdown(config->drain_deadline);
  server->reset();
  LogInfo("exit").Kv("code", 0);
  return 0;
}
