#include "trainer/evaluation.h"

namespace uavcr::trainer {

report::PolicyResult EvaluatePolicy(const Policy& policy, const std::vector<Scenario>& scenarios,
                            const SimOptions& options) {
  std::vector<EpisodeStats> stats;
  stats.reserve(scenarios.size());
  for (const Scenario& s : scenarios) stats.push_back(RunEpisode(s.traffic, policy, options).stats);
  return report::PolicyResult{policy.Name(), Summarize(stats)};
}

}  // namespace uavcr::trainer
