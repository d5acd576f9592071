#include "core/city.h"

#include <algorithm>
#include <cstdio>
#include <random>
#include <utility>

#include "core/angles.h"
#include "core/random.h"

namespace uavcr {
namespace {

void AddRoute(const CityParams& p, std::mt19937_64* rng, UavState* u) {
  const int lo = std::max(1, p.min_legs);
  const int legs = std::min(
      p.max_legs, lo + static_cast<int>(UniformReal(*rng, 0.0, 1.0) * (p.max_legs - lo + 1)));
  Eigen::Vector2d at = u->position();
  double track = u->track_deg;
  for (int k = 0; k < legs; ++k) {
    if (k > 0) {
      const double turn = UniformReal(*rng, p.turn_min_deg, p.turn_max_deg);
      track = WrapDeg360(track + (UniformReal(*rng, 0.0, 1.0) < 0.5 ? -turn : turn));
    }
    at += VelocityFromTrack(track, UniformReal(*rng, p.leg_min_m, p.leg_max_m));
    u->route.push_back(Waypoint{at.x(), at.y(), u->alt_m});
  }
}

}  // namespace

Traffic GenerateCityTraffic(const CityParams& params, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::mt19937_64 route_rng(SplitMix64Hash(seed ^ 0x726f757465730000ULL));  // "routes"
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
    if (params.max_legs > 0) AddRoute(params, &route_rng, &u);
    traffic.uavs.push_back(std::move(u));
  }
  return traffic;
}

}  // namespace uavcr
