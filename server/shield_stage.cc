#include "server/shield_stage.h"

#include <algorithm>
#include <chrono>
#include <string>
#include <utility>

#include "absl/strings/str_cat.h"

namespace uavcr::server {
namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void CountOverrides(StagedDecision* out) {
  for (const UavDecision& d : out->decision.uavs) {
    if (d.advised && d.shield_changed) ++out->shield_overrides;
  }
}

}  // namespace

bool ShieldOn(uavcr::v1::ShieldMode requested, bool server_default) {
  switch (requested) {
    case uavcr::v1::SHIELD_MODE_ON:
      return true;
    case uavcr::v1::SHIELD_MODE_OFF:
      return false;
    default:
      return server_default;
  }
}

absl::StatusOr<StagedDecision> DecideInStages(const Policy& policy, const ShieldPolicy* shield,
                                              std::string_view name, const ConflictGraph& graph,
                                              const Traffic& traffic,
                                              const ParallelRunner* runner) {
  StagedDecision out;
  if (shield != nullptr && runner != nullptr && &shield->inner() == &policy) {
    // The shield forms its clusters and checks those the policy has decided while it decides
    // the others: the shield stage is what the verdict took beyond the policy's last component.
    ShieldPolicy::OverlapTiming timing;
    out.decision = shield->DecideOverlapped(graph, traffic, runner, &timing);
    out.policy_s = timing.policy_s;
    out.shield_s = std::max(0.0, timing.total_s - timing.policy_s);
    out.overlapped = timing.overlapped;
    CountOverrides(&out);
    return out;
  }
  const Clock::time_point t0 = Clock::now();
  out.decision = policy.Decide(graph, traffic);
  out.policy_s = Since(t0);
  if (out.decision.uavs.size() != traffic.uavs.size()) {
    return absl::InternalError(absl::StrCat("policy ", std::string(name), " returned ",
                                            out.decision.uavs.size(), " decisions for ",
                                            traffic.uavs.size(), " UAVs"));
  }
  if (shield == nullptr) return out;
  const Clock::time_point t1 = Clock::now();
  out.decision = shield->Verify(graph, traffic, std::move(out.decision), runner);
  out.shield_s = Since(t1);
  CountOverrides(&out);
  return out;
}

}  // namespace uavcr::server
