// Evaluation reports shared by the baseline evaluation (uavcr-baselines) and
// `uavcr-train eval`: a fixed-width table for people and JSON for scripts and the README.
//
// JSON shape of one report (SPEC §9, issue 3; more keys than the required ones):
//   {"agents": K, "episodes": E, "seed": S, "non_cooperative": C, "scenarios": "generated",
//    "policies": {"none": {"solved_rate": .., "los_per_episode": ..,
//                          "los_steps_per_episode": .., "nmac_episodes": ..,
//                          "mean_abs_deviation_deg": .., "solved": .., "nmac_events": ..,
//                          "min_separation_m": .., "total_actions": ..,
//                          "shield_overrides": .., "unresolvable_components": ..,
//                          "action_frequency": {"LEFT": .., "NONE": .., "RIGHT": ..}}, ...}}
// shield_overrides: advisories the verifying shield changed; unresolvable_components:
// conflict-graph components the shield found unresolvable at decision time; both totals over
// the episodes, 0 for unshielded policies.
// Routes and resumption (issue 12): "resume": true|false beside "agents", and per policy
// "resumes", "advised_uavs", "back_on_route_rate", "time_to_route_s", "extra_path_fraction",
// "final_abs_deviation_deg" (Summary; null when undefined, e.g. no UAV advised).
// Policies appear in the order given. No LibTorch, no gRPC: only core types.
#ifndef UAVCR_REPORT_SUMMARY_H_
#define UAVCR_REPORT_SUMMARY_H_

#include <cstdint>
#include <string>
#include <vector>

#include "core/episode.h"

namespace uavcr::report {

struct PolicyResult {
  std::string policy;  // "none", "mvp", "mvp_continuous", "dgn", ...
  Summary summary;
};

// One evaluation: every policy flown on the same E scenarios of K UAVs.
struct EvalReport {
  int agents = 0;
  int episodes = 0;
  uint64_t seed = 0;
  int non_cooperative = 0;
  std::string scenarios = "generated";  // or the scenario file they came from
  std::vector<PolicyResult> policies;
  bool resume = false;  // every policy followed by resumption (core/resume.h)
};

// One row per (report, policy): agents, policy, solved, solved rate, LoS/episode, LoS
// steps/episode, NMAC episodes, mean |deviation|, minimum separation, action shares, shield
// overrides and unresolvable components (totals).
// Ends with a newline.
std::string FormatEvalTable(const std::vector<EvalReport>& reports);

// The JSON object of one report (pretty-printed, no trailing newline).
std::string EvalReportJson(const EvalReport& report);
// One report: its object. Several: a JSON array of their objects. Ends with a newline.
std::string EvalReportsJson(const std::vector<EvalReport>& reports);

}  // namespace uavcr::report

#endif  // UAVCR_REPORT_SUMMARY_H_
