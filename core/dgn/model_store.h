// The model directory format and its one loader (used by the server, the trainer and tests).
//
//   <root>/<name>/<version>/model.json    JSON form of uavcr.v1.ModelInfo
//   <root>/<name>/<version>/weights.bin   the weights (core/dgn/weights_file.h)
//
// <version> is a positive integer. A version counts only once complete: writers build it in
// a sibling directory whose name is not an integer and rename it into place.
//
// LoadModel refuses, with a status naming the file and the problem, a missing, truncated,
// corrupted (checksum) or mismatched (shapes, feature set, actions) model, and one whose
// golden cases do not reproduce; it never crashes on bad files.
#ifndef UAVCR_CORE_DGN_MODEL_STORE_H_
#define UAVCR_CORE_DGN_MODEL_STORE_H_

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/policy.h"
#include "uavcr/v1/model.pb.h"

namespace uavcr::dgn {

struct ModelVersionRef {
  std::string name;
  int64_t version = 0;
  std::filesystem::path dir;
};

// Complete versions under `root`, sorted by (name, version). Missing root = empty.
std::vector<ModelVersionRef> ScanModelRoot(const std::filesystem::path& root);

struct LoadedModel {
  uavcr::v1::ModelInfo info;
  std::filesystem::path dir;
  // The DGN over Eigen inference; thread-safe.
  std::shared_ptr<const uavcr::Policy> policy;
};

absl::StatusOr<LoadedModel> LoadModel(const std::filesystem::path& version_dir);

}  // namespace uavcr::dgn

#endif  // UAVCR_CORE_DGN_MODEL_STORE_H_
