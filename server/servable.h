// What a request runs on: a loaded model version (built once at load, immutable, shared by
// every request that holds it: a request keeps the servable it started with even when another
// one is activated meanwhile), and the baseline policies (they resolve for the standard of
// each request's conflict graph). A model carries baselines of its own action set, so that a
// request for "mvp" or "mvp+shield" while it serves is the policy `uavcr-train eval` puts
// beside it; without a model the server's own act with the paper's set.
#ifndef UAVCR_SERVER_SERVABLE_H_
#define UAVCR_SERVER_SERVABLE_H_

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/action_set.h"
#include "core/cpa.h"
#include "core/policy.h"
#include "core/shield.h"
#include "uavcr/v1/model.pb.h"

namespace uavcr::server {

// A model version's identity: <model root>/<name>/<version>.
struct ModelVersionId {
  std::string name;
  int64_t version = 0;

  friend bool operator==(const ModelVersionId& a, const ModelVersionId& b) {
    return a.name == b.name && a.version == b.version;
  }
  friend bool operator<(const ModelVersionId& a, const ModelVersionId& b) {
    return a.name != b.name ? a.name < b.name : a.version < b.version;
  }
  std::string ToString() const { return name + "/" + std::to_string(version); }
};

// A complete version found on disk (or named by an admin call).
struct ModelVersionPath {
  ModelVersionId id;
  std::filesystem::path dir;
};

// One of each of core's baselines acting with `actions` (PolicyRegistry::BaselinesFor), built
// once, each also wrapped by the verifying shield. Immutable.
class BaselinePolicies {
 public:
  explicit BaselinePolicies(const ActionSet& actions = ActionSet::Paper());
  // "none", "mvp", "mvp_continuous"; nullptr for any other name.
  const Policy* Get(std::string_view name) const;
  // The shielded twin of Get(name) (name + "+shield"); null for any other name.
  std::shared_ptr<const ShieldPolicy> GetShielded(std::string_view name) const;
  // In the registry's order; then the same shielded.
  const std::vector<std::shared_ptr<const Policy>>& all() const { return policies_; }
  const std::vector<std::shared_ptr<const ShieldPolicy>>& all_shielded() const {
    return shielded_;
  }

 private:
  std::vector<std::shared_ptr<const Policy>> policies_;
  std::vector<std::shared_ptr<const ShieldPolicy>> shielded_;  // shielded_[i] wraps policies_[i]
};

struct ServableModel {
  ModelVersionId id;
  std::filesystem::path dir;
  uavcr::v1::ModelInfo info;
  // The standard the model was trained for: the defaults of requests it serves.
  SeparationParams separation;
  // The DGN (thread-safe, const), and the same wrapped by the shield (core MakeShielded). The
  // loader sets both; a servable missing either is refused per request (INTERNAL), so that
  // no request builds a shield of its own.
  std::shared_ptr<const Policy> policy;
  std::shared_ptr<const ShieldPolicy> shielded_policy;
  // The baselines with the model's action set. The loader sets them (its warm-up refuses a
  // servable without); ChoosePolicy takes the server's for one built elsewhere without them.
  std::shared_ptr<const BaselinePolicies> baselines;
};

}  // namespace uavcr::server

#endif  // UAVCR_SERVER_SERVABLE_H_
