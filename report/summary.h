// Evaluation summaries as a table for people and as JSON for scripts and the README: the one
// form of the figures that `uavcr-train eval`, `uavcr-baselines` and `uavcr-sim fly` print.
//
// JSON of a Summary (WriteSummaryFields, the fields of an enclosing object; SPEC §9, more keys
// than the required ones):
//   "episodes", "solved", "solved_rate", "los_per_episode", "los_steps_per_episode",
//   "nmac_episodes", "nmac_events", "mean_abs_deviation_deg",
//   "min_separation_m" (null when no pair ever overlapped vertically),
//   "action_frequency": {"LEFT", "NONE", "RIGHT", then the action set's further actions by
//   name}, "total_actions", "shield_overrides",
//   "unresolvable_components".
// JSON of one report:
//   {"agents": K, "episodes": E, "seed": S, "non_cooperative": C, "scenarios": "generated",
//    "policies": {"none": {<summary fields>}, "mvp": {...}, ...}}
// shield_overrides: advisories the verifying shield changed; unresolvable_components:
// conflict-graph components the shield found unresolvable at decision time; both totals over
// the episodes, 0 for unshielded policies.
// Routes and resumption: "resume": true|false beside "agents", and per policy "resumes",
// "advised_uavs", "back_on_route_rate", "time_to_route_s", "extra_path_fraction",
// "final_abs_deviation_deg" (Summary; null when undefined, e.g. no UAV advised).
// Policies appear in the order given. Numbers as report/json_writer.h writes them. No
// LibTorch, no gRPC: only core types.
#ifndef UAVCR_REPORT_SUMMARY_H_
#define UAVCR_REPORT_SUMMARY_H_

#include <cstdint>
#include <string>
#include <vector>

#include "core/episode.h"
#include "core/params.h"
#include "report/json_writer.h"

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
  std::string domain{};  // of generated scenarios: "evaluate" or "validate"; "" for a file
  std::vector<PolicyResult> policies;
  bool resume = false;  // every policy followed by resumption (core/resume.h)
  double episode_length_s = kEpisodeLengthS;  // simulated time per episode
};

// One row per (report, policy): agents, policy, solved, solved rate, LoS/episode, LoS
// steps/episode, NMAC episodes, mean |deviation|, minimum separation ("inf" when none),
// shares of the paper's three actions (the JSON has every action of the set), shield
// overrides and unresolvable components (totals). Ends with a newline.
std::string FormatEvalTable(const std::vector<EvalReport>& reports);

// The figures of `summary` as fields of the writer's current object (see above).
void WriteSummaryFields(const Summary& summary, JsonWriter* json);
// One report: its object. Several: a JSON array of their objects. Ends with a newline.
std::string EvalReportsJson(const std::vector<EvalReport>& reports);

}  // namespace uavcr::report

#endif  // UAVCR_REPORT_SUMMARY_H_
