// Scenario generation, paper Algorithm 1 (SPEC §5), with a CRECONF-equivalent placement
// (SPEC §11). Seeded and reproducible: the same parameters and seed give the same scenario
// on every machine (std::mt19937_64 with core/random.h's mappings, not std distributions).
#ifndef UAVCR_CORE_SCENARIO_H_
#define UAVCR_CORE_SCENARIO_H_

#include <cstdint>
#include <optional>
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
// straight, loses separation R with `target` after t_loss with horizontal CPA `cpa_m`
// (for cpa_m >= R: reaches its CPA after t_loss). It sits on the bearing of
// v_target - v_intruder turned counter-clockwise by atan(cpa / along), as BlueSky places it.
// Returns nullopt when the geometry is impossible (relative speed ~ 0). Same altitude, level.
std::optional<UavState> CreConf(const UavState& target, double dpsi_deg, double cpa_m,
                                double t_loss_s, double radius_m, double intruder_speed_mps);

// Issue 12: Algorithm 1's UAVs fly a one-leg route to a waypoint this far ahead on their
// intended track: 10 km, beyond any episode (60 s at 15 m/s is 900 m).
inline constexpr double kScenarioRouteLegM = 10000.0;

// Algorithm 1. The reference UAV sits at the frame's origin with speed U(spd_min, spd_max)
// and track U(1, 360). Each proposal draws, in this order: a conflict angle (the algorithm's
// list + U(-jitter, jitter)), a severity U(severity_min, severity_max), the chosen UAV
// (uniformly among those created), and the intruder's speed U(spd_min, spd_max) (ours: the
// paper does not say; CRECONF's default would be the target's speed). It is rejected when
// its relative speed to the chosen UAV is below 0.5 m/s or when it is in conflict (ComputePair
// with look-ahead `lookahead_s`, `radius_m`, the default half-height) with any UAV created so
// far. All fly level at the reference altitude; ids are "U0".."U{N-1}"; intended track =
// initial track, flown as a one-leg route ending kScenarioRouteLegM ahead along it.
// Throws std::invalid_argument for target < 2 or inconsistent parameters, and
// std::runtime_error when max_attempts proposals in a row are rejected.
Scenario GenerateScenario(const ScenarioParams& params, uint64_t seed);

// Three seed domains that never share a seed: training episodes; validation, the scenarios
// every choice made about training reads (stage-end figures, hyper-parameters, the version to
// serve); and evaluation, the held-out scenarios whose figures are reported. The seed of
// episode `index` starts from h = SplitMix64Hash(SplitMix64Hash(base) ^ index)
// (core/random.h):
//   evaluation  h with the top bit set;
//   validation  the block of seeds whose top 24 bits are 0x7fffff (2^40 seeds), h's low 40
//               bits in it;
//   training    h with the top bit cleared, outside the validation block: the one h in 2^23
//               that lands in it is hashed again (SplitMix64Hash, top bit cleared) until it
//               leaves it.
// So evaluation and training seeds keep the values they had before validation had a domain of
// its own, but for that one in 2^23.
enum class SeedDomain { kTrain, kEval, kValidate };
uint64_t ScenarioSeed(SeedDomain domain, uint64_t base_seed, uint64_t episode_index);
// The domain `seed` belongs to (every seed belongs to exactly one).
SeedDomain SeedDomainOf(uint64_t seed);
// "train", "validate", "evaluate": the names model.json and the flags use.
const char* SeedDomainName(SeedDomain domain);

// The held-out set every front door flies for `seed`: scenario i is GenerateScenario of
// `agents` UAVs (`non_cooperative` of them taking no advice) with
// ScenarioSeed(domain, seed, i), i in [0, count). The reported figures use kEval; the
// trainer's choices kValidate.
std::vector<Scenario> EvalScenarios(int agents, int count, uint64_t seed, int non_cooperative,
                                    SeedDomain domain = SeedDomain::kEval);

}  // namespace uavcr

#endif  // UAVCR_CORE_SCENARIO_H_
