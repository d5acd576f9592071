#include "model/model_writer.h"

#include <unistd.h>

#include <atomic>
#include <fstream>
#include <system_error>

#include "absl/strings/str_cat.h"
#include "core/random.h"
#include "model/model_store.h"
#include "model/sha256.h"
#include "model/weights_file.h"

namespace uavcr::model {

namespace {

namespace fs = std::filesystem;

// Uniform in [0, 1) with 24 random bits (exact in float).
float Uniform01(uint64_t* state) { return UnitFloat(SplitMix64(state)); }

bool IsModelName(const std::string& name) {
  return !name.empty() && name.size() <= 255 && name[0] != '.' &&
         name.find_first_of("/\\") == std::string::npos && name.find('\0') == std::string::npos;
}

absl::Status WriteText(const fs::path& path, std::string_view text) {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) return absl::UnavailableError(absl::StrCat(path.string(), ": cannot create"));
  file.write(text.data(), static_cast<std::streamsize>(text.size()));
  file.close();
  if (!file) return absl::UnavailableError(absl::StrCat(path.string(), ": write failed"));
  return absl::OkStatus();
}

// Removes the temporary directory on every early return.
class TempDir {
 public:
  explicit TempDir(fs::path path) : path_(std::move(path)) {}
  ~TempDir() {
    if (!path_.empty()) {
      std::error_code ec;
      fs::remove_all(path_, ec);
    }
  }
  const fs::path& path() const { return path_; }
  void Release() { path_.clear(); }

 private:
  fs::path path_;
};

}  // namespace

std::vector<uavcr::v1::GoldenCase> MakeGoldenCases(const DgnEigen& net,
                                                   const std::vector<int>& agents, uint64_t seed) {
  std::vector<uavcr::v1::GoldenCase> cases;
  uint64_t state = seed;
  const int obs_dim = net.config().obs_dim;
  for (int n : agents) {
    if (n < 1) continue;
    FeatureMatrix obs(n, obs_dim);
    for (int64_t i = 0; i < obs.size(); ++i) obs.data()[i] = 2.0f * Uniform01(&state) - 1.0f;
    FeatureMatrix adjacency = FeatureMatrix::Identity(n, n);
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        const float edge = Uniform01(&state) < 0.5f ? 1.0f : 0.0f;
        adjacency(i, j) = edge;
        adjacency(j, i) = edge;
      }
    }
    const FeatureMatrix q = net.Forward(obs, adjacency);
    uavcr::v1::GoldenCase golden;
    golden.set_agents(n);
    golden.mutable_observations()->Add(obs.data(), obs.data() + obs.size());
    golden.mutable_adjacency()->Add(adjacency.data(), adjacency.data() + adjacency.size());
    golden.mutable_q_values()->Add(q.data(), q.data() + q.size());
    cases.push_back(std::move(golden));
  }
  return cases;
}

int64_t NextFreeVersion(const fs::path& root, std::string_view name) {
  const std::vector<ModelVersionRef> versions = ScanModelVersions(root, name);
  return versions.empty() ? 1 : versions.back().version + 1;
}

absl::StatusOr<fs::path> WriteModelVersion(const fs::path& root, uavcr::v1::ModelInfo info,
                                           const NamedTensors& tensors,
                                           const WriteModelOptions& options) {
  if (!IsModelName(info.name())) {
    return absl::InvalidArgumentError(
        absl::StrCat("model name \"", info.name(),
                     "\" must be 1 to 255 bytes, not start with '.', and have no '/'"));
  }
  if (info.version() < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("model \"", info.name(), "\": version=", info.version(), " must be >= 1"));
  }
  const std::string label = absl::StrCat("model \"", info.name(), "\" version ", info.version());
  if (info.kind().empty()) info.set_kind("dgn");
  if (info.actions_size() == 0 && info.action_specs_size() > 0) {
    for (const auto& spec : info.action_specs()) info.add_actions(spec.name());
  } else if (info.actions_size() == 0) {
    for (int a = 0; a < kNumActions; ++a) info.add_actions(std::string(ActionName(Action(a))));
  }
  if (info.turn_step_deg() == 0.0) info.set_turn_step_deg(ActionDeltaDeg(Action::kRight));
  if (info.weights_file().empty()) info.set_weights_file(std::string(kDefaultWeightsFileName));

  const DgnConfig config = DgnConfigFromArchitecture(info.architecture());
  std::string error;
  std::unique_ptr<DgnEigen> net = DgnEigen::Create(config, tensors, &error);
  if (net == nullptr) {
    return absl::InvalidArgumentError(absl::StrCat(label, ": tensors do not fit: ", error));
  }
  if (info.golden_size() == 0) {
    for (auto& golden : MakeGoldenCases(*net, options.golden_agents, options.golden_seed)) {
      *info.add_golden() = std::move(golden);
    }
  } else {
    for (int g = 0; g < info.golden_size(); ++g) {
      uavcr::v1::GoldenCase* golden = info.mutable_golden(g);
      const int64_t n = golden->agents();
      if (n < 1 || golden->observations_size() != n * config.obs_dim ||
          golden->adjacency_size() != n * n) {
        return absl::InvalidArgumentError(absl::StrCat(
            label, ": golden[", g, "] has ", golden->observations_size(), " observations and ",
            golden->adjacency_size(), " adjacency for ", n, " agents"));
      }
      const FeatureMatrix q = net->Forward(
          Eigen::Map<const FeatureMatrix>(golden->observations().data(), n, config.obs_dim),
          Eigen::Map<const FeatureMatrix>(golden->adjacency().data(), n, n));
      golden->clear_q_values();
      golden->mutable_q_values()->Add(q.data(), q.data() + q.size());
    }
  }

  absl::StatusOr<std::string> weights = SerializeWeights(tensors);
  if (!weights.ok()) return weights.status();
  info.set_weights_sha256(Sha256Hex(*weights));
  info.set_weights_bytes(static_cast<int64_t>(weights->size()));
  absl::StatusOr<std::string> json = ModelInfoToJson(info);
  if (!json.ok()) return json.status();

  const fs::path model_dir = root / info.name();
  const fs::path target = model_dir / std::to_string(info.version());
  std::error_code ec;
  fs::create_directories(model_dir, ec);
  if (ec) return absl::UnavailableError(absl::StrCat(model_dir.string(), ": ", ec.message()));
  if (fs::exists(target, ec) && !options.overwrite) {
    return absl::AlreadyExistsError(absl::StrCat(target.string(), ": already exists"));
  }
  static std::atomic<int> counter{0};
  TempDir temp(model_dir /
               absl::StrCat(".", info.version(), ".tmp-", ::getpid(), "-", counter.fetch_add(1)));
  fs::remove_all(temp.path(), ec);
  if (!fs::create_directory(temp.path(), ec) || ec) {
    return absl::UnavailableError(
        absl::StrCat(temp.path().string(), ": cannot create: ", ec.message()));
  }
  if (absl::Status s = WriteText(temp.path() / info.weights_file(), *weights); !s.ok()) return s;
  if (absl::Status s = WriteText(temp.path() / kModelInfoFileName, *json); !s.ok()) return s;
  // Publish only what the loader accepts.
  if (absl::StatusOr<LoadedModel> check = LoadModel(temp.path()); !check.ok()) {
    return absl::InternalError(
        absl::StrCat(label, ": the written files do not load: ", check.status().ToString()));
  }
  if (options.overwrite) fs::remove_all(target, ec);
  fs::rename(temp.path(), target, ec);
  if (ec) {
    if (std::error_code exists_ec; fs::exists(target, exists_ec)) {
      return absl::AlreadyExistsError(absl::StrCat(target.string(), ": already exists"));
    }
    return absl::UnavailableError(
        absl::StrCat("rename ", temp.path().string(), " -> ", target.string(), ": ", ec.message()));
  }
  temp.Release();
  return target;
}

}  // namespace uavcr::model
