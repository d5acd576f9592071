#include "io/route_check.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "io/field_check.h"
#include "io/uav_mapping.h"

namespace uavcr::io {

absl::Status CheckWaypoint(const v1::GeoPoint& waypoint, absl::string_view field,
                           const RouteLimits& limits) {
  absl::Status st =
      CheckRange(field, "latitude_deg", waypoint.latitude_deg(), -90.0, 90.0, " degrees");
  if (st.ok()) {
    st = CheckRange(field, "longitude_deg", waypoint.longitude_deg(), -180.0, 180.0, " degrees");
  }
  if (st.ok()) {
    st = CheckRange(field, "altitude_m", waypoint.altitude_m(), limits.min_altitude_m,
                    limits.max_altitude_m, " m");
  }
  return st;
}

double DistanceFromOriginM(const GeoPoint& p, const GeoPoint& origin) {
  return (GeoToEcef(GeoPoint{p.lat_deg, p.lon_deg, 0.0}) -
          GeoToEcef(GeoPoint{origin.lat_deg, origin.lon_deg, 0.0}))
      .norm();
}

absl::Status CheckNearOrigin(const GeoPoint& p, const GeoPoint& origin, absl::string_view what,
                             const RouteLimits& limits) {
  const double d = DistanceFromOriginM(p, origin);
  if (d <= limits.max_from_origin_m) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat(what, " is ", std::round(d / 100.0) / 10.0, " km from the frame origin (lat ",
                   origin.lat_deg, ", lon ", origin.lon_deg, "), more than the limit of ",
                   limits.max_from_origin_m / 1000.0, " km"));
}

absl::Status CheckRoute(const google::protobuf::RepeatedPtrField<v1::GeoPoint>& route,
                        const GeoPoint& origin, const RouteLimits& limits) {
  if (route.size() > limits.max_waypoints) {
    return absl::InvalidArgumentError(absl::StrCat(
        "route has ", route.size(), " waypoints, more than the limit of ", limits.max_waypoints));
  }
  for (int k = 0; k < route.size(); ++k) {
    const std::string what = absl::StrCat("route[", k, "]");
    if (absl::Status st = CheckWaypoint(route[k], what + ".", limits); !st.ok()) return st;
    if (absl::Status st = CheckNearOrigin(GeoFromProto(route[k]), origin, what, limits); !st.ok()) {
      return st;
    }
  }
  return absl::OkStatus();
}

}  // namespace uavcr::io
