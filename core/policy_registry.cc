#include "core/policy_registry.h"

#include <algorithm>
#include <stdexcept>

#include "core/mvp.h"

namespace uavcr {

const PolicyRegistry& PolicyRegistry::Baselines() {
  static const PolicyRegistry* const baselines = [] {
    auto* registry = new PolicyRegistry();
    registry->Register(kNonePolicyName,
                       [](const SeparationParams&) { return std::make_unique<NonePolicy>(); });
    registry->Register(kMvpPolicyName,
                       [](const SeparationParams&) { return std::make_unique<MvpPolicy>(); });
    registry->Register(kMvpContinuousPolicyName, [](const SeparationParams&) {
      return std::make_unique<MvpPolicy>(MvpOptions{.continuous = true});
    });
    return registry;
  }();
  return *baselines;
}

PolicyRegistry PolicyRegistry::BaselinesFor(const ActionSet& actions) {
  if (actions == ActionSet::Paper()) return Baselines();
  PolicyRegistry registry;
  registry.Register(kNonePolicyName, [actions](const SeparationParams&) {
    return std::make_unique<NonePolicy>(actions);
  });
  registry.Register(kMvpPolicyName, [actions](const SeparationParams&) {
    return std::make_unique<MvpPolicy>(MvpOptions{.actions = actions});
  });
  registry.Register(kMvpContinuousPolicyName, [actions](const SeparationParams&) {
    return std::make_unique<MvpPolicy>(MvpOptions{.continuous = true, .actions = actions});
  });
  return registry;
}

void PolicyRegistry::Register(std::string name, Factory factory) {
  for (auto& [registered, f] : factories_) {
    if (registered == name) {
      f = std::move(factory);
      return;
    }
  }
  factories_.emplace_back(std::move(name), std::move(factory));
}

bool PolicyRegistry::Contains(std::string_view name) const {
  return std::any_of(factories_.begin(), factories_.end(),
                     [name](const auto& entry) { return entry.first == name; });
}

std::vector<std::string> PolicyRegistry::Names() const {
  std::vector<std::string> names;
  names.reserve(factories_.size());
  for (const auto& entry : factories_) names.push_back(entry.first);
  return names;
}

std::unique_ptr<Policy> PolicyRegistry::Make(std::string_view name,
                                             const SeparationParams& separation,
                                             std::string* error) const {
  for (const auto& [registered, factory] : factories_) {
    if (registered != name) continue;
    std::unique_ptr<Policy> policy = factory(separation);
    if (policy == nullptr || policy->Name() != registered) {
      throw std::logic_error("PolicyRegistry: the factory of \"" + registered + "\" built " +
                             (policy ? "\"" + policy->Name() + "\"" : "nothing"));
    }
    return policy;
  }
  if (error != nullptr) {
    std::string known;
    for (const auto& entry : factories_) known += (known.empty() ? "" : ", ") + entry.first;
    *error = "unknown policy \"" + std::string(name) + "\" (known: " + known + ")";
  }
  return nullptr;
}

}  // namespace uavcr
