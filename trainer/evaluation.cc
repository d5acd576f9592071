#include "trainer/evaluation.h"

namespace uavcr::trainer {

std::vector<Scenario> EvalScenarios(const EvalSetup& setup) {
  ScenarioParams params;
  params.target = setup.agents;
  params.non_cooperative = setup.non_cooperative;
  std::vector<Scenario> out;
  out.reserve(setup.episodes);
  for (int e = 0; e < setup.episodes; ++e) {
    out.push_back(GenerateScenario(
        params, ScenarioSeed(SeedDomain::kEval, setup.seed, static_cast<uint64_t>(e))));
  }
  return out;
}

PolicyResult EvaluatePolicy(const Policy& policy, const std::vector<Scenario>& scenarios,
                            const SimOptions& options) {
  std::vector<EpisodeStats> stats;
  stats.reserve(scenarios.size());
  for (const Scenario& s : scenarios) stats.push_back(RunEpisode(s.traffic, policy, options).stats);
  return PolicyResult{policy.Name(), Summarize(stats)};
}

}  // namespace uavcr::trainer
