// What answers a request for the active model while no model is active
// (`uavcr-server --fallback-policy`): the geometric resolver, no resolution, or
// UNAVAILABLE with health NOT_SERVING.
#ifndef UAVCR_SERVER_FALLBACK_POLICY_H_
#define UAVCR_SERVER_FALLBACK_POLICY_H_

#include <string_view>

namespace uavcr::server {

enum class FallbackPolicy { kMvp, kNone, kUnavailable };

// "mvp", "none", "unavailable": the flag's values and the admin status's words.
std::string_view FallbackPolicyName(FallbackPolicy policy);

}  // namespace uavcr::server

#endif  // UAVCR_SERVER_FALLBACK_POLICY_H_
