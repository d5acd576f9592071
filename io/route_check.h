// The bounds a route (UavState.route, WGS84 waypoints) must keep, in one place for every
// reader of routes: scenario files (io/scenario_file.h), BlueSky `.scn` import
// (simclient/bluesky_scn.h) and the service's request validation (server/validate.h, whose
// ValidationLimits defaults these equal: altitude [-500, 20000] m, 1,000 waypoints, within
// half of --max-extent-m = 100 km of the frame origin).
//
// Messages name the field but not the UAV: callers put their own prefix in front, e.g.
//   scenario "eval-3" uav[2] "U2": route[1].latitude_deg=91 is outside [-90, 90] degrees
//
// Pure functions; thread-safe.
#ifndef UAVCR_IO_ROUTE_CHECK_H_
#define UAVCR_IO_ROUTE_CHECK_H_

#include <google/protobuf/repeated_ptr_field.h>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "core/geodesy.h"
#include "uavcr/v1/traffic.pb.h"

namespace uavcr::io {

struct RouteLimits {
  // Only the next waypoint steers; the rest is carried. Bounds the work a route can ask for.
  int max_waypoints = 1000;
  // Altitude, metres (below the Dead Sea or above 20 km is a wrong datum or unit).
  double min_altitude_m = -500.0;
  double max_altitude_m = 20000.0;
  // Horizontal distance from the frame origin (chord on the ellipsoid at altitude 0). Within
  // it the local projection's error stays far below a metre (core/geodesy.h), and far below
  // the distance at which the projection folds over (90 deg from the origin).
  double max_from_origin_m = 100000.0;
};

// One waypoint: latitude_deg in [-90, 90], longitude_deg in [-180, 180], altitude_m within
// the limits, all finite. `field` is the waypoint's path with its dot, e.g. "route[1].":
//   route[1].latitude_deg=91 is outside [-90, 90] degrees
absl::Status CheckWaypoint(const v1::GeoPoint& waypoint, absl::string_view field,
                           const RouteLimits& limits = {});

// Chord distance at altitude 0 between `p` and `origin`, metres (shorter than the geodesic
// by under 0.1 m at 100 km).
double DistanceFromOriginM(const GeoPoint& p, const GeoPoint& origin);

// `p` within limits.max_from_origin_m of `origin`; `what` names it ("route[1]"):
//   route[1] is 399.9 km from the frame origin (lat 41.4, lon 2.15), more than the limit of
//   100 km
// Precondition: p is finite (CheckWaypoint first).
absl::Status CheckNearOrigin(const GeoPoint& p, const GeoPoint& origin, absl::string_view what,
                             const RouteLimits& limits = {});

// A whole route: at most max_waypoints, then each waypoint by CheckWaypoint and
// CheckNearOrigin (as "route[k]"), first failure returned.
absl::Status CheckRoute(const google::protobuf::RepeatedPtrField<v1::GeoPoint>& route,
                        const GeoPoint& origin, const RouteLimits& limits = {});

}  // namespace uavcr::io

#endif  // UAVCR_IO_ROUTE_CHECK_H_
