#include "tests/support/test_models.h"

#include <unistd.h>

#include <fstream>
#include <system_error>

#include "absl/strings/str_cat.h"
#include "core/dgn_eigen.h"
#include "core/features.h"
#include "core/params.h"
#include "model/model_store.h"
#include "model/model_writer.h"

namespace uavcr::test_support {
namespace {

DgnConfig SmallConfig() {
  DgnConfig config;
  config.obs_dim = FeatureDim(FeatureSet::kRelative);
  config.encoder_hidden_dim = 16;
  config.hidden_dim = 16;
  config.heads = 2;
  config.head_dim = 8;
  config.relation_layers = 2;
  return config;
}

}  // namespace

uavcr::v1::ModelInfo SmallModelInfo(const std::string& name, int64_t version) {
  uavcr::v1::ModelInfo info;
  info.set_name(name);
  info.set_version(version);
  *info.mutable_architecture() = model::ArchitectureFromDgnConfig(SmallConfig());
  info.set_feature_set("relative");
  info.set_radius_m(kSelfSeparationRadiusM);
  info.set_half_height_m(kDefaultHalfHeightM);
  info.set_lookahead_s(kDefaultLookaheadS);
  info.set_description("random weights, for tests");
  return info;
}

absl::StatusOr<std::filesystem::path> WriteRandomModel(const std::filesystem::path& root,
                                                       const std::string& name, int64_t version,
                                                       uint64_t seed) {
  model::WriteModelOptions options;
  options.golden_agents = {1, 3};
  return model::WriteModelVersion(root, SmallModelInfo(name, version),
                                  RandomDgnTensors(SmallConfig(), seed), options);
}

absl::StatusOr<std::filesystem::path> WriteRandomModel(const std::filesystem::path& root,
                                                       const std::string& name, int64_t version,
                                                       uint64_t seed, const ActionSet& actions) {
  DgnConfig config = SmallConfig();
  config.num_actions = actions.size();
  uavcr::v1::ModelInfo info = SmallModelInfo(name, version);
  *info.mutable_architecture() = model::ArchitectureFromDgnConfig(config);
  model::SetActionSet(actions, &info);
  model::WriteModelOptions options;
  options.golden_agents = {1, 3};
  return model::WriteModelVersion(root, info, RandomDgnTensors(config, seed), options);
}

absl::StatusOr<std::filesystem::path> WriteCorruptModel(const std::filesystem::path& root,
                                                        const std::string& name, int64_t version,
                                                        uint64_t seed) {
  namespace fs = std::filesystem;
  const fs::path staging =
      root.parent_path() / absl::StrCat(".staging-", ::getpid(), "-", name, "-", version);
  absl::StatusOr<fs::path> built = WriteRandomModel(staging, name, version, seed);
  if (!built.ok()) return built.status();
  const fs::path weights = *built / "weights.bin";
  {
    std::fstream f(weights, std::ios::in | std::ios::out | std::ios::binary);
    if (!f) return absl::InternalError(absl::StrCat("cannot open ", weights.string()));
    f.seekg(0, std::ios::end);
    const std::streamoff size = f.tellg();
    if (size < 16) return absl::InternalError("weights file too small to corrupt");
    const std::streamoff at = size - 5;  // inside the last tensor's floats
    f.seekg(at);
    char c = 0;
    f.read(&c, 1);
    c = static_cast<char>(c ^ 0x5a);
    f.seekp(at);
    f.write(&c, 1);
    if (!f) return absl::InternalError(absl::StrCat("cannot corrupt ", weights.string()));
  }
  std::error_code ec;
  fs::create_directories(root / name, ec);
  const fs::path target = root / name / std::to_string(version);
  fs::rename(*built, target, ec);
  if (ec)
    return absl::InternalError(absl::StrCat("rename to ", target.string(), ": ", ec.message()));
  fs::remove_all(staging, ec);
  return target;
}

}  // namespace uavcr::test_support
