// Greedy evaluation on held-out scenarios (SPEC §9): every policy flies the same scenarios
// of the evaluation seed domain (never a training seed) through core's episode runner, the
// same loop the service's clients use.
#ifndef UAVCR_TRAINER_EVALUATION_H_
#define UAVCR_TRAINER_EVALUATION_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/episode.h"
#include "core/policy.h"
#include "core/scenario.h"
#include "core/simulator.h"
#include "report/summary.h"

namespace uavcr::trainer {

// What is evaluated: uavcr::EvalScenarios(agents, episodes, seed, non_cooperative).
struct EvalSetup {
  int agents = 3;
  int episodes = 1000;
  uint64_t seed = 1;
  int non_cooperative = 0;
};

// Flies `policy` on every scenario with `options` (its separation builds the graph).
report::PolicyResult EvaluatePolicy(const Policy& policy, const std::vector<Scenario>& scenarios,
                            const SimOptions& options);

// `policy`'s result, then its shielded twin's (MakeShielded with options.separation, named
// policy->Name() + "+shield") on the same scenarios.
std::vector<report::PolicyResult> EvaluateWithShield(std::shared_ptr<const Policy> policy,
                                                     const std::vector<Scenario>& scenarios,
                                                     const SimOptions& options);

}  // namespace uavcr::trainer

#endif  // UAVCR_TRAINER_EVALUATION_H_
