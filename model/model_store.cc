#include "model/model_store.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <system_error>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "io/message_json.h"
#include "model/sha256.h"
#include "model/weights_file.h"

namespace uavcr::model {

namespace {

namespace fs = std::filesystem;

// model.json is small (golden cases included); anything far bigger is not one.
constexpr int64_t kMaxModelJsonBytes = int64_t{64} << 20;

// A positive decimal integer with no sign, no leading zero and at most 18 digits.
std::optional<int64_t> ParseVersionName(const std::string& name) {
  if (name.empty() || name.size() > 18 || name[0] == '0') return std::nullopt;
  int64_t value = 0;
  const auto [end, ec] = std::from_chars(name.data(), name.data() + name.size(), value);
  if (ec != std::errc() || end != name.data() + name.size() || value <= 0) return std::nullopt;
  return value;
}

// A file name inside the version directory: no separators, not "." or "..".
bool IsPlainFileName(const std::string& name) {
  return !name.empty() && name != "." && name != ".." &&
         name.find_first_of("/\\") == std::string::npos && name.find('\0') == std::string::npos;
}

bool IsLowerHex(const std::string& s, size_t length) {
  return s.size() == length && std::all_of(s.begin(), s.end(), [](char c) {
           return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
         });
}

bool IsRegularFile(const fs::path& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

absl::Status Invalid(const fs::path& file, const std::string& what) {
  return absl::InvalidArgumentError(absl::StrCat(file.string(), ": ", what));
}

std::optional<ModelVersionRef> CompleteVersion(const fs::path& dir, const std::string& name) {
  const std::optional<int64_t> version = ParseVersionName(dir.filename().string());
  if (!version) return std::nullopt;
  const fs::path json = dir / kModelInfoFileName;
  if (!IsRegularFile(json)) return std::nullopt;
  std::string weights(kDefaultWeightsFileName);
  if (absl::StatusOr<uavcr::v1::ModelInfo> info = ReadModelInfo(dir);
      info.ok() && IsPlainFileName(info->weights_file())) {
    weights = info->weights_file();
  }
  if (!IsRegularFile(dir / weights)) return std::nullopt;
  return ModelVersionRef{name, *version, dir};
}

std::vector<fs::path> Subdirectories(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  fs::directory_iterator it(dir, ec);
  if (ec) return out;
  for (const fs::directory_iterator end; it != end; it.increment(ec)) {
    if (ec) break;
    std::error_code type_ec;
    if (it->is_directory(type_ec)) out.push_back(it->path());
  }
  return out;
}

}  // namespace

uavcr::DgnConfig DgnConfigFromArchitecture(const uavcr::v1::DgnArchitecture& arch) {
  uavcr::DgnConfig config;
  config.obs_dim = arch.obs_dim();
  config.encoder_hidden_dim = arch.encoder_hidden_dim();
  config.hidden_dim = arch.hidden_dim();
  config.heads = arch.heads();
  config.head_dim = arch.head_dim();
  config.relation_layers = arch.relation_layers();
  config.num_actions = arch.num_actions();
  return config;
}

uavcr::v1::DgnArchitecture ArchitectureFromDgnConfig(const uavcr::DgnConfig& config) {
  uavcr::v1::DgnArchitecture arch;
  arch.set_obs_dim(config.obs_dim);
  arch.set_encoder_hidden_dim(config.encoder_hidden_dim);
  arch.set_hidden_dim(config.hidden_dim);
  arch.set_heads(config.heads);
  arch.set_head_dim(config.head_dim);
  arch.set_relation_layers(config.relation_layers);
  arch.set_num_actions(config.num_actions);
  return arch;
}

std::vector<ModelVersionRef> ScanModelVersions(const fs::path& root, std::string_view name) {
  std::vector<ModelVersionRef> versions;
  for (const fs::path& dir : Subdirectories(root / name)) {
    if (std::optional<ModelVersionRef> ref = CompleteVersion(dir, std::string(name))) {
      versions.push_back(std::move(*ref));
    }
  }
  std::sort(
      versions.begin(), versions.end(),
      [](const ModelVersionRef& a, const ModelVersionRef& b) { return a.version < b.version; });
  return versions;
}

std::vector<ModelVersionRef> ScanModelRoot(const fs::path& root) {
  std::vector<ModelVersionRef> all;
  for (const fs::path& model_dir : Subdirectories(root)) {
    const std::string name = model_dir.filename().string();
    if (name.empty() || name[0] == '.') continue;
    for (ModelVersionRef& ref : ScanModelVersions(root, name)) all.push_back(std::move(ref));
  }
  std::sort(all.begin(), all.end(), [](const ModelVersionRef& a, const ModelVersionRef& b) {
    return std::tie(a.name, a.version) < std::tie(b.name, b.version);
  });
  return all;
}

absl::StatusOr<uavcr::v1::ModelInfo> ReadModelInfo(const fs::path& version_dir) {
  const fs::path json_path = version_dir / kModelInfoFileName;
  absl::StatusOr<std::string> json = ReadFileBytes(json_path, kMaxModelJsonBytes);
  if (!json.ok()) return json.status();
  uavcr::v1::ModelInfo info;
  // Newer writers may add fields; the checks below cover every field this reader needs.
  const absl::Status status = io::JsonToMessage(*json, &info, io::UnknownFields::kIgnore);
  if (!status.ok()) return Invalid(json_path, std::string(status.message()));
  return info;
}

absl::StatusOr<std::string> ModelInfoToJson(const uavcr::v1::ModelInfo& info) {
  return io::MessageToJson(info);
}

absl::StatusOr<LoadedModel> LoadModel(const fs::path& version_dir) {
  const fs::path json_path = version_dir / kModelInfoFileName;
  absl::StatusOr<uavcr::v1::ModelInfo> parsed = ReadModelInfo(version_dir);
  if (!parsed.ok()) return parsed.status();
  LoadedModel model;
  model.info = *std::move(parsed);
  model.dir = version_dir;
  const uavcr::v1::ModelInfo& info = model.info;

  // The directory's own name, when it is a version, must be the recorded one.
  if (std::optional<int64_t> dir_version = ParseVersionName(version_dir.filename().string())) {
    if (info.version() != *dir_version) {
      return Invalid(json_path, absl::StrCat("version=", info.version(), " but the directory is ",
                                             *dir_version));
    }
  }
  if (info.kind() != "dgn") {
    return Invalid(json_path, absl::StrCat("kind=\"", info.kind(), "\", expected \"dgn\""));
  }
  absl::StatusOr<ActionSet> actions = ActionSetFromInfo(info);
  if (!actions.ok()) return Invalid(json_path, std::string(actions.status().message()));
  model.actions = *std::move(actions);
  std::vector<std::string> expected_actions;
  for (const ActionSpec& a : model.actions.specs()) expected_actions.push_back(a.name);
  constexpr char kNoSpecs[] =
      " (no action_specs: a model.json without them reads as the paper's three actions)";
  if (!std::equal(info.actions().begin(), info.actions().end(), expected_actions.begin(),
                  expected_actions.end())) {
    return Invalid(
        json_path,
        absl::StrCat("actions=[", absl::StrJoin(info.actions(), ", "), "], expected [",
                     absl::StrJoin(expected_actions, ", "), "]",
                     info.action_specs_size() > 0 ? " (the names of action_specs)" : kNoSpecs));
  }
  const std::optional<FeatureSet> features = ParseFeatureSet(info.feature_set());
  if (!features) {
    return Invalid(json_path, absl::StrCat("unknown feature_set \"", info.feature_set(), "\""));
  }
  model.feature_set = *features;
  if (!info.has_architecture()) return Invalid(json_path, "architecture is missing");
  const DgnConfig config = DgnConfigFromArchitecture(info.architecture());
  if (std::string problem = ValidateDgnConfig(config); !problem.empty()) {
    return Invalid(json_path, absl::StrCat("architecture: ", problem));
  }
  if (config.obs_dim != FeatureDim(*features)) {
    return Invalid(json_path,
                   absl::StrCat("architecture.obs_dim=", config.obs_dim, " but feature_set \"",
                                info.feature_set(), "\" has ", FeatureDim(*features), " features"));
  }
  if (config.num_actions != model.actions.size()) {
    return Invalid(json_path,
                   absl::StrCat("architecture.num_actions=", config.num_actions,
                                " but the action "
                                "set has ",
                                model.actions.size(), " actions",
                                info.action_specs_size() > 0 ? " (action_specs)" : kNoSpecs));
  }
  const std::pair<const char*, double> separation[] = {{"radius_m", info.radius_m()},
                                                       {"half_height_m", info.half_height_m()},
                                                       {"lookahead_s", info.lookahead_s()}};
  for (const auto& [name, value] : separation) {
    if (!(std::isfinite(value) && value > 0.0)) {
      return Invalid(json_path, absl::StrCat(name, "=", value, " must be positive"));
    }
  }
  model.separation.radius_m = info.radius_m();
  model.separation.half_height_m = info.half_height_m();
  model.separation.lookahead_s = info.lookahead_s();

  // Weights: size and checksum before parsing.
  if (!IsPlainFileName(info.weights_file())) {
    return Invalid(json_path, absl::StrCat("weights_file=\"", info.weights_file(),
                                           "\" is not a file name in the version directory"));
  }
  if (!IsLowerHex(info.weights_sha256(), 64)) {
    return Invalid(json_path, absl::StrCat("weights_sha256=\"", info.weights_sha256(),
                                           "\" is not 64 lowercase hex digits"));
  }
  const fs::path weights_path = version_dir / info.weights_file();
  absl::StatusOr<std::string> bytes = ReadFileBytes(weights_path);
  if (!bytes.ok()) return bytes.status();
  if (static_cast<int64_t>(bytes->size()) != info.weights_bytes()) {
    return absl::DataLossError(
        absl::StrCat(weights_path.string(), ": ", bytes->size(),
                     " bytes, model.json records weights_bytes=", info.weights_bytes()));
  }
  if (const std::string sha = Sha256Hex(*bytes); sha != info.weights_sha256()) {
    return absl::DataLossError(absl::StrCat(weights_path.string(), ": SHA-256 ", sha,
                                            " does not match weights_sha256 ",
                                            info.weights_sha256()));
  }
  absl::StatusOr<NamedTensors> tensors = ParseWeights(*bytes, weights_path.string());
  if (!tensors.ok()) return tensors.status();
  std::string error;
  std::shared_ptr<const DgnEigen> net = DgnEigen::Create(config, *std::move(tensors), &error);
  if (net == nullptr) return Invalid(weights_path, error);

  // Golden cases: the model must compute what its writer computed.
  if (info.golden_size() == 0) return Invalid(json_path, "no golden cases");
  for (int g = 0; g < info.golden_size(); ++g) {
    const uavcr::v1::GoldenCase& golden = info.golden(g);
    const int64_t n = golden.agents();
    const std::string where = absl::StrCat("golden[", g, "] (", n, " agents)");
    if (n < 1 || n > 1024) {
      return Invalid(json_path, absl::StrCat(where, ": agents must be in [1, 1024]"));
    }
    if (golden.observations_size() != n * config.obs_dim || golden.adjacency_size() != n * n ||
        golden.q_values_size() != n * config.num_actions) {
      return Invalid(json_path, absl::StrCat(where, ": ", golden.observations_size(),
                                             " observations, ", golden.adjacency_size(),
                                             " adjacency and ", golden.q_values_size(),
                                             " q_values; expected ", n * config.obs_dim, ", ",
                                             n * n, " and ", n * config.num_actions));
    }
    const FeatureMatrix obs =
        Eigen::Map<const FeatureMatrix>(golden.observations().data(), n, config.obs_dim);
    const FeatureMatrix adjacency =
        Eigen::Map<const FeatureMatrix>(golden.adjacency().data(), n, n);
    const FeatureMatrix q = net->Forward(obs, adjacency);
    for (int64_t i = 0; i < q.size(); ++i) {
      const float expected = golden.q_values(static_cast<int>(i));
      const float diff = std::abs(q.data()[i] - expected);
      if (!(diff <= kGoldenTolerance)) {
        return Invalid(json_path, absl::StrCat(where, ": Q[", i / config.num_actions, "][",
                                               i % config.num_actions, "]=", q.data()[i],
                                               " but the file expects ", expected, " (tolerance ",
                                               kGoldenTolerance, ")"));
      }
    }
  }
  model.net = net;
  model.policy =
      std::make_shared<DgnPolicy>(std::move(net), *features, model.separation, model.actions);
  return model;
}

absl::StatusOr<ActionSet> ActionSetFromInfo(const uavcr::v1::ModelInfo& info) {
  if (info.action_specs_size() == 0) return ActionSet::Paper();
  std::vector<ActionSpec> specs;
  for (const uavcr::v1::ActionSpec& a : info.action_specs()) {
    specs.push_back({a.name(), a.track_change_deg(), a.speed_change_mps(), a.vertical_speed_mps()});
  }
  if (std::string problem = ActionSet::Validate(specs); !problem.empty()) {
    return absl::InvalidArgumentError(problem);
  }
  return ActionSet(std::move(specs));
}

void SetActionSet(const ActionSet& actions, uavcr::v1::ModelInfo* info) {
  info->clear_actions();
  info->clear_action_specs();
  for (const ActionSpec& a : actions.specs()) {
    info->add_actions(a.name);
    uavcr::v1::ActionSpec* spec = info->add_action_specs();
    spec->set_name(a.name);
    spec->set_track_change_deg(a.track_change_deg);
    spec->set_speed_change_mps(a.speed_change_mps);
    spec->set_vertical_speed_mps(a.vertical_speed_mps);
  }
}

}  // namespace uavcr::model
