#include "server/server.h"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>
#include <grpcpp/server.h>
#include <grpcpp/server_builder.h>
#include <unistd.h>

#include <algorithm>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "cli/revision.h"
#include "server/admin_service.h"
#include "server/advisory_service.h"
#include "server/log.h"
#include "server/metrics_http.h"
#include "server/pipeline.h"
#include "server/tls.h"
#include "server/work_pool.h"

#ifndef UAVCR_VERSION
#define UAVCR_VERSION "0.0.0"
#endif

namespace uavcr::server {
namespace {

// "host:0" with the bound port: "host:port".
std::string WithPort(const std::string& address, int port) {
  const size_t colon = address.rfind(':');
  if (colon == std::string::npos) return absl::StrCat(address, ":", port);
  return absl::StrCat(address.substr(0, colon), ":", port);
}

absl::StatusOr<std::string> ReadToken(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return absl::NotFoundError(absl::StrCat("--admin-token-file=", path, ": cannot be read"));
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  std::string token(absl::StripAsciiWhitespace(ss.str()));
  if (token.empty()) {
    return absl::InvalidArgumentError(absl::StrCat("--admin-token-file=", path, ": is empty"));
  }
  if (token.find_first_of(" \t\r\n") != std::string::npos) {
    return absl::InvalidArgumentError(
        absl::StrCat("--admin-token-file=", path, ": the token must be one word"));
  }
  return token;
}

void GlobalGrpcSetup() {
  static std::once_flag once;
  std::call_once(once, [] {
    grpc::EnableDefaultHealthCheckService(true);
    grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  });
}

}  // namespace

std::string ServerVersion() {
  return absl::StrCat(UAVCR_VERSION, " (git ", cli::BuildRevision(), ")");
}

class Server::Observer final : public ModelRegistry::Observer {
 public:
  Observer(Metrics* metrics, ServingState* serving) : metrics_(metrics), serving_(serving) {}
  void OnActivated(const ServableModel& active, const ServableModel* /*previous*/) override {
    metrics_->SetActiveModel(active.id.name, active.id.version);
    metrics_->IncModelSwaps();
    serving_->SetModelActive();
  }
  void OnRefused(const ModelVersionId& /*id*/, const absl::Status& /*error*/) override {
    metrics_->IncRefusedLoads();
  }

 private:
  Metrics* const metrics_;
  ServingState* const serving_;
};

Server::Server(Options options) : options_(std::move(options)) {}

Server::~Server() { Shutdown(absl::ZeroDuration()); }

std::string Server::address() const { return WithPort(options_.config.listen, port_); }
std::string Server::admin_address() const {
  return admin_port_ > 0 ? WithPort(options_.config.admin_listen, admin_port_) : "";
}
std::string Server::metrics_address() const {
  return metrics_port_ > 0 ? WithPort(options_.config.metrics_listen, metrics_port_) : "";
}

absl::StatusOr<std::unique_ptr<Server>> Server::Start(Options options) {
  std::unique_ptr<Server> server(new Server(std::move(options)));
  if (absl::Status s = server->Init(); !s.ok()) {
    server->Shutdown(absl::ZeroDuration());
    return s;
  }
  return server;
}

absl::Status Server::Init() {
  const ServerConfig& config = options_.config;
  started_ = NowFrom(options_.clock);
  GlobalGrpcSetup();
  const TlsFiles tls{config.tls_cert, config.tls_key, config.tls_client_ca};
  absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> creds = MakeServerCredentials(tls);
  if (!creds.ok()) return creds.status();
  std::string token;
  if (!config.admin_token_file.empty()) {
    absl::StatusOr<std::string> t = ReadToken(config.admin_token_file);
    if (!t.ok()) return t.status();
    token = *std::move(t);
  }
  if (absl::Status s = StartMetrics(); !s.ok()) return s;
  CreateModelLifecycle();
  CreateAdvisoryService();
  if (absl::Status s = StartPublicPort(*creds); !s.ok()) return s;
  if (absl::Status s = StartAdminPort(*creds, token); !s.ok()) return s;
  StartModelPolling();
  LogStarted(tls, token);
  return WritePortFile();
}

absl::Status Server::StartMetrics() {
  const ServerConfig& config = options_.config;
  metrics_ = std::make_unique<Metrics>();
  if (config.metrics_listen.empty()) return absl::OkStatus();
  absl::StatusOr<std::unique_ptr<MetricsHttpServer>> http =
      MetricsHttpServer::Start(config.metrics_listen, metrics_->registry());
  if (!http.ok()) {
    return absl::UnavailableError(
        absl::StrCat("--metrics-listen=", config.metrics_listen, ": ", http.status().message()));
  }
  exposer_ = *std::move(http);
  metrics_port_ = exposer_->port();
  return absl::OkStatus();
}

// The serving state and the three roles of the model lifecycle: loader, registry, source.
void Server::CreateModelLifecycle() {
  const ServerConfig& config = options_.config;
  serving_ = std::make_unique<ServingState>(config.fallback, metrics_.get());
  observer_ = std::make_unique<Observer>(metrics_.get(), serving_.get());

  ModelRegistry::Options registry_options;
  registry_options.model_name = config.model_name;
  registry_options.max_loaded = config.max_loaded_models;
  registry_options.clock = options_.clock;
  std::shared_ptr<const ModelLoader> loader =
      options_.loader ? options_.loader : std::make_shared<DgnModelLoader>();
  registry_ = std::make_unique<ModelRegistry>(registry_options, loader, observer_.get());
  ModelSource::Options source_options;
  source_options.model_root = config.model_dir;
  source_options.poll_interval = config.poll_interval;
  source_options.clock = options_.clock;
  ServingState* serving = serving_.get();
  source_options.on_first_poll = [serving] { serving->SetInitialPollDone(); };
  if (Metrics* metrics = metrics_.get()) {
    source_options.on_root_state = [metrics](ModelSource::RootState state) {
      metrics->SetModelRootUsable(state != ModelSource::RootState::kMissing &&
                                  state != ModelSource::RootState::kUnreadable &&
                                  state != ModelSource::RootState::kNoCompleteVersion);
    };
  }
  source_ = std::make_unique<ModelSource>(source_options, registry_.get(), options_.scan);
}

// The pipeline over the registry, the work pool for large snapshots, and the RPC handlers.
void Server::CreateAdvisoryService() {
  const ServerConfig& config = options_.config;
  AdvisoryPipeline::Options pipeline_options;
  pipeline_options.limits = config.limits;
  pipeline_options.fallback = config.fallback;
  pipeline_options.shield = config.shield;
  pipeline_options.resume = config.resume;
  pipeline_options.shield_threads =
      config.shield_threads > 0
          ? config.shield_threads
          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  pipeline_options.clock = options_.clock;
  pipeline_ = std::make_unique<AdvisoryPipeline>(pipeline_options, registry_.get(), metrics_.get());
  const int threads = config.threads > 0
                          ? config.threads
                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  pool_ = std::make_unique<WorkPool>(threads);
  AdvisoryService::Options service_options;
  service_options.inline_max_uavs = config.inline_max_uavs;
  advisory_service_ = std::make_unique<AdvisoryService>(pipeline_.get(), metrics_.get(),
                                                        pool_.get(), service_options);
}

absl::Status Server::StartPublicPort(const std::shared_ptr<grpc::ServerCredentials>& creds) {
  const ServerConfig& config = options_.config;
  grpc::ServerBuilder builder;
  builder.AddListeningPort(config.listen, creds, &port_);
  builder.RegisterService(advisory_service_.get());
  builder.SetMaxReceiveMessageSize(config.max_message_bytes);
  builder.AddChannelArgument(GRPC_ARG_MAX_CONCURRENT_STREAMS, config.max_concurrent_streams);
  // A second server on the same port must fail, not silently share its traffic.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  // Only reflection is a sync service on this port: a small pool is enough for it.
  builder.SetSyncServerOption(grpc::ServerBuilder::SyncServerOption::MIN_POLLERS, 1);
  builder.SetSyncServerOption(grpc::ServerBuilder::SyncServerOption::MAX_POLLERS, 2);
  public_server_ = builder.BuildAndStart();
  if (public_server_ == nullptr || port_ == 0) {
    return absl::UnavailableError(absl::StrCat(
        "--listen=", config.listen,
        ": cannot listen (address in use or invalid, or the TLS certificate and key do not "
        "load; gRPC's log above says which)"));
  }
  serving_->Attach(public_server_->GetHealthCheckService());
  return absl::OkStatus();
}

absl::Status Server::StartAdminPort(const std::shared_ptr<grpc::ServerCredentials>& creds,
                                    const std::string& token) {
  const ServerConfig& config = options_.config;
  if (config.admin_listen.empty()) return absl::OkStatus();
  AdminService::Options admin_options;
  admin_options.token = token;
  admin_options.model_root = config.model_dir;
  admin_options.fallback = config.fallback;
  admin_options.server_version = ServerVersion();
  admin_options.started = started_;
  admin_options.clock = options_.clock;
  ServingState* serving = serving_.get();
  admin_options.serving = [serving] { return serving->serving(); };
  admin_service_ = std::make_unique<AdminService>(admin_options, registry_.get(), source_.get());
  grpc::ServerBuilder builder;
  builder.AddListeningPort(config.admin_listen, creds, &admin_port_);
  builder.RegisterService(admin_service_.get());
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  builder.SetSyncServerOption(grpc::ServerBuilder::SyncServerOption::MAX_POLLERS, 4);
  admin_server_ = builder.BuildAndStart();
  if (admin_server_ == nullptr || admin_port_ == 0) {
    return absl::UnavailableError(absl::StrCat("--admin-listen=", config.admin_listen,
                                               ": cannot listen (address in use or invalid)"));
  }
  return absl::OkStatus();
}

// The first poll runs in the background; without a model root there is nothing to wait for.
void Server::StartModelPolling() {
  if (options_.config.model_dir.empty()) {
    source_->PollNow();  // records NOT_CONFIGURED for the admin status
    serving_->SetInitialPollDone();
  } else {
    source_->Start();
  }
}

void Server::LogStarted(const TlsFiles& tls, const std::string& token) const {
  LogInfo("listening")
      .Kv("listen", address())
      .Kv("admin", admin_address())
      .Kv("metrics", metrics_address())
      .Kv("tls", tls.enabled())
      .Kv("mtls", !tls.client_ca.empty())
      .Kv("admin_token", !token.empty())
      .Kv("worker_threads", pool_->threads());
  if (!tls.enabled()) {
    LogWarn("plaintext")
        .Kv("msg", "no --tls-cert/--tls-key: the public and admin ports are plaintext");
  }
  if (admin_port_ > 0 && token.empty()) {
    LogWarn("admin_unauthenticated")
        .Kv("msg", "no --admin-token-file: any client that reaches the admin port can swap models");
  }
  // Never a fallback unannounced: without a model root no model can ever serve.
  if (options_.config.model_dir.empty()) {
    LogWarn("model_root_not_configured")
        .Kv("fallback", FallbackPolicyName(options_.config.fallback))
        .Kv("msg", "no --model-dir: no model will be loaded; the fallback policy decides");
  }
}

absl::Status Server::WritePortFile() const {
  const std::string& path = options_.config.port_file;
  if (path.empty()) return absl::OkStatus();
  const std::string tmp = absl::StrCat(path, ".tmp-", ::getpid());
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << "listen=" << address() << "\n"
        << "admin=" << admin_address() << "\n"
        << "metrics=" << metrics_address() << "\n";
    if (!out) return absl::InternalError(absl::StrCat("--port-file=", path, ": cannot write"));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    return absl::InternalError(absl::StrCat("--port-file=", path, ": ", ec.message()));
  }
  return absl::OkStatus();
}

void Server::Shutdown(absl::Duration drain_deadline) {
  MutexLock lock(&shutdown_mu_);
  if (shut_down_) return;
  shut_down_ = true;
  if (public_server_ != nullptr) {
    LogInfo("draining").Kv("deadline_s", absl::ToDoubleSeconds(drain_deadline));
  }
  if (serving_ != nullptr) serving_->SetDraining();
  if (advisory_service_ != nullptr) advisory_service_->SetDraining();
  if (source_ != nullptr) source_->Stop();
  // Real time, not options_.clock: these are gRPC deadlines and the log's drain durations.
  const absl::Time start = absl::Now();
  if (public_server_ != nullptr) {
    public_server_->Shutdown(absl::ToChronoTime(start + drain_deadline));
    public_server_->Wait();
    LogDebug("public_port_stopped").Kv("s", absl::ToDoubleSeconds(absl::Now() - start));
  }
  if (pool_ != nullptr) pool_->Stop();  // after the port: its reactors may still use it
  if (admin_server_ != nullptr) {
    admin_server_->Shutdown(absl::ToChronoTime(absl::Now() + absl::Seconds(1)));
    admin_server_->Wait();
    LogDebug("admin_port_stopped").Kv("s", absl::ToDoubleSeconds(absl::Now() - start));
  }
  exposer_.reset();
  LogDebug("metrics_port_stopped").Kv("s", absl::ToDoubleSeconds(absl::Now() - start));
  if (public_server_ != nullptr) {
    LogInfo("stopped").Kv("drain_s", absl::ToDoubleSeconds(absl::Now() - start));
  }
}

}  // namespace uavcr::server
