// Level UAVs and traffic in the local frame for core tests: one helper instead of a copy per
// suite. Header-only; include from the repository root.
#ifndef UAVCR_TESTS_SUPPORT_UAV_BUILDER_H_
#define UAVCR_TESTS_SUPPORT_UAV_BUILDER_H_

#include <string>
#include <utility>
#include <vector>

#include "core/traffic.h"

namespace uavcr::test_support {

// A cooperative UAV at (east, north) and `alt_m`, flying `track_deg` (its intended track
// too) at `speed_mps`, level, without a route.
inline UavState LevelUav(std::string id, double east_m, double north_m, double track_deg,
                         double speed_mps, double alt_m = 100.0) {
  UavState u;
  u.id = std::move(id);
  u.east_m = east_m;
  u.north_m = north_m;
  u.alt_m = alt_m;
  u.track_deg = track_deg;
  u.intended_track_deg = track_deg;
  u.speed_mps = speed_mps;
  return u;
}

inline Traffic TrafficOf(std::vector<UavState> uavs) {
  Traffic t;
  t.uavs = std::move(uavs);
  return t;
}

}  // namespace uavcr::test_support

#endif  // UAVCR_TESTS_SUPPORT_UAV_BUILDER_H_
