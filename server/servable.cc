#include "server/servable.h"

#include "core/mvp.h"

namespace uavcr::server {

BaselinePolicies BaselinePolicies::Make(const SeparationParams& separation) {
  BaselinePolicies b;
  b.separation = separation;
  b.none = MakeBaselinePolicy("none", separation);
  b.mvp = MakeBaselinePolicy("mvp", separation);
  b.mvp_continuous = MakeBaselinePolicy("mvp_continuous", separation);
  b.none_shielded = MakeShielded(b.none, separation);
  b.mvp_shielded = MakeShielded(b.mvp, separation);
  b.mvp_continuous_shielded = MakeShielded(b.mvp_continuous, separation);
  return b;
}

const Policy* BaselinePolicies::Get(std::string_view name) const {
  if (name == "none") return none.get();
  if (name == "mvp") return mvp.get();
  if (name == "mvp_continuous") return mvp_continuous.get();
  return nullptr;
}

std::shared_ptr<const ShieldPolicy> BaselinePolicies::GetShielded(std::string_view name) const {
  if (name == "none") return none_shielded;
  if (name == "mvp") return mvp_shielded;
  if (name == "mvp_continuous") return mvp_continuous_shielded;
  return nullptr;
}

}  // namespace uavcr::server
