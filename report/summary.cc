#include "report/summary.h"

#include <algorithm>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "core/action_set.h"

namespace uavcr::report {

std::string FormatEvalTable(const std::vector<EvalReport>& reports) {
  // One column per action of the set (the longest list any policy names; the paper's three
  // when none does), at least 6 wide.
  std::vector<std::string> names;
  for (const EvalReport& r : reports) {
    for (const PolicyResult& p : r.policies) {
      if (p.summary.action_names.size() > names.size()) names = p.summary.action_names;
    }
  }
  if (names.empty()) names = ActionSet::Paper().Names();
  if (names.size() > static_cast<size_t>(kMaxActions)) names.resize(kMaxActions);
  std::vector<int> widths;
  for (const std::string& n : names) widths.push_back(std::max(6, static_cast<int>(n.size())));
  std::ostringstream out;
  char line[320];
  std::snprintf(line, sizeof(line), "%-6s %-21s %9s %7s %8s %11s %6s %8s %9s", "agents", "policy",
                "solved", "rate", "LoS/ep", "LoSsteps/ep", "NMAC", "|dev|deg", "minsep_m");
  out << line;
  for (size_t a = 0; a < names.size(); ++a) {
    std::snprintf(line, sizeof(line), " %*s", widths[a], names[a].c_str());
    out << line;
  }
  std::snprintf(line, sizeof(line), " %9s %8s\n", "shield_ch", "unresolv");
  out << line;
  for (const EvalReport& r : reports) {
    for (const PolicyResult& p : r.policies) {
      const Summary& s = p.summary;
      char solved[32];
      std::snprintf(solved, sizeof(solved), "%d/%d", s.solved, s.episodes);
      std::snprintf(line, sizeof(line), "%-6d %-21s %9s %7.3f %8.3f %11.3f %6d %8.2f %9.1f",
                    r.agents, p.policy.c_str(), solved, s.solved_rate, s.los_per_episode,
                    s.los_steps_per_episode, s.nmac_episodes, s.mean_abs_deviation_deg,
                    s.min_separation_m);
      out << line;
      for (size_t a = 0; a < names.size(); ++a) {
        std::snprintf(line, sizeof(line), " %*.3f", widths[a], s.action_frequency[a]);
        out << line;
      }
      std::snprintf(line, sizeof(line), " %9ld %8ld\n", s.shield_overrides,
                    s.unresolvable_components);
      out << line;
    }
  }
  return out.str();
}

void WriteSummaryFields(const Summary& s, JsonWriter* json) {
  JsonWriter& j = *json;
  j.Field("episodes", s.episodes);
  j.Field("solved", s.solved);
  j.Field("solved_rate", s.solved_rate);
  j.Field("los_per_episode", s.los_per_episode);
  j.Field("los_steps_per_episode", s.los_steps_per_episode);
  j.Field("nmac_episodes", s.nmac_episodes);
  j.Field("nmac_events", s.nmac_events);
  j.Field("mean_abs_deviation_deg", s.mean_abs_deviation_deg);
  j.Field("min_separation_m", s.min_separation_m);  // +infinity: null
  j.Key("action_frequency").BeginObject();
  // Keyed by the set's action names (the paper's when the summary names none).
  if (s.action_names.empty()) {
    for (int a = 0; a < kNumActions; ++a) {
      j.Field(ActionName(static_cast<Action>(a)), s.action_frequency[a]);
    }
  } else {
    for (size_t a = 0; a < s.action_names.size() && a < s.action_frequency.size(); ++a) {
      j.Field(s.action_names[a], s.action_frequency[a]);
    }
  }
  j.EndObject();
  j.Field("total_actions", static_cast<int64_t>(s.total_actions));
  j.Field("shield_overrides", static_cast<int64_t>(s.shield_overrides));
  j.Field("unresolvable_components", static_cast<int64_t>(s.unresolvable_components));
  j.Field("resumes", static_cast<int64_t>(s.resumes));
  j.Field("advised_uavs", static_cast<int64_t>(s.advised_uavs));
  j.Field("back_on_route_rate", s.back_on_route_rate);  // NaN (no UAV advised): null
  j.Field("time_to_route_s", s.time_to_route_s);
  j.Field("extra_path_fraction", s.extra_path_fraction);
  j.Field("final_abs_deviation_deg", s.final_abs_deviation_deg);
}

std::string EvalReportsJson(const std::vector<EvalReport>& reports) {
  JsonWriter j;
  if (reports.size() != 1) j.BeginArray();
  for (const EvalReport& r : reports) {
    j.BeginObject();
    j.Field("agents", r.agents);
    j.Field("episodes", r.episodes);
    j.Field("resume", r.resume);
    j.Field("episode_length_s", r.episode_length_s);
    j.Field("seed", r.seed);
    j.Field("non_cooperative", r.non_cooperative);
    j.Field("scenarios", r.scenarios);
    if (!r.domain.empty()) j.Field("domain", r.domain);
    j.Key("policies").BeginObject();
    for (const PolicyResult& p : r.policies) {
      j.Key(p.policy).BeginObject();
      WriteSummaryFields(p.summary, &j);
      j.EndObject();
    }
    j.EndObject();
    j.EndObject();
  }
  if (reports.size() != 1) j.EndArray();
  return j.str();
}

}  // namespace uavcr::report
