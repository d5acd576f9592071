#include "simclient/shield_option.h"

namespace uavcr::sim {

std::optional<v1::ShieldMode> ParseShieldMode(std::string_view text) {
  if (text.empty()) return v1::SHIELD_MODE_UNSPECIFIED;
  if (text == "on") return v1::SHIELD_MODE_ON;
  if (text == "off") return v1::SHIELD_MODE_OFF;
  return std::nullopt;
}

ShieldedPolicy SplitShieldSuffix(std::string_view name) {
  if (name.size() >= kShieldSuffix.size() &&
      name.substr(name.size() - kShieldSuffix.size()) == kShieldSuffix) {
    return {std::string(name.substr(0, name.size() - kShieldSuffix.size())), v1::SHIELD_MODE_ON};
  }
  return {std::string(name), v1::SHIELD_MODE_OFF};
}

std::string DecidedBy(const v1::DecisionSource& source) {
  return source.shield() ? source.policy() + std::string(kShieldSuffix) : source.policy();
}

}  // namespace uavcr::sim
