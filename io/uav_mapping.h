// Core traffic <-> the public API's traffic messages, as an integrator's client would write
// it: local east/north states become WGS84 positions and true tracks through the traffic's
// own LocalFrame. Scenario files (io/scenario_file.h), the simulated-traffic
// client's snapshots and the service's reading of them (server/convert.cc, which validates
// first and adds the projection of measured_at) all go through here.
//
// Pure functions; thread-safe.
#ifndef UAVCR_IO_UAV_MAPPING_H_
#define UAVCR_IO_UAV_MAPPING_H_

#include "core/geodesy.h"
#include "core/traffic.h"
#include "uavcr/v1/traffic.pb.h"

namespace uavcr::io {

v1::GeoPoint GeoToProto(const GeoPoint& p);
GeoPoint GeoFromProto(const v1::GeoPoint& p);

// One UAV: position through frame.ToGeo, tracks (current and intended) through
// frame.TrackToTrue at the UAV's position, wrapped to [0, 360); longitude wrapped to
// [-180, 180). vertical_speed_mps and intended_track_deg are always set; `cooperative` is
// set (to false) only for non-cooperative traffic, as the API's default is cooperative.
// Route waypoints through frame.ToGeo, in order.
void UavToProto(const UavState& uav, const LocalFrame& frame, v1::UavState* out);
// The inverse: unset vertical speed = 0, unset intended track = the current track, unset
// cooperative = true. No validation (the service validates what it receives).
UavState UavFromProto(const v1::UavState& uav, const LocalFrame& frame);

// The snapshot of `traffic` (time left unset: the server's receive time, which the service
// accepts by definition; states carry no measured_at, i.e. they are at the snapshot time).
void TrafficToSnapshot(const Traffic& traffic, v1::TrafficSnapshot* out);
// Traffic in the frame around `origin` from a snapshot.
Traffic TrafficFromSnapshot(const v1::TrafficSnapshot& snapshot, const GeoPoint& origin);

}  // namespace uavcr::io

#endif  // UAVCR_IO_UAV_MAPPING_H_
