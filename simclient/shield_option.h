// How the client's commands name the verifying shield (RequestOptions.shield):
//   `load --shield on|off` sets the mode of every request ("" = the server's default);
//   `fly --policy NAME[+shield]` flies NAME with the shield off, NAME+shield with it on, so
//   that a plain name keeps the unshielded figures whatever the server's default, and
//   "dgn+shield", "mvp+shield", ... are the keys of `uavcr-train eval`.
#ifndef UAVCR_SIMCLIENT_SHIELD_OPTION_H_
#define UAVCR_SIMCLIENT_SHIELD_OPTION_H_

#include <optional>
#include <string>
#include <string_view>

#include "core/shield.h"
#include "uavcr/v1/advisory_service.pb.h"

namespace uavcr::sim {

// "" -> UNSPECIFIED, "on" -> ON, "off" -> OFF; nullopt for anything else.
std::optional<v1::ShieldMode> ParseShieldMode(std::string_view text);

struct ShieldedPolicy {
  std::string policy;  // RequestOptions.policy ("" = the active model)
  v1::ShieldMode shield = v1::SHIELD_MODE_OFF;
};
// "mvp+shield" -> {"mvp", ON}; "mvp" -> {"mvp", OFF}; "+shield" -> {"", ON} (the active
// model, shielded); "" -> {"", OFF}.
ShieldedPolicy SplitShieldSuffix(std::string_view name);

// The name of what decided a response: DecisionSource.policy, + "+shield" when the shield
// checked it (DecisionSource.shield).
std::string DecidedBy(const v1::DecisionSource& source);

}  // namespace uavcr::sim

#endif  // UAVCR_SIMCLIENT_SHIELD_OPTION_H_
