#include "report/summary.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/json_text.h"

namespace uavcr::report {
namespace {

// Numbers in JSON: shortest round-trippable form is not needed, 10 significant digits are
// plenty for rates and means; non-finite values (no sample) become null.
std::string JsonNumber(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  return buf;
}

// Separation is 1e300 when no vertically overlapping pair was ever seen: show it as such.
double ShownSeparation(double m) { return m >= 1e299 ? INFINITY : m; }

}  // namespace

std::string FormatEvalTable(const std::vector<EvalReport>& reports) {
  std::ostringstream out;
  char line[320];
  std::snprintf(line, sizeof(line),
                "%-6s %-21s %9s %7s %8s %11s %6s %8s %9s %6s %6s %6s %9s %8s\n", "agents",
                "policy", "solved", "rate", "LoS/ep", "LoSsteps/ep", "NMAC", "|dev|deg",
                "minsep_m", "LEFT", "NONE", "RIGHT", "shield_ch", "unresolv");
  out << line;
  for (const EvalReport& r : reports) {
    for (const PolicyResult& p : r.policies) {
      const Summary& s = p.summary;
      char solved[32];
      std::snprintf(solved, sizeof(solved), "%d/%d", s.solved, s.episodes);
      std::snprintf(line, sizeof(line),
                    "%-6d %-21s %9s %7.3f %8.3f %11.3f %6d %8.2f %9.1f %6.3f %6.3f %6.3f %9ld "
                    "%8ld\n",
                    r.agents, p.policy.c_str(), solved, s.solved_rate, s.los_per_episode,
                    s.los_steps_per_episode, s.nmac_episodes, s.mean_abs_deviation_deg,
                    ShownSeparation(s.min_separation_m), s.action_frequency[0],
                    s.action_frequency[1], s.action_frequency[2], s.shield_overrides,
                    s.unresolvable_components);
      out << line;
    }
  }
  return out.str();
}

std::string EvalReportJson(const EvalReport& report) {
  std::ostringstream out;
  out << "{\n  \"agents\": " << report.agents << ",\n  \"episodes\": " << report.episodes
      << ",\n  \"resume\": " << (report.resume ? "true" : "false")
      << ",\n  \"seed\": " << report.seed << ",\n  \"non_cooperative\": " << report.non_cooperative
      << ",\n  \"scenarios\": " << JsonQuote(report.scenarios) << ",\n  \"policies\": {";
  for (size_t i = 0; i < report.policies.size(); ++i) {
    const Summary& s = report.policies[i].summary;
    out << (i == 0 ? "\n" : ",\n") << "    " << JsonQuote(report.policies[i].policy) << ": {"
        << "\"solved_rate\": " << JsonNumber(s.solved_rate)
        << ", \"los_per_episode\": " << JsonNumber(s.los_per_episode)
        << ", \"los_steps_per_episode\": " << JsonNumber(s.los_steps_per_episode)
        << ", \"nmac_episodes\": " << s.nmac_episodes
        << ", \"mean_abs_deviation_deg\": " << JsonNumber(s.mean_abs_deviation_deg)
        << ", \"solved\": " << s.solved << ", \"nmac_events\": " << s.nmac_events
        << ", \"min_separation_m\": " << JsonNumber(ShownSeparation(s.min_separation_m))
        << ", \"total_actions\": " << s.total_actions
        << ", \"shield_overrides\": " << s.shield_overrides
        << ", \"unresolvable_components\": " << s.unresolvable_components
        << ", \"resumes\": " << s.resumes << ", \"advised_uavs\": " << s.advised_uavs
        << ", \"back_on_route_rate\": " << JsonNumber(s.back_on_route_rate)
        << ", \"time_to_route_s\": " << JsonNumber(s.time_to_route_s)
        << ", \"extra_path_fraction\": " << JsonNumber(s.extra_path_fraction)
        << ", \"final_abs_deviation_deg\": " << JsonNumber(s.final_abs_deviation_deg)
        << ", \"action_frequency\": {";
    for (int a = 0; a < kNumActions; ++a) {
      out << (a == 0 ? "" : ", ") << JsonQuote(std::string(ActionName(static_cast<Action>(a))))
          << ": " << JsonNumber(s.action_frequency[a]);
    }
    out << "}}";
  }
  out << (report.policies.empty() ? "}\n}" : "\n  }\n}");
  return out.str();
}

std::string EvalReportsJson(const std::vector<EvalReport>& reports) {
  if (reports.size() == 1) return EvalReportJson(reports.front()) + "\n";
  std::string out = "[";
  for (size_t i = 0; i < reports.size(); ++i) {
    out += (i == 0 ? "\n" : ",\n") + EvalReportJson(reports[i]);
  }
  return out + "\n]\n";
}

}  // namespace uavcr::report
