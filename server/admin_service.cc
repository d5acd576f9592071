#include "server/admin_service.h"

#include <system_error>

#include "absl/strings/str_cat.h"
#include "server/log.h"
#include "server/model_paths.h"
#include "server/status_util.h"

namespace uavcr::server {
namespace {

constexpr char kBearerPrefix[] = "Bearer ";

grpc::Status Logged(std::string_view call, const absl::Status& status) {
  if (status.ok()) {
    LogInfo("admin_call").Kv("call", call).Kv("code", "OK");
  } else {
    LogWarn("admin_call")
        .Kv("call", call)
        .Kv("code", StatusCodeName(ToGrpcStatus(status).error_code()))
        .Kv("error", status.message());
  }
  return ToGrpcStatus(status);
}

}  // namespace

bool ConstantTimeEquals(std::string_view a, std::string_view b) {
  // Length is not secret (a token's length gives little); the bytes are compared in full.
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  const size_t n = std::min(a.size(), b.size());
  for (size_t i = 0; i < n; ++i) {
    diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  }
  return diff == 0;
}

uavcr::v1::ModelState ToProtoState(ModelRegistry::State state) {
  switch (state) {
    case ModelRegistry::State::kAvailable:
      return uavcr::v1::MODEL_STATE_AVAILABLE;
    case ModelRegistry::State::kLoading:
      return uavcr::v1::MODEL_STATE_LOADING;
    case ModelRegistry::State::kReady:
      return uavcr::v1::MODEL_STATE_READY;
    case ModelRegistry::State::kActive:
      return uavcr::v1::MODEL_STATE_ACTIVE;
    case ModelRegistry::State::kRefused:
      return uavcr::v1::MODEL_STATE_REFUSED;
    case ModelRegistry::State::kRetired:
      return uavcr::v1::MODEL_STATE_RETIRED;
  }
  return uavcr::v1::MODEL_STATE_UNSPECIFIED;
}

uavcr::v1::ModelRootState ToProtoRootState(ModelSource::RootState state) {
  switch (state) {
    case ModelSource::RootState::kNotPolled:
      return uavcr::v1::MODEL_ROOT_STATE_UNSPECIFIED;
    case ModelSource::RootState::kNotConfigured:
      return uavcr::v1::MODEL_ROOT_STATE_NOT_CONFIGURED;
    case ModelSource::RootState::kMissing:
      return uavcr::v1::MODEL_ROOT_STATE_MISSING;
    case ModelSource::RootState::kUnreadable:
      return uavcr::v1::MODEL_ROOT_STATE_UNREADABLE;
    case ModelSource::RootState::kNoCompleteVersion:
      return uavcr::v1::MODEL_ROOT_STATE_NO_COMPLETE_VERSION;
    case ModelSource::RootState::kOk:
      return uavcr::v1::MODEL_ROOT_STATE_OK;
  }
  return uavcr::v1::MODEL_ROOT_STATE_UNSPECIFIED;
}

AdminService::AdminService(Options options, ModelRegistry* registry, ModelSource* source)
    : options_(std::move(options)),
      started_(options_.started == absl::InfinitePast() ? NowFrom(options_.clock)
                                                        : options_.started),
      registry_(registry),
      source_(source) {}

absl::Status AdminService::Authorize(const grpc::ServerContext* context) const {
  if (options_.token.empty()) return absl::OkStatus();
  const auto& md = context->client_metadata();
  const auto it = md.find("authorization");
  if (it == md.end()) {
    return absl::UnauthenticatedError(
        "the admin port needs the metadata \"authorization: Bearer <token>\"");
  }
  const std::string_view value(it->second.data(), it->second.size());
  const std::string expected = absl::StrCat(kBearerPrefix, options_.token);
  if (!ConstantTimeEquals(value, expected)) {
    return absl::UnauthenticatedError("the admin bearer token is not valid");
  }
  return absl::OkStatus();
}

void AdminService::ToProto(const ModelRegistry::VersionStatus& s,
                           uavcr::v1::ModelVersionStatus* out) const {
  out->set_name(s.id.name);
  out->set_version(s.id.version);
  out->set_state(ToProtoState(s.state));
  std::error_code ec;
  std::filesystem::path rel;
  if (!options_.model_root.empty()) {
    const auto root = std::filesystem::weakly_canonical(options_.model_root, ec);
    const auto dir = std::filesystem::weakly_canonical(s.dir, ec);
    rel = dir.lexically_relative(root);
  }
  out->set_path(rel.empty() || ec ? s.dir.string() : rel.string());
  out->set_error(s.error);
  *out->mutable_info() = s.info;
}

grpc::Status AdminService::ListModels(grpc::ServerContext* context,
                                      const uavcr::v1::ListModelsRequest* /*request*/,
                                      uavcr::v1::ListModelsResponse* response) {
  if (absl::Status s = Authorize(context); !s.ok()) return Logged("ListModels", s);
  for (const ModelRegistry::VersionStatus& v : registry_->List()) {
    ToProto(v, response->add_versions());
  }
  return grpc::Status::OK;
}

grpc::Status AdminService::LoadModel(grpc::ServerContext* context,
                                     const uavcr::v1::LoadModelRequest* request,
                                     uavcr::v1::LoadModelResponse* response) {
  if (absl::Status s = Authorize(context); !s.ok()) return Logged("LoadModel", s);
  if (options_.model_root.empty()) {
    return Logged("LoadModel",
                  absl::FailedPreconditionError("the server has no model root (--model-dir)"));
  }
  absl::StatusOr<ModelRegistry::VersionStatus> loaded;
  if (!request->path().empty()) {
    absl::StatusOr<std::filesystem::path> dir =
        ResolveUnderRoot(options_.model_root, request->path());
    if (!dir.ok()) return Logged("LoadModel", dir.status());
    loaded = registry_->LoadDir(*dir);
    if (loaded.ok() && ((!request->name().empty() && request->name() != loaded->id.name) ||
                        (request->version() != 0 && request->version() != loaded->id.version))) {
      return Logged("LoadModel",
                    absl::InvalidArgumentError(absl::StrCat(
                        "path \"", request->path(), "\" holds model ", loaded->id.ToString(),
                        ", not ", request->name(), "/", request->version())));
    }
  } else {
    if (request->name().empty() || request->version() <= 0) {
      return Logged("LoadModel",
                    absl::InvalidArgumentError("give name and a positive version, or a path"));
    }
    source_->PollNow();  // a version just dropped in
    loaded = registry_->Load(ModelVersionId{request->name(), request->version()});
  }
  if (!loaded.ok()) return Logged("LoadModel", loaded.status());
  ToProto(*loaded, response->mutable_status());
  return Logged("LoadModel", absl::OkStatus());
}

grpc::Status AdminService::ActivateModel(grpc::ServerContext* context,
                                         const uavcr::v1::ActivateModelRequest* request,
                                         uavcr::v1::ActivateModelResponse* response) {
  if (absl::Status s = Authorize(context); !s.ok()) return Logged("ActivateModel", s);
  source_->PollNow();
  absl::StatusOr<ModelRegistry::Activation> a =
      registry_->Activate(request->name(), request->version());
  if (!a.ok()) return Logged("ActivateModel", a.status());
  ToProto(a->active, response->mutable_active());
  if (a->previous) ToProto(*a->previous, response->mutable_previous());
  return Logged("ActivateModel", absl::OkStatus());
}

grpc::Status AdminService::Rollback(grpc::ServerContext* context,
                                    const uavcr::v1::RollbackRequest* /*request*/,
                                    uavcr::v1::RollbackResponse* response) {
  if (absl::Status s = Authorize(context); !s.ok()) return Logged("Rollback", s);
  absl::StatusOr<ModelRegistry::Activation> a = registry_->Rollback();
  if (!a.ok()) return Logged("Rollback", a.status());
  ToProto(a->active, response->mutable_active());
  return Logged("Rollback", absl::OkStatus());
}

grpc::Status AdminService::GetStatus(grpc::ServerContext* context,
                                     const uavcr::v1::GetStatusRequest* /*request*/,
                                     uavcr::v1::GetStatusResponse* response) {
  if (absl::Status s = Authorize(context); !s.ok()) return Logged("GetStatus", s);
  const ModelRegistry::Summary summary = registry_->GetSummary();
  const absl::Time now = NowFrom(options_.clock);
  if (summary.active) {
    ToProto(*summary.active, response->mutable_active());
    response->set_active_for_s(absl::ToDoubleSeconds(now - summary.active_since));
  }
  response->set_fallback_policy(std::string(FallbackPolicyName(options_.fallback)));
  response->set_serving(options_.serving ? options_.serving() : false);
  response->set_swaps_total(summary.swaps);
  response->set_refused_loads_total(summary.refused_loads);
  response->set_uptime_s(absl::ToDoubleSeconds(now - started_));
  response->set_server_version(options_.server_version);
  response->set_following_latest(summary.following_latest);
  response->set_model_root(options_.model_root.string());
  const ModelSource::RootStatus root = source_->root_status();
  response->set_model_root_state(ToProtoRootState(root.state));
  response->set_model_root_reason(root.reason);
  return grpc::Status::OK;
}

}  // namespace uavcr::server
