// Core traffic <-> the public API's messages, as an integrator's client would write it:
// local east/north states become WGS84 positions and true tracks through the traffic's own
// LocalFrame, and the service's advisories become a core Decision by UAV id.
//
// Pure functions; thread-safe.
#ifndef UAVCR_SIMCLIENT_TRAFFIC_MAPPING_H_
#define UAVCR_SIMCLIENT_TRAFFIC_MAPPING_H_

#include "absl/status/statusor.h"
#include "core/geodesy.h"
#include "core/policy.h"
#include "core/traffic.h"
#include "uavcr/v1/advisory_service.pb.h"
#include "uavcr/v1/traffic.pb.h"

namespace uavcr::sim {

v1::GeoPoint GeoToProto(const GeoPoint& p);
GeoPoint GeoFromProto(const v1::GeoPoint& p);

// One UAV: position through frame.ToGeo, tracks (current and intended) through
// frame.TrackToTrue at the UAV's position, wrapped to [0, 360); longitude wrapped to
// [-180, 180). vertical_speed_mps and intended_track_deg are always set; `cooperative` is
// set (to false) only for non-cooperative traffic, as the API's default is cooperative.
void UavToProto(const UavState& uav, const LocalFrame& frame, v1::UavState* out);
// The inverse: unset vertical speed = 0, unset intended track = the current track, unset
// cooperative = true. No validation (the service validates what it receives).
UavState UavFromProto(const v1::UavState& uav, const LocalFrame& frame);

// The snapshot of `traffic` (time left unset: the server's receive time, which the service
// accepts by definition; states carry no measured_at, i.e. they are at the snapshot time).
void TrafficToSnapshot(const Traffic& traffic, v1::TrafficSnapshot* out);
// Traffic in the frame around `origin` from a snapshot.
Traffic TrafficFromSnapshot(const v1::TrafficSnapshot& snapshot, const GeoPoint& origin);

// The decision the service's advisories stand for, for the traffic they answer. UAVs without
// an advisory hold their track (not advised). LEFT / NONE / RIGHT: the track of `traffic`
// plus the turn step (ActionDeltaDeg when delta_track_deg matches it to 1e-6 deg, else
// delta_track_deg as given), wrapped to [0, 360), so a client applies exactly what an
// in-process policy computes from the same state; TRACK (continuous policies):
// target_track_deg turned into the local grid at the UAV's position, the action being the
// one the scores pick (ties: NONE, then LEFT, as in core/mvp.h), or the side of the turn
// without scores. Scores are copied when three are given.
// Fails, naming the advisory, on an unknown or repeated UAV id or an unspecified action.
absl::StatusOr<Decision> DecisionFromResponse(const v1::GetAdvisoriesResponse& response,
                                              const Traffic& traffic);

}  // namespace uavcr::sim

#endif  // UAVCR_SIMCLIENT_TRAFFIC_MAPPING_H_
