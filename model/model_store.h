// The model directory format and its one loader (used by the server, the trainer and tests).
//
//   <root>/<name>/<version>/model.json    JSON form of uavcr.v1.ModelInfo
//   <root>/<name>/<version>/weights.bin   the weights (model/weights_file.h)
//
// <version> is a positive integer. A version counts only once complete: writers build it in
// a sibling directory whose name is not an integer and rename it into place.
//
// LoadModel refuses, with a status naming the file and the problem, a missing, truncated,
// corrupted (checksum) or mismatched (shapes, feature set, actions) model, and one whose
// golden cases do not reproduce; it never crashes on bad files.
#ifndef UAVCR_MODEL_MODEL_STORE_H_
#define UAVCR_MODEL_MODEL_STORE_H_

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/dgn_eigen.h"
#include "core/policy.h"
#include "uavcr/v1/model.pb.h"

namespace uavcr::model {

struct ModelVersionRef {
  std::string name;
  int64_t version = 0;
  std::filesystem::path dir;
};

inline constexpr std::string_view kModelInfoFileName = "model.json";
// Golden Q values must reproduce to this (absolute) tolerance.
inline constexpr float kGoldenTolerance = 1e-4f;

// Complete versions under `root`, sorted by (name, version): <root>/<name>/<version> where
// <version> is a positive decimal integer (no sign, no leading zero) and the directory holds
// model.json and the weights file it names (weights.bin when it cannot be parsed). Temporary
// and other directories are ignored. Missing root = empty. Never throws.
std::vector<ModelVersionRef> ScanModelRoot(const std::filesystem::path& root);
// The same for one model: versions of <root>/<name>, ascending.
std::vector<ModelVersionRef> ScanModelVersions(const std::filesystem::path& root,
                                               std::string_view name);

struct LoadedModel {
  uavcr::v1::ModelInfo info;
  std::filesystem::path dir;
  // The DGN over Eigen inference; thread-safe.
  std::shared_ptr<const uavcr::Policy> policy;
  // The network behind `policy` (its tensors() are the weights, e.g. to fine-tune from).
  std::shared_ptr<const uavcr::DgnEigen> net;
  uavcr::FeatureSet feature_set = uavcr::FeatureSet::kRelative;
  uavcr::SeparationParams separation;
  // The action set (ModelInfo.action_specs; the paper's when absent).
  uavcr::ActionSet actions = uavcr::ActionSet::Paper();
};

// Loads and validates <version_dir>: model.json (kind "dgn", a valid action set, see
// ActionSetFromInfo, whose names are `actions` and whose size is architecture.num_actions, a
// known feature set whose FeatureDim is obs_dim, positive radius/half-height/look-ahead),
// the weights file (SHA-256 and size as recorded, shapes of the architecture), then every
// golden case. Statuses: NotFound (missing file), DataLoss (truncated/corrupted weights or
// checksum mismatch), InvalidArgument (bad JSON or fields, shape or golden mismatch). Each
// message names the file and what is wrong.
absl::StatusOr<LoadedModel> LoadModel(const std::filesystem::path& version_dir);

// The action set of a model.json: action_specs (core/action_set.h's rules, InvalidArgument
// naming the action otherwise), or the paper's three when it has none.
absl::StatusOr<uavcr::ActionSet> ActionSetFromInfo(const uavcr::v1::ModelInfo& info);
// Writes `actions` into info: action_specs and the names in `actions`.
void SetActionSet(const uavcr::ActionSet& actions, uavcr::v1::ModelInfo* info);

// model.json of <version_dir> parsed (unknown fields ignored), without any other check.
absl::StatusOr<uavcr::v1::ModelInfo> ReadModelInfo(const std::filesystem::path& version_dir);
// The JSON written to model.json (pretty-printed, default-valued fields included).
absl::StatusOr<std::string> ModelInfoToJson(const uavcr::v1::ModelInfo& info);

// Architecture <-> DgnConfig.
uavcr::DgnConfig DgnConfigFromArchitecture(const uavcr::v1::DgnArchitecture& arch);
uavcr::v1::DgnArchitecture ArchitectureFromDgnConfig(const uavcr::DgnConfig& config);

}  // namespace uavcr::model

#endif  // UAVCR_MODEL_MODEL_STORE_H_
