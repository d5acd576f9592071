// City-like patches for training and validation: `uavs` UAVs at random positions and tracks
// in a disc around a point, at a set density, so that their conflicts are the unplanned ones
// of dense traffic (where Algorithm 1, core/scenario.h, builds every conflict on purpose).
// Seeded and reproducible (std::mt19937_64 with core/random.h's mappings).
#ifndef UAVCR_CORE_CITY_PATCH_H_
#define UAVCR_CORE_CITY_PATCH_H_

#include <cstdint>

#include "core/params.h"
#include "core/scenario.h"

namespace uavcr {

// Ours: 4 UAVs a square kilometre puts 10 UAVs in a disc of 892 m radius, which each one
// crosses in about a minute at mid speed: most of them meet another within an episode.
inline constexpr double kPatchDensityPerKm2 = 4.0;
// Above this the start rule below may not find room: the discs of half the radius around
// every UAV would cover more than a third of the patch (random packing jams near 0.55).
inline constexpr double kPatchMaxDensityPerKm2 = 8.0;

struct PatchParams {
  int uavs = 4;                                  // >= 2
  double density_per_km2 = kPatchDensityPerKm2;  // in (0, kPatchMaxDensityPerKm2]
  double spd_min_mps = kScenarioSpeedMinMps;
  double spd_max_mps = kScenarioSpeedMaxMps;
  double radius_m = kSelfSeparationRadiusM;
  // No pair starts in conflict within this look-ahead (Algorithm 1's accidental-conflict
  // check), so no UAV starts in LoS or too close to turn away.
  double clear_s = kScenarioLookaheadS;
  GeoPoint reference{kScenarioRefLatDeg, kScenarioRefLonDeg, kScenarioAltitudeM};
  // The last `non_cooperative` UAVs are marked non-cooperative.
  int non_cooperative = 0;
  int max_attempts = 10000;  // proposals per UAV before giving up
};

// The patch: a disc of area uavs / density_per_km2 centred on the frame's origin
// (`reference`). Each UAV in turn draws, in this order, a position uniform in the disc, a track
// U(0, 360) and a speed U(spd_min, spd_max), and is drawn again while it is in conflict
// (ComputePair with look-ahead clear_s, radius_m, the default half-height) with one placed
// before. All fly level at the reference altitude; ids "U0".."U{N-1}"; intended track =
// initial track, flown as a one-leg route kScenarioRouteLegM ahead, as Algorithm 1's.
// The scenario's name is "patch-n<N>-<seed hex>"; `intended` is empty.
// Throws std::invalid_argument for inconsistent parameters and std::runtime_error when
// max_attempts proposals in a row are rejected.
Scenario GeneratePatch(const PatchParams& params, uint64_t seed);

}  // namespace uavcr

#endif  // UAVCR_CORE_CITY_PATCH_H_
