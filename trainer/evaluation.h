// Greedy evaluation on held-out scenarios (SPEC §9): every policy flies the same scenarios
// (io/eval_set.h: of the evaluation seed domain, never a training seed, or of a file) through
// core's episode runner, the same loop the service's clients use.
#ifndef UAVCR_TRAINER_EVALUATION_H_
#define UAVCR_TRAINER_EVALUATION_H_

#include <string>
#include <vector>

#include "core/episode.h"
#include "core/policy.h"
#include "core/scenario.h"
#include "core/simulator.h"
#include "io/eval_set.h"
#include "report/summary.h"

namespace uavcr::trainer {

// Flies `policy` on every scenario with `options` (its separation builds the graph).
// A report of `set` (agents, episodes, seed, source) with no policy yet.
report::EvalReport ReportOf(const io::EvalSet& set);

report::PolicyResult EvaluatePolicy(const Policy& policy, const std::vector<Scenario>& scenarios,
                            const SimOptions& options);

}  // namespace uavcr::trainer

#endif  // UAVCR_TRAINER_EVALUATION_H_
