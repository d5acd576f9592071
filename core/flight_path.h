// Where a UAV is during one stretch of time as the simulator flies it (SPEC §1, §4): a turn
// toward a commanded track at the yaw-rate limit along a circular arc, then straight at
// constant speed; altitude changes linearly. This is the one description of motion that the
// simulator's stepping, its continuous-time separation accounting and the shield's predictor
// share, so what the shield predicts is what the simulator flies.
//
// Pure functions, no allocation, thread-safe.
#ifndef UAVCR_CORE_FLIGHT_PATH_H_
#define UAVCR_CORE_FLIGHT_PATH_H_

#include <Eigen/Core>

#include "core/cpa.h"
#include "core/traffic.h"

namespace uavcr {

// One UAV's motion over [0, duration_s] from its state at t = 0: for turn_s seconds it turns
// at turn_rate_deg_per_s (signed: positive = clockwise = increasing track), then it flies
// straight on the track reached. turn_s may be 0 (straight all along) and is never longer
// than duration_s.
struct FlightPath {
  Eigen::Vector2d start_m{0.0, 0.0};  // east, north at t = 0 (local frame)
  double alt_m = 0.0;
  double track_deg = 0.0;  // at t = 0
  double speed_mps = 0.0;
  double vertical_speed_mps = 0.0;
  double turn_rate_deg_per_s = 0.0;
  double turn_s = 0.0;
  double duration_s = 0.0;
};

// The path `uav` flies over duration_s when commanded to commanded_track_deg with the given
// yaw-rate limit (deg/s, > 0): the shorter way round, as Simulator::Step flies it.
FlightPath PlanFlight(const UavState& uav, double commanded_track_deg, double yaw_rate_deg_per_s,
                      double duration_s);

// Position and track at time t in [0, duration_s] (exact on the arc).
Eigen::Vector2d PositionAt(const FlightPath& path, double t_s);
double TrackAt(const FlightPath& path, double t_s);
// The state at the end of the path (position, track, altitude; the rest copied from `uav`).
UavState EndState(const UavState& uav, const FlightPath& path);

// Two paths flown over the same [0, duration] (the shorter of the two durations).
struct PairPassage {
  // Smallest horizontal distance at any instant at which the pair overlaps vertically
  // (|alt gap| < half_height_m); +infinity when it never overlaps vertically.
  double min_distance_m = 0.0;
  double t_min_s = 0.0;  // when that minimum is reached
  // Inside the LoS volume (distance < radius_m and gap < half_height_m) at some instant of
  // [0, duration]; likewise for the NMAC volume.
  bool los = false;
  bool nmac = false;
};

// Exact on straight pieces (closed-form CPA per pair of straight pieces, clipped to the
// vertical-overlap window); on arcs within kArcDistanceTolM of the true minimum.
// Symmetric: PassPair(a, b, p) == PassPair(b, a, p).
PairPassage PassPair(const FlightPath& a, const FlightPath& b, const SeparationParams& params);

// Error bound of PassPair's minimum distance while either UAV is on an arc.
inline constexpr double kArcDistanceTolM = 0.05;

}  // namespace uavcr

#endif  // UAVCR_CORE_FLIGHT_PATH_H_
