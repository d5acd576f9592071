// The scenarios of a curriculum stage (trainer/curriculum.h), episode by episode (issue 13):
// what the trainer flies in the training seed domain and what it validates on at a stage's
// end in the validation domain.
//
// Episode `index` of `stage` in `domain` with base seed `base` has the scenario seed
// s = ScenarioSeed(domain, base, index) (core/scenario.h). A stage that does not mix
// (Stage::Mixed() false) flies GenerateScenario of `agents` UAVs, `non_cooperative` of them
// taking no advice, with seed s: the scenarios of every run before stages could mix. A mixed
// stage draws, from a generator of its own seeded by SplitMix64Hash(s ^ "mix"), in this order:
// N uniform in [agents, agents_max]; a city patch when a draw U(0, 1) is below city_share; and,
// with non_cooperative_share P > 0, K = floor(P N) plus one when a draw U(0, 1) is below
// P N - floor(P N), at most N - 1 (else K = non_cooperative, at most N - 1). Then it flies
// GeneratePatch (core/city_patch.h, density_per_km2) or GenerateScenario of N UAVs, K of them
// non-cooperative, with seed s.
// So an episode's scenario is a function of (stage, domain, base, index) alone: the same seed
// gives the same episodes, and ranks that fly different episode indices fly different seeds.
//
// Pure; throws what the generators throw when they find no scenario.
#ifndef UAVCR_TRAINER_EPISODE_MIX_H_
#define UAVCR_TRAINER_EPISODE_MIX_H_

#include <cstdint>
#include <vector>

#include "core/scenario.h"
#include "trainer/curriculum.h"

namespace uavcr::trainer {

Scenario StageScenario(const Stage& stage, SeedDomain domain, uint64_t base_seed, uint64_t index);

// Episodes 0..count-1 of `stage` in `domain`: the stage's validation set.
std::vector<Scenario> StageScenarios(const Stage& stage, SeedDomain domain, uint64_t base_seed,
                                     int count);

// Whether `scenario` is a city patch (else an Algorithm 1 encounter).
bool IsCityPatch(const Scenario& scenario);

// Marks the last `count` UAVs of `traffic` non-cooperative and the others cooperative, as both
// generators do for their `non_cooperative`. Precondition: 0 <= count <= traffic.size().
void SetNonCooperative(int count, Traffic* traffic);

}  // namespace uavcr::trainer

#endif  // UAVCR_TRAINER_EPISODE_MIX_H_
