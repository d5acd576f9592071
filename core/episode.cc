#include "core/episode.h"

#include <algorithm>
#include <limits>

#include "core/conflict_graph.h"

namespace uavcr {

EpisodeResult RunEpisode(const Traffic& initial, const DecideFn& decide, const SimOptions& options,
                         bool keep_trace) {
  Simulator sim(initial, options);
  EpisodeResult result;
  while (!sim.Done()) {
    const ConflictGraph graph = BuildConflictGraph(sim.traffic(), options.separation);
    Decision decision = decide(graph, sim.traffic());
    if (keep_trace) {
      DecisionRecord record;
      record.time_s = sim.time_s();
      record.traffic = sim.traffic();
      record.decision = decision;
      record.conflicts = graph.edges();
      result.trace.push_back(std::move(record));
    }
    sim.NoteConflicts(graph.edges());
    sim.Apply(decision);
    sim.StepToNextDecision();
  }
  result.stats = sim.stats();
  result.final_traffic = sim.traffic();
  return result;
}

EpisodeResult RunEpisode(const Traffic& initial, const Policy& policy, const SimOptions& options,
                         bool keep_trace) {
  return RunEpisode(
      initial,
      [&policy](const ConflictGraph& graph, const Traffic& traffic) {
        return policy.Decide(graph, traffic);
      },
      options, keep_trace);
}

Summary Summarize(const std::vector<EpisodeStats>& episodes, const ActionSet& action_set) {
  return Summarize(episodes, action_set.Names());
}

Summary Summarize(const std::vector<EpisodeStats>& episodes,
                  const std::vector<std::string>& action_names) {
  Summary s;
  s.action_names = action_names;
  if (s.action_names.size() > static_cast<size_t>(kMaxActions)) s.action_names.resize(kMaxActions);
  const int num_actions = static_cast<int>(s.action_names.size());
  s.episodes = static_cast<int>(episodes.size());
  if (episodes.empty()) return s;
  long los_events = 0;
  long los_steps = 0;
  double deviation_sum = 0.0;
  long deviation_samples = 0;
  std::array<long, kMaxActions> actions{};
  long back = 0;
  double to_route_s = 0.0, flown_m = 0.0, progress_m = 0.0, final_dev = 0.0;
  long final_samples = 0;
  for (const EpisodeStats& e : episodes) {
    if (e.solved()) ++s.solved;
    if (e.nmac_events > 0) ++s.nmac_episodes;
    s.nmac_events += e.nmac_events;
    los_events += e.los_events;
    los_steps += e.los_steps;
    deviation_sum += e.deviation_sum_deg;
    deviation_samples += e.deviation_samples;
    s.min_separation_m = std::min(s.min_separation_m, e.min_separation_m);
    for (int a = 0; a < num_actions; ++a) actions[a] += e.action_counts[a];
    s.shield_overrides += e.shield_overrides;
    s.unresolvable_components += e.unresolvable_components;
    s.resumes += e.resumes;
    s.advised_uavs += e.advised_uavs;
    back += e.back_on_route_uavs;
    to_route_s += e.time_to_route_sum_s;
    flown_m += e.advised_flown_m;
    progress_m += e.advised_progress_m;
    final_dev += e.final_deviation_sum_deg;
    final_samples += e.final_deviation_samples;
  }
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  s.back_on_route_rate = s.advised_uavs > 0 ? static_cast<double>(back) / s.advised_uavs : kNaN;
  s.time_to_route_s = back > 0 ? to_route_s / back : kNaN;
  s.extra_path_fraction = progress_m > 0.0 ? flown_m / progress_m - 1.0 : kNaN;
  s.final_abs_deviation_deg = final_samples > 0 ? final_dev / final_samples : 0.0;
  const double n = static_cast<double>(s.episodes);
  s.solved_rate = s.solved / n;
  s.los_per_episode = los_events / n;
  s.los_steps_per_episode = los_steps / n;
  s.mean_abs_deviation_deg = deviation_samples > 0 ? deviation_sum / deviation_samples : 0.0;
  for (int a = 0; a < num_actions; ++a) s.total_actions += actions[a];
  for (int a = 0; a < num_actions; ++a) {
    s.action_frequency[a] =
        s.total_actions > 0 ? static_cast<double>(actions[a]) / s.total_actions : 0.0;
  }
  return s;
}

}  // namespace uavcr
