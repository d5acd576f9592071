#include "core/route.h"

#include <cmath>

#include "core/angles.h"

namespace uavcr {
namespace {

double BearingDeg(double from_east, double from_north, double to_east, double to_north) {
  return WrapDeg360(std::atan2(to_east - from_east, to_north - from_north) * kRadToDeg);
}

}  // namespace

double RouteTrack(const UavState& uav) {
  if (uav.route.empty()) return WrapDeg360(uav.intended_track_deg);
  const Waypoint& w = uav.route.front();
  if (w.east_m == uav.east_m && w.north_m == uav.north_m) {
    return WrapDeg360(uav.intended_track_deg);
  }
  return BearingDeg(uav.east_m, uav.north_m, w.east_m, w.north_m);
}

bool OnRoute(const UavState& uav, double tolerance_deg) {
  return std::abs(AngleDiffDeg(uav.track_deg, RouteTrack(uav))) <= tolerance_deg;
}

bool PassedNextWaypoint(const UavState& uav, double capture_radius_m) {
  if (uav.route.empty()) return false;
  const Waypoint& w = uav.route.front();
  const double de = uav.east_m - w.east_m;
  const double dn = uav.north_m - w.north_m;
  if (std::hypot(de, dn) <= capture_radius_m) return true;
  const Eigen::Vector2d leg = VelocityFromTrack(uav.intended_track_deg, 1.0);
  return de * leg.x() + dn * leg.y() >= 0.0;
}

int SequenceWaypoints(UavState* uav, double capture_radius_m) {
  int dropped = 0;
  while (PassedNextWaypoint(*uav, capture_radius_m)) {
    const Waypoint passed = uav->route.front();
    uav->route.erase(uav->route.begin());
    ++dropped;
    if (uav->route.empty()) break;
    const Waypoint& next = uav->route.front();
    if (next.east_m != passed.east_m || next.north_m != passed.north_m) {
      uav->intended_track_deg =
          BearingDeg(passed.east_m, passed.north_m, next.east_m, next.north_m);
    }
  }
  return dropped;
}

double RemainingRouteM(const UavState& uav) {
  if (uav.route.empty()) {
    const Eigen::Vector2d dir = VelocityFromTrack(uav.intended_track_deg, 1.0);
    return -(uav.east_m * dir.x() + uav.north_m * dir.y());
  }
  double sum =
      std::hypot(uav.route.front().east_m - uav.east_m, uav.route.front().north_m - uav.north_m);
  for (size_t k = 1; k < uav.route.size(); ++k) {
    sum += std::hypot(uav.route[k].east_m - uav.route[k - 1].east_m,
                      uav.route[k].north_m - uav.route[k - 1].north_m);
  }
  return sum;
}

}  // namespace uavcr
