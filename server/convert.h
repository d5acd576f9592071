// Proto <-> core mapping at the service's edge (ARCHITECTURE.md: proto types stop at
// server/). WGS84 states become a Traffic in a local east/north frame, projected to the
// snapshot time; decisions and conflicts go back with tracks converted to true north at each
// UAV's own position.
//
// Preconditions: the snapshot and options passed validation (server/validate.h). Pure
// functions; thread-safe.
#ifndef UAVCR_SERVER_CONVERT_H_
#define UAVCR_SERVER_CONVERT_H_

#include <google/protobuf/repeated_ptr_field.h>

#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "core/conflict_graph.h"
#include "core/cpa.h"
#include "core/geodesy.h"
#include "core/policy.h"
#include "core/traffic.h"
#include "uavcr/v1/advisory_service.pb.h"
#include "uavcr/v1/traffic.pb.h"

namespace uavcr::server {

// The snapshot's time, or `now` when unset.
absl::Time SnapshotTime(const uavcr::v1::TrafficSnapshot& snapshot, absl::Time now);

// Centroid of the snapshot: mean latitude and the circular mean of longitude (so a
// snapshot across the antimeridian is centred on it, not on the Greenwich meridian);
// altitude 0. An empty snapshot gives (0, 0).
GeoPoint SnapshotCentroid(const uavcr::v1::TrafficSnapshot& snapshot);

// options.frame_origin when set, else the centroid.
GeoPoint ResolveFrameOrigin(const uavcr::v1::TrafficSnapshot& snapshot,
                            const uavcr::v1::RequestOptions& options);

// The separation standard of a request: `defaults` with the set overrides applied.
SeparationParams ResolveSeparation(const SeparationParams& defaults,
                                   const uavcr::v1::RequestOptions& options);

// Traffic in `frame`: position from latitude/longitude/altitude, tracks (current and
// intended; intended defaults to the current) converted to the frame's grid at the UAV's
// measured position, vertical speed defaulting to 0, cooperative defaulting to true; each
// state measured at measured_at is moved linearly to `snapshot_time` (as DAIDALUS does with
// traffic). Fails (InvalidArgument naming the UAV) only when a value cannot be projected,
// e.g. a track at a pole.
absl::StatusOr<Traffic> SnapshotToTraffic(const uavcr::v1::TrafficSnapshot& snapshot,
                                          const LocalFrame& frame, absl::Time snapshot_time);

// Conflicts (in graph edge order, so index k of the output is edge k) and compound
// conflicts.
void ConflictsToProto(const Traffic& traffic, const ConflictGraph& graph,
                      google::protobuf::RepeatedPtrField<uavcr::v1::Conflict>* out);
void CompoundConflictsToProto(const Traffic& traffic,
                              const std::vector<CompoundConflict>& compounds,
                              google::protobuf::RepeatedPtrField<uavcr::v1::CompoundConflict>* out);

// One Advisory per advised UAV (in traffic order). Target tracks go back to true north at
// the UAV's position in the request (the point its track was converted at); the delta is
// target minus the request's track, both true (the grid delta of the policy up to the
// projection's angular distortion, about 1e-4 degrees 20 km from the origin). `continuous` marks a
// policy whose target track is free (action TRACK), except for advisories the shield changed
// (discrete turns). The shield's fields (shield_changed, predicted_min_separation_m) are
// copied from the decision. `with_conflict_indices`: fill conflict_indices
// (false when the graph is omitted). `actions`: the policy's set; beyond the paper's set an
// action from index 3 is ADVISORY_ACTION_SET_ACTION, and every discrete advisory carries
// action_name and action_index. target_speed_mps / target_vertical_speed_mps are copied
// where the decision sets them (never for the paper's set), so a 3-action model's answer
// is what it always was.
void DecisionToProto(const uavcr::v1::TrafficSnapshot& snapshot, const Traffic& traffic,
                     const LocalFrame& frame, const ConflictGraph& graph, const Decision& decision,
                     bool continuous, bool with_conflict_indices,
                     google::protobuf::RepeatedPtrField<uavcr::v1::Advisory>* out,
                     const ActionSet& actions = ActionSet::Paper());

}  // namespace uavcr::server

#endif  // UAVCR_SERVER_CONVERT_H_
