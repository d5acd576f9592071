#include "core/scenario.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "core/angles.h"
#include "core/random.h"

namespace uavcr {
namespace {

// Paper Algorithm 1 (the algorithm box; the prose repeats 90 and omits -90).
constexpr std::array<double, 8> kConflictAnglesDeg = {0, 45, 90, 135, 180, -45, -135, -90};

// Proposals whose relative speed is below this are rejected: the pair would drift together
// for minutes, and CRECONF's placement degenerates.
constexpr double kMinRelativeSpeedMps = 0.5;

constexpr uint64_t kTopBit = 1ULL << 63;
// The validation block: seeds whose top 24 bits are kValidationPrefix.
constexpr int kValidationLowBits = 40;
constexpr uint64_t kValidationPrefix = 0x7fffffULL;
constexpr uint64_t kValidationLowMask = (1ULL << kValidationLowBits) - 1;

bool InValidationBlock(uint64_t seed) { return (seed >> kValidationLowBits) == kValidationPrefix; }

void Validate(const ScenarioParams& p) {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("ScenarioParams: " + what);
  };
  if (p.target < 2) fail("target=" + std::to_string(p.target) + " must be at least 2");
  if (!(p.spd_min_mps > 0.0) || !(p.spd_max_mps >= p.spd_min_mps)) {
    fail("speeds [" + std::to_string(p.spd_min_mps) + ", " + std::to_string(p.spd_max_mps) +
         "] must satisfy 0 < spd_min <= spd_max");
  }
  if (!(p.t_loss_s > 0.0)) fail("t_loss_s=" + std::to_string(p.t_loss_s) + " must be positive");
  if (!(p.lookahead_s >= 0.0)) {
    fail("lookahead_s=" + std::to_string(p.lookahead_s) + " is negative");
  }
  if (!(p.radius_m > 0.0)) fail("radius_m=" + std::to_string(p.radius_m) + " must be positive");
  if (!(p.conflict_angle_jitter_deg >= 0.0)) fail("conflict_angle_jitter_deg is negative");
  if (!(p.severity_min >= 0.0 && p.severity_min <= p.severity_max && p.severity_max <= 1.0)) {
    fail("severity range [" + std::to_string(p.severity_min) + ", " +
         std::to_string(p.severity_max) + "] must lie in [0, 1]");
  }
  if (p.non_cooperative < 0 || p.non_cooperative > p.target) {
    fail("non_cooperative=" + std::to_string(p.non_cooperative) + " outside [0, target]");
  }
  if (p.max_attempts < 1) fail("max_attempts must be at least 1");
}

}  // namespace

uint64_t ScenarioSeed(SeedDomain domain, uint64_t base_seed, uint64_t episode_index) {
  const uint64_t h = SplitMix64Hash(SplitMix64Hash(base_seed) ^ episode_index);
  switch (domain) {
    case SeedDomain::kEval:
      return h | kTopBit;
    case SeedDomain::kValidate:
      return (kValidationPrefix << kValidationLowBits) | (h & kValidationLowMask);
    case SeedDomain::kTrain:
      break;
  }
  uint64_t seed = h & ~kTopBit;
  while (InValidationBlock(seed)) seed = SplitMix64Hash(seed) & ~kTopBit;
  return seed;
}

SeedDomain SeedDomainOf(uint64_t seed) {
  if ((seed & kTopBit) != 0) return SeedDomain::kEval;
  return InValidationBlock(seed) ? SeedDomain::kValidate : SeedDomain::kTrain;
}

const char* SeedDomainName(SeedDomain domain) {
  switch (domain) {
    case SeedDomain::kTrain:
      return "train";
    case SeedDomain::kValidate:
      return "validate";
    case SeedDomain::kEval:
      return "evaluate";
  }
  return "?";
}

std::vector<Scenario> EvalScenarios(int agents, int count, uint64_t seed, int non_cooperative,
                                    SeedDomain domain) {
  ScenarioParams params;
  params.target = agents;
  params.non_cooperative = non_cooperative;
  std::vector<Scenario> out;
  out.reserve(count > 0 ? count : 0);
  for (int i = 0; i < count; ++i) {
    out.push_back(GenerateScenario(params, ScenarioSeed(domain, seed, static_cast<uint64_t>(i))));
  }
  return out;
}

std::optional<UavState> CreConf(const UavState& target, double dpsi_deg, double cpa_m,
                                double t_loss_s, double radius_m, double intruder_speed_mps) {
  const double track_deg = WrapDeg360(target.track_deg + dpsi_deg);
  const Eigen::Vector2d v_target = VelocityFromTrack(target.track_deg, target.speed_mps);
  const Eigen::Vector2d v_intruder = VelocityFromTrack(track_deg, intruder_speed_mps);
  // The intruder moves relative to the target with -v_rel, so it starts `along` ahead on
  // +v_rel and `cpa` to the side: it reaches the CPA after along / |v_rel| and enters the
  // radius sqrt(R^2 - cpa^2) earlier, at t_loss (SPEC §11).
  const Eigen::Vector2d v_rel = v_target - v_intruder;
  const double v_rel_mps = v_rel.norm();
  if (!(v_rel_mps > 1e-9)) return std::nullopt;
  const double half_chord_m = cpa_m < radius_m ? std::sqrt(radius_m * radius_m - cpa_m * cpa_m) : 0;
  const double along_m = t_loss_s * v_rel_mps + half_chord_m;
  const double distance_m = std::hypot(along_m, cpa_m);
  // BlueSky's side: the bearing of v_rel turned counter-clockwise by atan(cpa / along)
  // (the SPEC §11 check case gives 313 deg = 315 - 2).
  const double bearing_deg = TrackFromVelocity(v_rel) - std::atan2(cpa_m, along_m) * kRadToDeg;
  const Eigen::Vector2d offset = VelocityFromTrack(bearing_deg, distance_m);

  UavState intruder;
  intruder.east_m = target.east_m + offset.x();
  intruder.north_m = target.north_m + offset.y();
  intruder.alt_m = target.alt_m;
  intruder.track_deg = track_deg;
  intruder.intended_track_deg = track_deg;
  intruder.speed_mps = intruder_speed_mps;
  intruder.vertical_speed_mps = 0.0;
  intruder.cooperative = true;
  return intruder;
}

Scenario GenerateScenario(const ScenarioParams& params, uint64_t seed) {
  Validate(params);
  std::mt19937_64 rng(seed);
  Scenario scenario;
  char name[64];
  std::snprintf(name, sizeof(name), "alg1-n%d-%016llx", params.target,
                static_cast<unsigned long long>(seed));
  scenario.name = name;
  scenario.seed = seed;
  scenario.traffic.origin = params.reference;
  std::vector<UavState>& created = scenario.traffic.uavs;

  UavState ref;
  ref.alt_m = params.reference.alt_m;
  ref.speed_mps = UniformReal(rng, params.spd_min_mps, params.spd_max_mps);
  // At the frame's origin grid north is true north, so the paper's heading is the track.
  ref.track_deg = WrapDeg360(UniformReal(rng, 1.0, 360.0));
  ref.intended_track_deg = ref.track_deg;
  created.push_back(ref);

  SeparationParams check;
  check.radius_m = params.radius_m;
  check.lookahead_s = params.lookahead_s;

  while (static_cast<int>(created.size()) < params.target) {
    bool accepted = false;
    for (int attempt = 0; attempt < params.max_attempts && !accepted; ++attempt) {
      const double angle_deg =
          kConflictAnglesDeg[UniformIndex(rng, static_cast<int>(kConflictAnglesDeg.size()))] +
          UniformReal(rng, -params.conflict_angle_jitter_deg, params.conflict_angle_jitter_deg);
      const double severity = UniformReal(rng, params.severity_min, params.severity_max);
      const double cpa_m = params.radius_m - params.radius_m * severity;
      const int chosen = UniformIndex(rng, static_cast<int>(created.size()));
      const double speed_mps = UniformReal(rng, params.spd_min_mps, params.spd_max_mps);

      const UavState& target = created[chosen];
      const std::optional<UavState> proposal =
          CreConf(target, angle_deg, cpa_m, params.t_loss_s, params.radius_m, speed_mps);
      if (!proposal) continue;
      if ((target.velocity() - proposal->velocity()).norm() < kMinRelativeSpeedMps) continue;
      bool in_conflict = false;
      for (const UavState& other : created) {
        if (ComputePair(other, *proposal, check).conflict) {
          in_conflict = true;
          break;
        }
      }
      if (in_conflict) continue;

      IntendedConflict intended;
      intended.target = chosen;
      intended.intruder = static_cast<int>(created.size());
      intended.conflict_angle_deg = angle_deg;
      intended.severity = severity;
      intended.cpa_m = cpa_m;
      intended.t_loss_s = params.t_loss_s;
      scenario.intended.push_back(intended);
      created.push_back(*proposal);
      accepted = true;
    }
    if (!accepted) {
      throw std::runtime_error(
          "GenerateScenario: no conflict-free proposal for UAV " + std::to_string(created.size()) +
          " of " + std::to_string(params.target) + " after " + std::to_string(params.max_attempts) +
          " attempts (seed " + std::to_string(seed) + ")");
    }
  }

  for (int i = 0; i < params.target; ++i) {
    created[i].id = 'U' + std::to_string(i);
    created[i].cooperative = i < params.target - params.non_cooperative;
    // Issue 12: the straight intended track as a one-leg route, far beyond the episode.
    const Eigen::Vector2d ahead =
        created[i].position() + VelocityFromTrack(created[i].intended_track_deg, kScenarioRouteLegM);
    created[i].route = {Waypoint{ahead.x(), ahead.y(), created[i].alt_m}};
  }
  return scenario;
}

}  // namespace uavcr
