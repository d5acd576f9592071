// Publishing a model version (the writer side of model/model_store.h).
//
// WriteModelVersion builds the version in <root>/<name>/.<version>.tmp-<pid>, checks it
// with LoadModel (so nothing the loader would refuse is ever published), then renames it to
// <root>/<name>/<version>. Readers therefore see a version complete or not at all.
#ifndef UAVCR_MODEL_MODEL_WRITER_H_
#define UAVCR_MODEL_MODEL_WRITER_H_

#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "core/dgn_eigen.h"
#include "uavcr/v1/model.pb.h"

namespace uavcr::model {

struct WriteModelOptions {
  // Replace an existing <root>/<name>/<version> (removed just before the rename).
  bool overwrite = false;
  // Agent counts of the generated golden cases (used when info.golden is empty).
  std::vector<int> golden_agents = {1, 3, 5};
  uint64_t golden_seed = 20180917;
};

// `info` must have name (a non-empty directory name: no '/', not "." or "..") and
// version >= 1 set, and architecture, feature_set and the separation fields filled in.
// The writer fills weights_file ("weights.bin" unless set), weights_sha256, weights_bytes,
// kind ("dgn" if empty), actions (the names of action_specs, or LEFT, NONE, RIGHT without
// them, if empty), turn_step_deg (15 if 0) and
// the golden cases: the given cases' q_values are recomputed from their observations and
// adjacency; with none given, deterministic random cases of options.golden_agents agents.
// Returns the published version directory. AlreadyExists when the version exists and not
// overwrite; InvalidArgument for an incomplete info or tensors that do not fit it.
absl::StatusOr<std::filesystem::path> WriteModelVersion(const std::filesystem::path& root,
                                                        uavcr::v1::ModelInfo info,
                                                        const NamedTensors& tensors,
                                                        const WriteModelOptions& options = {});

// 1 + the largest complete version of `name` under `root` (1 when there is none).
int64_t NextFreeVersion(const std::filesystem::path& root, std::string_view name);

// Golden cases for `net`: deterministic random observations in [-1, 1] and random
// symmetric adjacency with self loops, one case per entry of `agents`, Q from net.Forward.
std::vector<uavcr::v1::GoldenCase> MakeGoldenCases(const DgnEigen& net,
                                                   const std::vector<int>& agents, uint64_t seed);

}  // namespace uavcr::model

#endif  // UAVCR_MODEL_MODEL_WRITER_H_
