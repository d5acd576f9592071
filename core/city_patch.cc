#include "core/city_patch.h"

#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>

#include "core/angles.h"
#include "core/cpa.h"
#include "core/random.h"

namespace uavcr {
namespace {

void Validate(const PatchParams& p) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("PatchParams: " + what); };
  if (p.uavs < 2) fail("uavs=" + std::to_string(p.uavs) + " must be at least 2");
  if (!(p.density_per_km2 > 0.0 && p.density_per_km2 <= kPatchMaxDensityPerKm2)) {
    fail("density_per_km2=" + std::to_string(p.density_per_km2) + " must be in (0, " +
         std::to_string(kPatchMaxDensityPerKm2) + "]");
  }
  if (!(p.spd_min_mps > 0.0) || !(p.spd_max_mps >= p.spd_min_mps)) {
    fail("speeds must satisfy 0 < spd_min <= spd_max");
  }
  if (!(p.radius_m > 0.0)) fail("radius_m must be positive");
  if (!(p.clear_s >= 0.0)) fail("clear_s is negative");
  if (p.non_cooperative < 0 || p.non_cooperative > p.uavs) {
    fail("non_cooperative=" + std::to_string(p.non_cooperative) + " outside [0, uavs]");
  }
  if (p.max_attempts < 1) fail("max_attempts must be at least 1");
}

}  // namespace

Scenario GeneratePatch(const PatchParams& params, uint64_t seed) {
  Validate(params);
  std::mt19937_64 rng(seed);
  Scenario scenario;
  char name[64];
  std::snprintf(name, sizeof(name), "patch-n%d-%016llx", params.uavs,
                static_cast<unsigned long long>(seed));
  scenario.name = name;
  scenario.seed = seed;
  scenario.traffic.origin = params.reference;
  std::vector<UavState>& placed = scenario.traffic.uavs;

  // Area in m^2 = uavs / (density per km^2) * 1e6.
  const double disc_radius_m = std::sqrt(params.uavs / params.density_per_km2 * 1e6 / kPi);
  SeparationParams check;
  check.radius_m = params.radius_m;
  check.lookahead_s = params.clear_s;

  while (static_cast<int>(placed.size()) < params.uavs) {
    bool accepted = false;
    for (int attempt = 0; attempt < params.max_attempts && !accepted; ++attempt) {
      // Uniform in the disc: the radius goes with the square root of a uniform draw.
      const double r_m = disc_radius_m * std::sqrt(UniformReal(rng, 0.0, 1.0));
      const double bearing_deg = UniformReal(rng, 0.0, 360.0);
      UavState u;
      const Eigen::Vector2d at = VelocityFromTrack(bearing_deg, r_m);
      u.east_m = at.x();
      u.north_m = at.y();
      u.alt_m = params.reference.alt_m;
      u.track_deg = UniformReal(rng, 0.0, 360.0);
      u.intended_track_deg = u.track_deg;
      u.speed_mps = UniformReal(rng, params.spd_min_mps, params.spd_max_mps);
      bool in_conflict = false;
      for (const UavState& other : placed) {
        if (ComputePair(other, u, check).conflict) {
          in_conflict = true;
          break;
        }
      }
      if (in_conflict) continue;
      placed.push_back(u);
      accepted = true;
    }
    if (!accepted) {
      throw std::runtime_error("GeneratePatch: no place for UAV " + std::to_string(placed.size()) +
                               " of " + std::to_string(params.uavs) + " after " +
                               std::to_string(params.max_attempts) + " attempts (seed " +
                               std::to_string(seed) + ")");
    }
  }

  for (int i = 0; i < params.uavs; ++i) {
    placed[i].id = 'U' + std::to_string(i);
    placed[i].cooperative = i < params.uavs - params.non_cooperative;
    const Eigen::Vector2d ahead =
        placed[i].position() + VelocityFromTrack(placed[i].intended_track_deg, kScenarioRouteLegM);
    placed[i].route = {Waypoint{ahead.x(), ahead.y(), placed[i].alt_m}};
  }
  return scenario;
}

}  // namespace uavcr
