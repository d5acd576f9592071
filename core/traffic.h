// UAV states in a local frame: what every stage of the pipeline consumes.
#ifndef UAVCR_CORE_TRAFFIC_H_
#define UAVCR_CORE_TRAFFIC_H_

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/geodesy.h"

namespace uavcr {

// A point of a flight plan in the local frame (core/route.h).
struct Waypoint {
  double east_m = 0.0;
  double north_m = 0.0;
  double alt_m = 0.0;  // carried, not flown (SPEC §4: tracks only)

  bool operator==(const Waypoint&) const = default;
};

struct UavState {
  std::string id;
  double east_m = 0.0;   // local frame
  double north_m = 0.0;  // local frame
  double alt_m = 0.0;
  double track_deg = 0.0;           // grid track of the local frame, clockwise from grid north
  double speed_mps = 0.0;           // ground speed, >= 0
  double vertical_speed_mps = 0.0;  // positive up
  double intended_track_deg = 0.0;  // flight-plan track in the same grid (deviation term)
  bool cooperative = true;          // non-cooperative traffic holds its track and gets no advisory
  // The waypoints still to fly, next first (core/route.h); empty: the intended track stands
  // in for the route.
  std::vector<Waypoint> route;

  Eigen::Vector2d position() const { return {east_m, north_m}; }
  Eigen::Vector2d velocity() const;  // east, north m/s
};

// A snapshot: UAVs in the local frame around `origin`. Index i identifies a UAV in every
// structure derived from it (graph nodes, decisions).
struct Traffic {
  GeoPoint origin{};
  std::vector<UavState> uavs;

  int size() const { return static_cast<int>(uavs.size()); }
  // UAVs that take no advice.
  int non_cooperative() const {
    int n = 0;
    for (const UavState& u : uavs) n += u.cooperative ? 0 : 1;
    return n;
  }
};

}  // namespace uavcr

#endif  // UAVCR_CORE_TRAFFIC_H_
