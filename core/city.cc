#include "core/city.h"

#include <cstdio>
#include <random>
#include <utility>

#include "core/random.h"

namespace uavcr {

Traffic GenerateCityTraffic(const CityParams& params, uint64_t seed) {
  std::mt19937_64 rng(seed);
  Traffic traffic;
  traffic.origin = params.origin;
  traffic.uavs.reserve(params.uavs > 0 ? params.uavs : 0);
  const double half = 0.5 * params.side_m;
  for (int i = 0; i < params.uavs; ++i) {
    UavState u;
    char id[16];
    std::snprintf(id, sizeof(id), "C%05d", i + 1);
    u.id = id;
    u.east_m = UniformReal(rng, -half, half);
    u.north_m = UniformReal(rng, -half, half);
    u.track_deg = UniformReal(rng, 0.0, 360.0);
    u.speed_mps = UniformReal(rng, params.spd_min_mps, params.spd_max_mps);
    u.alt_m = UniformReal(rng, params.alt_min_m, params.alt_max_m);
    u.intended_track_deg = u.track_deg;
    traffic.uavs.push_back(std::move(u));
  }
  return traffic;
}

}  // namespace uavcr
