#include "trainer/evaluation.h"

namespace uavcr::trainer {

report::EvalReport ReportOf(const io::EvalSet& set) {
  report::EvalReport report;
  report.agents = set.agents;
  report.episodes = static_cast<int>(set.scenarios.size());
  report.seed = set.seed;
  report.non_cooperative = set.non_cooperative;
  report.scenarios = set.source;
  if (set.source == "generated") report.domain = SeedDomainName(set.domain);
  return report;
}

report::PolicyResult EvaluatePolicy(const Policy& policy, const std::vector<Scenario>& scenarios,
                                    const SimOptions& options) {
  std::vector<EpisodeStats> stats;
  stats.reserve(scenarios.size());
  for (const Scenario& s : scenarios) stats.push_back(RunEpisode(s.traffic, policy, options).stats);
  return report::PolicyResult{policy.Name(), Summarize(stats, policy.actions())};
}

}  // namespace uavcr::trainer
