// The service's advisories as a core Decision by UAV id, as an integrator's client would
// apply them (the traffic itself goes out through io/uav_mapping.h).
//
// Pure functions; thread-safe.
#ifndef UAVCR_SIMCLIENT_TRAFFIC_MAPPING_H_
#define UAVCR_SIMCLIENT_TRAFFIC_MAPPING_H_

#include "absl/status/statusor.h"
#include "core/policy.h"
#include "core/traffic.h"
#include "uavcr/v1/advisory_service.pb.h"

namespace uavcr::sim {

// The decision the service's advisories stand for, for the traffic they answer. UAVs without
// an advisory hold their track (not advised). LEFT / NONE / RIGHT: the track of `traffic`
// plus the turn step (ActionDeltaDeg when delta_track_deg matches it to 1e-6 deg, else
// delta_track_deg as given), wrapped to [0, 360), so a client applies exactly what an
// in-process policy computes from the same state; TRACK (continuous policies):
// target_track_deg turned into the local grid at the UAV's position, the action being the
// one the scores pick (ties: NONE, then LEFT, as in core/mvp.h), or the side of the turn
// without scores. SET_ACTION (a model's action beyond the paper's three): action_index, the
// track plus delta_track_deg (snapped to 1e-6 deg). target_speed_mps and
// target_vertical_speed_mps are copied where set. Scores are copied when 3 to kMaxActions
// are given, and so are the shield's fields
// (shield_changed, predicted_min_separation_m, the response's unresolvable_components).
// Fails, naming the advisory, on an unknown or repeated UAV id or an unspecified action.
absl::StatusOr<Decision> DecisionFromResponse(const v1::GetAdvisoriesResponse& response,
                                              const Traffic& traffic);

}  // namespace uavcr::sim

#endif  // UAVCR_SIMCLIENT_TRAFFIC_MAPPING_H_
