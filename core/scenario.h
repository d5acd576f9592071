// Scenario generation, paper Algorithm 1 (SPEC §5), with a CRECONF-equivalent placement
// (SPEC §11). Seeded and reproducible: the same parameters and seed give the same scenario
// on every machine (std::mt19937_64 with our own uniform mapping, not std distributions).
#ifndef UAVCR_CORE_SCENARIO_H_
#define UAVCR_CORE_SCENARIO_H_

#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/cpa.h"
#include "core/params.h"
#include "core/traffic.h"

namespace uavcr {

struct ScenarioParams {
  int target = 3;  // number of UAVs, >= 2
  double spd_min_mps = kScenarioSpeedMinMps;
  double spd_max_mps = kScenarioSpeedMaxMps;
  double t_loss_s = kScenarioTimeToLossS;
  double lookahead_s = kScenarioLookaheadS;  // accidental-conflict check at creation
  double radius_m = kSelfSeparationRadiusM;
  double conflict_angle_jitter_deg = 10.0;
  double severity_min = 0.1;
  double severity_max = 1.0;
  GeoPoint reference{kScenarioRefLatDeg, kScenarioRefLonDeg, kScenarioAltitudeM};
  // The last `non_cooperative` UAVs created are marked non-cooperative.
  int non_cooperative = 0;
  int max_attempts = 10000;  // proposals per UAV before giving up
};

// The pair that Algorithm 1 put in conflict when it created `intruder`.
struct IntendedConflict {
  int target = 0;                   // the chosen existing UAV
  int intruder = 0;                 // the UAV created against it
  double conflict_angle_deg = 0.0;  // intruder track - target track
  double severity = 0.0;
  double cpa_m = 0.0;  // R * (1 - severity)
  double t_loss_s = 0.0;
};

struct Scenario {
  std::string name;
  uint64_t seed = 0;
  Traffic traffic;  // local frame around ScenarioParams::reference
  std::vector<IntendedConflict> intended;
};

// CRECONF: an intruder with track = target track + dpsi and the given speed that, flying
// straight, loses separation R with `target` after t_loss with horizontal CPA `cpa_m`.
// Returns nullopt when the geometry is impossible (relative speed ~ 0). Same altitude.
std::optional<UavState> CreConf(const UavState& target, double dpsi_deg, double cpa_m,
                                double t_loss_s, double radius_m, double intruder_speed_mps);

// Algorithm 1. Throws std::invalid_argument for target < 2 or inconsistent parameters.
Scenario GenerateScenario(const ScenarioParams& params, uint64_t seed);

// Seeds of training and evaluation never overlap: evaluation seeds have the top bit set.
enum class SeedDomain { kTrain, kEval };
uint64_t ScenarioSeed(SeedDomain domain, uint64_t base_seed, uint64_t episode_index);

// Uniform double in [lo, hi) from a 64-bit generator, the same on every platform.
double UniformReal(std::mt19937_64& rng, double lo, double hi);
// Uniform integer in [0, n).
int UniformIndex(std::mt19937_64& rng, int n);

}  // namespace uavcr

#endif  // UAVCR_CORE_SCENARIO_H_
