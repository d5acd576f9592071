// Route-aware conflict prediction: the path a UAV is predicted to fly over the look-ahead is
// its route's legs when it is on its route (it will turn at its waypoints, as the simulator
// flies it), its straight track otherwise. Detection (core/detection.h) reads these paths, so
// that a conflict made by a turn at a waypoint is reported before the turn, and a straight
// conflict that the turn avoids is not.
//
// The path is a sequence of straight pieces at the UAV's speed: the current track until the
// UAV enters the waypoint's capture radius (kWaypointCaptureRadiusM, where the simulator
// starts its turn), then straight toward the next waypoint, and so on; after the last
// waypoint the UAV holds its track. The turn itself (at most 90 deg at the yaw-rate limit,
// a radius under 10 m) is not modelled: the error is below the capture radius, against a
// 240 m well-clear radius. The vertical speed is held throughout.
//
// Pure functions, no allocation, thread-safe.
#ifndef UAVCR_CORE_ROUTE_PATH_H_
#define UAVCR_CORE_ROUTE_PATH_H_

#include <Eigen/Core>
#include <array>

#include "core/cpa.h"
#include "core/traffic.h"

namespace uavcr {

// Pieces kept per path: with legs of at least 200 m at 15 m/s, a 20 s look-ahead holds at
// most two turns. Turns beyond the last piece are not predicted (the UAV holds that track).
inline constexpr int kMaxPathPieces = 4;

// One straight piece, flown from t_start_s on (seconds from now). `line` is the piece's line
// in the same terms as a straight UAV's Kinematics: its position at t is line.east_m +
// line.v_east_mps * t (likewise north and altitude), so two pieces compare exactly as two
// straight UAVs do.
struct PathPiece {
  double t_start_s = 0.0;
  Kinematics line;
};

struct PredictedPath {
  int size = 1;  // pieces[0] starts at t = 0 and is the UAV's current straight motion
  std::array<PathPiece, kMaxPathPieces> pieces{};

  bool straight() const { return size == 1; }
};

// The path of `uav` over [0, horizon_s]: its route's legs when it has a route, is on it
// (OnRoute, core/route.h) and moves; one straight piece otherwise. Pieces start before
// horizon_s; a UAV with no waypoint reached within the horizon has one piece.
PredictedPath PredictPath(const UavState& uav, double horizon_s);
// The same for `uav` flying track_deg at speed_mps instead of its own (a command about to be
// sent), without copying the state and its route.
PredictedPath PredictPath(const UavState& uav, double track_deg, double speed_mps,
                          double horizon_s);

// A straight path: the UAV's current motion only.
PredictedPath StraightPath(const Kinematics& k);

// Where `path` puts the UAV t_s from now (east, north; the last piece extended beyond the
// horizon, as ComputePairOnPaths takes it).
Eigen::Vector2d PositionOnPath(const PredictedPath& path, double t_s);

// The pair's geometry along the two paths. Two straight paths give ComputePair's result bit
// for bit. Otherwise:
// - distance_m, vertical_gap_m, los and nmac are those of now (ComputePair's);
// - t_cpa_s and d_cpa_m are the closest approach from now on, over the whole paths (the last
//   piece extended without end); when the pair is closest now (it separates at once and
//   never closes again) they are ComputePair's of the current motion, t_cpa_s <= 0, as for a
//   straight pair that diverges;
// - [t_in_s, t_out_s] is the first window in the future (t_out_s > 0) during which the pair
//   is inside the puck (horizontal radius and half-height), whole across pieces; without one,
//   ComputePair's window of the current motion when it lies in the past, else no window
//   (t_in_s = kUnboundedWindowS, t_out_s = -kUnboundedWindowS);
// - conflict: that future window begins before the look-ahead, or the pair is in LoS now.
// Symmetric bit for bit: ComputePairOnPaths(a, b) equals ComputePairOnPaths(b, a).
PairGeometry ComputePairOnPaths(const PredictedPath& a, const PredictedPath& b,
                                const SeparationParams& params);

}  // namespace uavcr

#endif  // UAVCR_CORE_ROUTE_PATH_H_
