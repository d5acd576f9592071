// Dense city traffic: many UAVs on straight routes over a square area, for load tests,
// benchmarks and city-scale closed-loop runs. Seeded and reproducible.
#ifndef UAVCR_CORE_CITY_H_
#define UAVCR_CORE_CITY_H_

#include <cstdint>

#include "core/geodesy.h"
#include "core/params.h"
#include "core/traffic.h"

namespace uavcr {

struct CityParams {
  int uavs = 1000;
  double side_m = 20000.0;  // square area centred on the origin
  double spd_min_mps = 5.0;
  double spd_max_mps = 15.0;
  double alt_min_m = 60.0;  // altitudes drawn uniformly in [alt_min, alt_max]
  double alt_max_m = 120.0;
  GeoPoint origin{41.4, 2.15, 0.0};
  // Routes (issue 12): with max_legs > 0 every UAV flies a route of U{min_legs..max_legs}
  // legs, each leg_min_m..leg_max_m long, turning at each waypoint by turn_min_deg..
  // turn_max_deg to a random side. 0 = no routes (the intended track stands in).
  int min_legs = 0;
  int max_legs = 0;
  double leg_min_m = 200.0;  // a 120 s run at 5-15 m/s (600-1800 m) turns 1-4 times
  double leg_max_m = 800.0;
  double turn_min_deg = 30.0;
  double turn_max_deg = 90.0;
  // Closed-loop runs: no two UAVs start in loss of separation (closer than radius_m with
  // less than half_height_m between their altitudes: the run's separation standard). Drawn
  // uniformly at the default density, about 0.15 pairs per UAV start so, and no advisory can
  // undo a loss that is there at t = 0. A UAV that would is drawn again, up to max_attempts
  // times (std::invalid_argument after that: too dense).
  bool start_apart = false;
  double radius_m = kSelfSeparationRadiusM;
  double half_height_m = kDefaultHalfHeightM;
  int max_attempts = 1000;
};

// `params.uavs` UAVs with ids "C00001", "C00002", ...: position uniform in the square
// [-side/2, side/2)^2 of the local frame around `params.origin`, grid track uniform in
// [0, 360), speed and altitude uniform in their ranges, level (vertical speed 0),
// cooperative, intended track = track. The same (params, seed) gives the same traffic on
// every platform (std::mt19937_64 with core/random.h's UniformReal). Routes come from a
// second generator seeded from `seed`, so that the states are those without routes; the
// first leg starts along the initial track. With start_apart, the states up to the first
// redrawn UAV are those without it.
Traffic GenerateCityTraffic(const CityParams& params, uint64_t seed);

}  // namespace uavcr

#endif  // UAVCR_CORE_CITY_H_
