// Episode runner: flies a policy on generated scenarios and aggregates the paper's figures
// (SPEC §9). The decide step is a callback so the same loop runs with an in-process policy
// (trainer eval, the main job) and with a remote service (the simulated-traffic client).
#ifndef UAVCR_CORE_EPISODE_H_
#define UAVCR_CORE_EPISODE_H_

#include <array>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "core/policy.h"
#include "core/scenario.h"
#include "core/simulator.h"

namespace uavcr {

// One decision for the simulator's current traffic. `graph` is built with the simulator's
// separation parameters.
using DecideFn = std::function<Decision(const ConflictGraph& graph, const Traffic& traffic)>;

// What happened at one decision step, for pictures and traces.
struct DecisionRecord {
  double time_s = 0.0;
  Traffic traffic;  // before applying the decision
  Decision decision;
  std::vector<Conflict> conflicts;
};

struct EpisodeResult {
  EpisodeStats stats;
  std::vector<DecisionRecord> trace;  // filled when requested
  Traffic final_traffic;
};

// Flies `initial` for one episode: at every decision time (t = 0, 2, ... s) build the
// conflict graph with options.separation (broad phase), decide, apply, and step to the next
// decision, until options.episode_length_s. `decide` must return one entry per UAV.
EpisodeResult RunEpisode(const Traffic& initial, const DecideFn& decide,
                         const SimOptions& options = {}, bool keep_trace = false);
EpisodeResult RunEpisode(const Traffic& initial, const Policy& policy,
                         const SimOptions& options = {}, bool keep_trace = false);

struct Summary {
  int episodes = 0;
  double solved_rate = 0.0;  // share of episodes with no LoS
  int solved = 0;
  double los_per_episode = 0.0;
  double los_steps_per_episode = 0.0;
  int nmac_episodes = 0;
  int nmac_events = 0;
  double mean_abs_deviation_deg = 0.0;
  // Smallest over the episodes; +infinity when no pair ever overlapped vertically (or no
  // episode), written as null in JSON.
  double min_separation_m = std::numeric_limits<double>::infinity();
  // Shares of advised actions, by Action index, and the names of the set's actions
  // (Summarize's `actions`; action_frequency[a] for a < action_names.size()).
  std::array<double, kMaxActions> action_frequency{};
  std::vector<std::string> action_names;
  long total_actions = 0;
  // Totals over the episodes (EpisodeStats): advisories the shield changed, and components
  // unresolvable at decision time. Zero for unshielded policies.
  long shield_overrides = 0;
  long unresolvable_components = 0;
  // Routes and resumption (issue 12; EpisodeStats), pooled over the episodes' advised UAVs
  // (cooperative UAVs given an advisory other than a resume): the share back on their route
  // at the episode's end; the mean time from their last CPA to back on route, over those
  // back (NaN when none is); flown path over route progress, minus 1 (NaN when none made
  // progress); and the mean |track - intended track| of cooperative UAVs at the end.
  long resumes = 0;
  long advised_uavs = 0;
  double back_on_route_rate = 0.0;  // NaN when no UAV was advised
  double time_to_route_s = 0.0;
  double extra_path_fraction = 0.0;
  double final_abs_deviation_deg = 0.0;
};

// Means per episode; mean_abs_deviation_deg pools every (UAV, step) sample; action
// frequencies pool every advised action. All zeros for no episodes (and no minimum
// separation).
// Actions are those of `actions` (the episodes' policy's set).
Summary Summarize(const std::vector<EpisodeStats>& episodes,
                  const ActionSet& actions = ActionSet::Paper());
// The same for actions known by name only, index by index (at most kMaxActions).
Summary Summarize(const std::vector<EpisodeStats>& episodes,
                  const std::vector<std::string>& action_names);

}  // namespace uavcr

#endif  // UAVCR_CORE_EPISODE_H_
