#include "server/fallback_policy.h"

namespace uavcr::server {

std::string_view FallbackPolicyName(FallbackPolicy policy) {
  switch (policy) {
    case FallbackPolicy::kMvp:
      return "mvp";
    case FallbackPolicy::kNone:
      return "none";
    case FallbackPolicy::kUnavailable:
      return "unavailable";
  }
  return "mvp";
}

}  // namespace uavcr::server
