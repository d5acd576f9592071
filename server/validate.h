// Request validation: every field of a snapshot and of the request options is checked before
// any of it reaches core/, so the pipeline only ever sees finite, in-range values.
//
// Errors are INVALID_ARGUMENT naming the UAV and the field, e.g.
//   uavs[3] "DR-17": ground_speed_mps=-2 is negative
// except the size limits (too many UAVs, too many candidate pairs), which are
// RESOURCE_EXHAUSTED. Pure functions of their arguments (the clock comes in as `now`);
// thread-safe.
#ifndef UAVCR_SERVER_VALIDATE_H_
#define UAVCR_SERVER_VALIDATE_H_

#include <cstdint>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "core/cpa.h"
#include "core/geodesy.h"
#include "core/traffic.h"
#include "uavcr/v1/advisory_service.pb.h"
#include "uavcr/v1/traffic.pb.h"

namespace uavcr::server {

struct ValidationLimits {
  // More UAVs than this is RESOURCE_EXHAUSTED (--max-uavs).
  int max_uavs = 20000;
  int max_id_bytes = 64;
  // Altitude, metres (a UAS below the Dead Sea or above 20 km is a wrong datum or unit).
  double min_altitude_m = -500.0;
  double max_altitude_m = 20000.0;
  // Ground speed above this is absurd for UAS traffic (and for most manned traffic near it).
  double max_ground_speed_mps = 150.0;
  double max_vertical_speed_mps = 50.0;
  // A state measured longer than this before the snapshot time is refused (--max-state-age),
  // and one measured more than max_clock_skew after it.
  absl::Duration max_state_age = absl::Seconds(10);
  absl::Duration max_clock_skew = absl::Seconds(2);
  // A snapshot time further than this from the server clock is refused; zero = no check
  // (--max-snapshot-skew). Generous by default so replayed scenarios can send synthetic
  // times near now.
  absl::Duration max_snapshot_skew = absl::Hours(24);
  // Every UAV must lie within max_extent_m / 2 of the frame origin: there the error of the
  // local projection stays far below a metre (core/geodesy.h: about 3 cm at 100 km).
  double max_extent_m = 200000.0;
  // Bounds of the per-request separation overrides.
  double min_radius_m = 10.0;
  double max_radius_m = 10000.0;
  double min_half_height_m = 1.0;
  double max_half_height_m = 3000.0;
  double min_lookahead_s = 0.0;
  double max_lookahead_s = 600.0;
  // Upper bound of UAV pairs close enough to conflict within the look-ahead (a cheap grid
  // count before detection). Bounds the work and memory of one request: a snapshot of
  // thousands of UAVs stacked on one spot is refused, not computed (RESOURCE_EXHAUSTED).
  int64_t max_candidate_pairs = 10'000'000;
};

// Policy names a request may ask for: "", "dgn", "mvp", "mvp_continuous", "none".
bool IsKnownPolicyName(std::string_view name);

// options.policy, options.shield (a known ShieldMode), options.separation (each override
// finite and within its bounds) and options.frame_origin (finite, lat [-90, 90], lon
// [-180, 180]).
absl::Status ValidateOptions(const uavcr::v1::RequestOptions& options,
                             const ValidationLimits& limits);

// The snapshot: its time against `now`, the number of UAVs, then every state: id (non-empty,
// at most max_id_bytes, unique), latitude, longitude, altitude, track, ground speed,
// vertical speed and intended track (finite, in range), measured_at (valid, not older than
// max_state_age nor later than max_clock_skew relative to the snapshot time).
absl::Status ValidateSnapshot(const uavcr::v1::TrafficSnapshot& snapshot,
                              const ValidationLimits& limits, absl::Time now);

// Every UAV within max_extent_m / 2 of `origin` (chord distance on the ellipsoid).
absl::Status ValidateExtent(const uavcr::v1::TrafficSnapshot& snapshot, const GeoPoint& origin,
                            const ValidationLimits& limits);

// Counts the pairs of `traffic` that could conflict within the look-ahead (same or adjacent
// cell of a grid whose cell is radius + look-ahead x 2 x the fastest speed) and refuses more
// than max_candidate_pairs with RESOURCE_EXHAUSTED.
absl::Status ValidatePairBudget(const Traffic& traffic, const SeparationParams& separation,
                                const ValidationLimits& limits);

// `uavs[3] "DR-17"`: the label of a UAV in messages (id escaped, long ids shortened).
std::string UavLabel(int index, absl::string_view id);

}  // namespace uavcr::server

#endif  // UAVCR_SERVER_VALIDATE_H_
