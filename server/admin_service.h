// uavcr.v1.ModelAdmin on the admin port: thin handlers over the model registry and source.
//
// With a token configured (--admin-token-file) every call must carry the metadata
// "authorization: Bearer <token>" (compared in constant time), else UNAUTHENTICATED.
// Paths in LoadModel are confined to the model root (server/model_paths.h). Each call that
// changes something is logged (event=admin_*).
#ifndef UAVCR_SERVER_ADMIN_SERVICE_H_
#define UAVCR_SERVER_ADMIN_SERVICE_H_

#include <filesystem>
#include <functional>
#include <string>

#include "absl/status/status.h"
#include "absl/time/time.h"
#include "server/clock.h"
#include "server/fallback_policy.h"
#include "server/model_registry.h"
#include "server/model_source.h"
#include "uavcr/v1/admin_service.grpc.pb.h"

namespace uavcr::server {

class AdminService final : public uavcr::v1::ModelAdmin::Service {
 public:
  struct Options {
    std::string token;  // "" = no authentication
    std::filesystem::path model_root;
    FallbackPolicy fallback = FallbackPolicy::kMvp;
    std::string server_version;
    // When the server started (uptime); InfinitePast = when the service is constructed.
    absl::Time started = absl::InfinitePast();
    std::function<bool()> serving;  // health of the public port
    ClockFn clock;                  // uptime and active_for_s; null = absl::Now
  };

  // `registry` and `source` must outlive the service.
  AdminService(Options options, ModelRegistry* registry, ModelSource* source);

  grpc::Status ListModels(grpc::ServerContext* context, const uavcr::v1::ListModelsRequest* request,
                          uavcr::v1::ListModelsResponse* response) override;
  grpc::Status LoadModel(grpc::ServerContext* context, const uavcr::v1::LoadModelRequest* request,
                         uavcr::v1::LoadModelResponse* response) override;
  grpc::Status ActivateModel(grpc::ServerContext* context,
                             const uavcr::v1::ActivateModelRequest* request,
                             uavcr::v1::ActivateModelResponse* response) override;
  grpc::Status Rollback(grpc::ServerContext* context, const uavcr::v1::RollbackRequest* request,
                        uavcr::v1::RollbackResponse* response) override;
  grpc::Status GetStatus(grpc::ServerContext* context, const uavcr::v1::GetStatusRequest* request,
                         uavcr::v1::GetStatusResponse* response) override;

 private:
  absl::Status Authorize(const grpc::ServerContext* context) const;
  void ToProto(const ModelRegistry::VersionStatus& s, uavcr::v1::ModelVersionStatus* out) const;

  const Options options_;
  const absl::Time started_;
  ModelRegistry* const registry_;
  ModelSource* const source_;
};

// uavcr.v1.ModelState of a registry state.
uavcr::v1::ModelState ToProtoState(ModelRegistry::State state);
// uavcr.v1.ModelRootState of a source's root state (kNotPolled: UNSPECIFIED).
uavcr::v1::ModelRootState ToProtoRootState(ModelSource::RootState state);

// True when `a` equals `b`, in time independent of where they differ.
bool ConstantTimeEquals(std::string_view a, std::string_view b);

}  // namespace uavcr::server

#endif  // UAVCR_SERVER_ADMIN_SERVICE_H_
