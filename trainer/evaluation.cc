#include "trainer/evaluation.h"

#include <utility>

#include "core/shield.h"

namespace uavcr::trainer {

report::PolicyResult EvaluatePolicy(const Policy& policy, const std::vector<Scenario>& scenarios,
                            const SimOptions& options) {
  std::vector<EpisodeStats> stats;
  stats.reserve(scenarios.size());
  for (const Scenario& s : scenarios) stats.push_back(RunEpisode(s.traffic, policy, options).stats);
  return report::PolicyResult{policy.Name(), Summarize(stats)};
}

std::vector<report::PolicyResult> EvaluateWithShield(std::shared_ptr<const Policy> policy,
                                                     const std::vector<Scenario>& scenarios,
                                                     const SimOptions& options) {
  std::vector<report::PolicyResult> results;
  results.push_back(EvaluatePolicy(*policy, scenarios, options));
  const std::shared_ptr<const ShieldPolicy> shielded =
      MakeShielded(std::move(policy), options.separation);
  results.push_back(EvaluatePolicy(*shielded, scenarios, options));
  return results;
}

}  // namespace uavcr::trainer
