// Policies by name: the one place a name ("none", "mvp", "mvp_continuous", "dgn") becomes a
// Policy. Baselines() knows the geometric baselines of core/mvp.h; the DGN is registered by
// whoever holds a loaded model (core reads no files), e.g. `uavcr-train eval`.
//
// Thread safety: const methods may be called concurrently; Register may not race with them.
#ifndef UAVCR_CORE_POLICY_REGISTRY_H_
#define UAVCR_CORE_POLICY_REGISTRY_H_

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/cpa.h"
#include "core/policy.h"

namespace uavcr {

class PolicyRegistry {
 public:
  // Builds the policy for a separation standard: the DGN normalises its features by it (the
  // model's standard); the baselines resolve for the standard of each decision's conflict
  // graph and do not keep it.
  using Factory = std::function<std::unique_ptr<Policy>(const SeparationParams& separation)>;

  // An empty registry.
  PolicyRegistry() = default;
  // "none", "mvp" and "mvp_continuous", in this order: one process-wide registry, never
  // changed (copy it to register more).
  static const PolicyRegistry& Baselines();
  // The same baselines acting with `actions` (core/mvp.h maps the resolver to any set).
  static PolicyRegistry BaselinesFor(const ActionSet& actions);

  // Adds `name` at the end of Names(), or replaces the factory of a registered name.
  void Register(std::string name, Factory factory);
  bool Contains(std::string_view name) const;
  // Registered names, in the order they were first registered.
  std::vector<std::string> Names() const;
  // A new policy whose Name() is `name`. nullptr for a name that is not registered, with
  // *error (when given) set to `unknown policy "greedy" (known: none, mvp, mvp_continuous)`.
  // A factory whose policy has another name is a programming error (std::logic_error).
  std::unique_ptr<Policy> Make(std::string_view name, const SeparationParams& separation,
                               std::string* error = nullptr) const;

 private:
  std::vector<std::pair<std::string, Factory>> factories_;
};

}  // namespace uavcr

#endif  // UAVCR_CORE_POLICY_REGISTRY_H_
