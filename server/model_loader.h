// How one model version is loaded and proven before it may serve (the loader role of the
// model lifecycle; where versions appear is server/model_source.h, which one is live is
// server/model_registry.h).
//
// DgnModelLoader: model::LoadModel (model.json, weights checksum and shapes, golden cases
// reproduced), then the directory identity (model.json's name and version must be those of
// its <name>/<version> directory), then a warm-up: one Decide of the DGN and of each
// baseline on a synthetic snapshot of two crossing conflicts, which must give one finite
// decision per UAV. Any failure is a status naming the version and the step.
//
// Thread safety: Load and ReadInfo are const and may run concurrently.
#ifndef UAVCR_SERVER_MODEL_LOADER_H_
#define UAVCR_SERVER_MODEL_LOADER_H_

#include <memory>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/servable.h"
#include "uavcr/v1/model.pb.h"

namespace uavcr::server {

class ModelLoader {
 public:
  virtual ~ModelLoader() = default;
  // Loads, validates and warms up a version. Slow (file I/O, golden cases): never call it
  // on the request path.
  virtual absl::StatusOr<std::shared_ptr<const ServableModel>> Load(
      const ModelVersionPath& version) const = 0;
  // The version's metadata only (for listing versions that are not loaded).
  virtual absl::StatusOr<uavcr::v1::ModelInfo> ReadInfo(const ModelVersionPath& version) const = 0;
};

// Fails with Unimplemented when the server was built without the DGN model store.
class DgnModelLoader final : public ModelLoader {
 public:
  absl::StatusOr<std::shared_ptr<const ServableModel>> Load(
      const ModelVersionPath& version) const override;
  absl::StatusOr<uavcr::v1::ModelInfo> ReadInfo(const ModelVersionPath& version) const override;
};

// The warm-up: one Decide of `servable.policy` and of each baseline on a synthetic snapshot
// detected with the model's standard.
absl::Status WarmUp(const ServableModel& servable);

}  // namespace uavcr::server

#endif  // UAVCR_SERVER_MODEL_LOADER_H_
