#include "server/servable.h"

#include "core/policy_registry.h"

namespace uavcr::server {

BaselinePolicies::BaselinePolicies(const ActionSet& actions) {
  const PolicyRegistry registry = PolicyRegistry::BaselinesFor(actions);
  // The baselines take their standard from each conflict graph, not from the factory.
  for (const std::string& name : registry.Names()) {
    policies_.push_back(registry.Make(name, SeparationParams{}));
    shielded_.push_back(MakeShielded(policies_.back()));
  }
}

const Policy* BaselinePolicies::Get(std::string_view name) const {
  for (const auto& p : policies_) {
    if (p->Name() == name) return p.get();
  }
  return nullptr;
}

std::shared_ptr<const ShieldPolicy> BaselinePolicies::GetShielded(std::string_view name) const {
  for (size_t i = 0; i < policies_.size(); ++i) {
    if (policies_[i]->Name() == name) return shielded_[i];
  }
  return nullptr;
}

}  // namespace uavcr::server
