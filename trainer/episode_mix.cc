#include "trainer/episode_mix.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string_view>

#include "core/city_patch.h"
#include "core/random.h"

namespace uavcr::trainer {
namespace {

constexpr uint64_t kMixSalt = 0x6d69780000000000ULL;  // "mix"
constexpr std::string_view kPatchPrefix = "patch-";

}  // namespace

Scenario StageScenario(const Stage& stage, SeedDomain domain, uint64_t base_seed, uint64_t index) {
  const uint64_t seed = ScenarioSeed(domain, base_seed, index);
  if (!stage.Mixed()) {
    ScenarioParams sp;
    sp.target = stage.agents;
    sp.non_cooperative = stage.non_cooperative;
    return GenerateScenario(sp, seed);
  }
  std::mt19937_64 rng(SplitMix64Hash(seed ^ kMixSalt));
  const int agents = stage.agents + UniformIndex(rng, stage.agents_max - stage.agents + 1);
  const bool city = UniformReal(rng, 0.0, 1.0) < stage.city_share;
  const double share_draw = UniformReal(rng, 0.0, 1.0);
  int non_cooperative = stage.non_cooperative;
  if (stage.non_cooperative_share > 0.0) {
    const double mean = stage.non_cooperative_share * agents;
    const double whole = std::floor(mean);
    non_cooperative = static_cast<int>(whole) + (share_draw < mean - whole ? 1 : 0);
  }
  non_cooperative = std::min(non_cooperative, agents - 1);
  if (city) {
    PatchParams pp;
    pp.uavs = agents;
    pp.density_per_km2 = stage.density_per_km2;
    pp.non_cooperative = non_cooperative;
    return GeneratePatch(pp, seed);
  }
  ScenarioParams sp;
  sp.target = agents;
  sp.non_cooperative = non_cooperative;
  return GenerateScenario(sp, seed);
}

std::vector<Scenario> StageScenarios(const Stage& stage, SeedDomain domain, uint64_t base_seed,
                                     int count) {
  std::vector<Scenario> out;
  out.reserve(std::max(0, count));
  for (int i = 0; i < count; ++i) {
    out.push_back(StageScenario(stage, domain, base_seed, static_cast<uint64_t>(i)));
  }
  return out;
}

bool IsCityPatch(const Scenario& scenario) {
  return std::string_view(scenario.name).substr(0, kPatchPrefix.size()) == kPatchPrefix;
}

void SetNonCooperative(int count, Traffic* traffic) {
  const int n = traffic->size();
  for (int i = 0; i < n; ++i) traffic->uavs[i].cooperative = i < n - count;
}

}  // namespace uavcr::trainer
