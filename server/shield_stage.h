// The decide step of a request in two timed stages: the policy's proposal, then the
// verifying shield's verdict on it (core/shield.h) when the request is shielded. The result
// equals ShieldPolicy::Decide bit for bit; only the timing is split.
//
// Pure functions of their arguments; thread-safe as the policies are.
#ifndef UAVCR_SERVER_SHIELD_STAGE_H_
#define UAVCR_SERVER_SHIELD_STAGE_H_

#include <string_view>

#include "absl/status/statusor.h"
#include "core/conflict_graph.h"
#include "core/policy.h"
#include "core/shield.h"
#include "core/traffic.h"
#include "uavcr/v1/advisory_service.pb.h"

namespace uavcr::server {

// Whether a request is shielded: RequestOptions.shield when set, else the server's default.
// Precondition: `requested` is a valid ShieldMode (ValidateOptions checks it).
bool ShieldOn(uavcr::v1::ShieldMode requested, bool server_default);

struct StagedDecision {
  Decision decision;
  double policy_s = 0.0;   // the policy's Decide (overlapped: until its last component)
  double shield_s = 0.0;   // the shield's Verify, or what it took beyond the policy's
                           // when overlapped; 0 without a shield
  int shield_overrides = 0;  // advised UAVs whose advisory the shield changed
  bool overlapped = false;   // the shield checked clusters while the policy decided others
};

// `policy` decides; then `shield`, when non-null, verifies the proposal (its inner policy
// should be `policy`: Verify uses only the graph, its separation and the traffic), its
// clusters spread over `runner` when non-null (ShieldPolicy::Verify). With a runner and
// `policy` the shield's own inner policy, the two overlap (ShieldPolicy::DecideOverlapped,
// the same verdict). INTERNAL, naming
// `name`, when the policy returns other than one decision per UAV.
absl::StatusOr<StagedDecision> DecideInStages(const Policy& policy, const ShieldPolicy* shield,
                                              std::string_view name, const ConflictGraph& graph,
                                              const Traffic& traffic,
                                              const ParallelRunner* runner = nullptr);

}  // namespace uavcr::server

#endif  // UAVCR_SERVER_SHIELD_STAGE_H_
