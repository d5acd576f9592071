#include "core/city.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "core/angles.h"
#include "core/cpa.h"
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

// The UAVs placed so far on a grid of cells one separation radius wide, to find a new one's
// neighbours in the 3 x 3 cells around it; loss of separation is core/cpa.h's.
class PlacedGrid {
 public:
  PlacedGrid(double radius_m, double half_height_m) {
    sep_.radius_m = radius_m;
    sep_.half_height_m = half_height_m;
  }
  bool InLossOfSeparation(const UavState& u) const {
    const Kinematics k = KinematicsOf(u);
    const int64_t cx = Cell(u.east_m), cy = Cell(u.north_m);
    for (int64_t dx = -1; dx <= 1; ++dx) {
      for (int64_t dy = -1; dy <= 1; ++dy) {
        auto it = cells_.find(Key(cx + dx, cy + dy));
        if (it == cells_.end()) continue;
        for (const Kinematics& o : it->second) {
          if (ComputePair(o, k, sep_).los) return true;
        }
      }
    }
    return false;
  }
  void Add(const UavState& u) {
    cells_[Key(Cell(u.east_m), Cell(u.north_m))].push_back(KinematicsOf(u));
  }

 private:
  int64_t Cell(double m) const { return static_cast<int64_t>(std::floor(m / sep_.radius_m)); }
  static uint64_t Key(int64_t x, int64_t y) {
    return (static_cast<uint64_t>(x) << 32) ^ static_cast<uint32_t>(y);
  }
  SeparationParams sep_;
  std::unordered_map<uint64_t, std::vector<Kinematics>> cells_;
};

}  // namespace

Traffic GenerateCityTraffic(const CityParams& params, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::mt19937_64 route_rng(SplitMix64Hash(seed ^ 0x726f757465730000ULL));  // "routes"
  Traffic traffic;
  traffic.origin = params.origin;
  traffic.uavs.reserve(params.uavs > 0 ? params.uavs : 0);
  const double half = 0.5 * params.side_m;
  if (params.start_apart &&
      (!(params.radius_m > 0.0) || !(params.half_height_m >= 0.0) || params.max_attempts < 1)) {
    throw std::invalid_argument(
        "city traffic: start_apart needs a positive radius, a half-height >= 0 and at least "
        "one attempt");
  }
  PlacedGrid placed(params.radius_m, params.half_height_m);
  for (int i = 0; i < params.uavs; ++i) {
    UavState u;
    char id[16];
    std::snprintf(id, sizeof(id), "C%05d", i + 1);
    u.id = id;
    for (int attempt = 0;; ++attempt) {
      u.east_m = UniformReal(rng, -half, half);
      u.north_m = UniformReal(rng, -half, half);
      u.track_deg = UniformReal(rng, 0.0, 360.0);
      u.speed_mps = UniformReal(rng, params.spd_min_mps, params.spd_max_mps);
      u.alt_m = UniformReal(rng, params.alt_min_m, params.alt_max_m);
      if (!params.start_apart || !placed.InLossOfSeparation(u)) break;
      if (attempt + 1 == params.max_attempts) {
        throw std::invalid_argument("city traffic: no place out of loss of separation for UAV " +
                                    std::to_string(i + 1) + " of " + std::to_string(params.uavs) +
                                    " on a square of side " +
                                    std::to_string(static_cast<long>(params.side_m)) + " m after " +
                                    std::to_string(params.max_attempts) + " draws (too dense)");
      }
    }
    if (params.start_apart) placed.Add(u);
    u.intended_track_deg = u.track_deg;
    if (params.max_legs > 0) AddRoute(params, &route_rng, &u);
    traffic.uavs.push_back(std::move(u));
  }
  return traffic;
}

}  // namespace uavcr
