// Dense city traffic: many UAVs on straight routes over a square area, for load tests,
// benchmarks and city-scale closed-loop runs. Seeded and reproducible.
#ifndef UAVCR_CORE_CITY_H_
#define UAVCR_CORE_CITY_H_

#include <cstdint>

#include "core/geodesy.h"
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
};

// `params.uavs` UAVs with ids "C00001", "C00002", ...: position uniform in the square
// [-side/2, side/2)^2 of the local frame around `params.origin`, grid track uniform in
// [0, 360), speed and altitude uniform in their ranges, level (vertical speed 0),
// cooperative, intended track = track. The same (params, seed) gives the same traffic on
// every platform (std::mt19937_64 with core/random.h's UniformReal).
Traffic GenerateCityTraffic(const CityParams& params, uint64_t seed);

}  // namespace uavcr

#endif  // UAVCR_CORE_CITY_H_
