// Kinematic simulator in the local frame (SPEC §4). UAVs fly straight at constant speed and
// vertical speed; a commanded track is reached at the yaw-rate limit (90 deg/s: a 15 deg
// turn takes 1/6 s), integrated exactly along the arc. Records the paper's per-episode
// figures as it steps.
//
// Not thread-safe; deterministic (no randomness, no clock).
#ifndef UAVCR_CORE_SIMULATOR_H_
#define UAVCR_CORE_SIMULATOR_H_

#include <array>
#include <set>
#include <utility>
#include <vector>

#include "core/cpa.h"
#include "core/params.h"
#include "core/policy.h"
#include "core/traffic.h"

namespace uavcr {

// Up to this many UAVs the minimum separation is exact over all vertically overlapping pairs;
// above it (city-scale traffic) only pairs within R are looked at (broad phase), so
// min_separation_m stays at its initial 1e300 while no pair is in LoS.
inline constexpr int kExactMinSeparationMaxUavs = 256;

struct SimOptions {
  double step_s = kSimStepS;
  double decision_interval_s = kDecisionIntervalS;
  double episode_length_s = kEpisodeLengthS;
  double yaw_rate_deg_per_s = kMaxYawRateDegPerS;
  SeparationParams separation{};
};

// Per-episode figures (SPEC §9). Pairs of two non-cooperative UAVs never count.
struct EpisodeStats {
  int los_events = 0;   // pairs entering LoS (a pair already in LoS at t = 0 counts once)
  int los_steps = 0;    // simulation steps that end with at least one pair in LoS
  int nmac_events = 0;  // pairs entering NMAC
  // Smallest horizontal distance of a vertically overlapping pair, at t = 0 and at the end
  // of every step (see kExactMinSeparationMaxUavs).
  double min_separation_m = 1e300;
  std::array<int, kNumActions> action_counts{};  // advised actions, by Action
  int decisions = 0;                             // decision steps taken
  // Mean and max over cooperative UAVs and steps of |track - intended track|, degrees.
  double mean_abs_deviation_deg = 0.0;
  double max_abs_deviation_deg = 0.0;
  double deviation_sum_deg = 0.0;  // accumulator behind the mean
  int deviation_samples = 0;

  bool solved() const { return los_events == 0; }
};

class Simulator {
 public:
  // Throws std::invalid_argument on non-positive times or yaw rate, an NMAC volume not inside
  // the LoS volume, or a negative speed. Pairs in LoS at t = 0 are counted as LoS events.
  Simulator(Traffic initial, SimOptions options = {});

  const Traffic& traffic() const { return traffic_; }
  const SimOptions& options() const { return options_; }
  double time_s() const { return time_s_; }
  bool Done() const;
  const EpisodeStats& stats() const { return stats_; }

  // Applies one decision (one entry per UAV, else std::invalid_argument): advised cooperative
  // UAVs get their target track, counted in action_counts; everything else keeps its command.
  void Apply(const Decision& decision);
  // Commands a track directly (non-counted; e.g. scripted traffic).
  void CommandTrack(int uav, double track_deg);
  // Advances by dt (default options().step_s) and updates the figures.
  void Step(double dt_s);
  void Step() { Step(options_.step_s); }
  // Steps until the next decision time (decision_interval_s / step_s steps), never past the
  // end of the episode; the last step is shortened when the times do not divide.
  void StepToNextDecision();

 private:
  void UpdateSeparationStats();

  Traffic traffic_;
  SimOptions options_;
  std::vector<double> commanded_track_deg_;
  double time_s_ = 0.0;
  EpisodeStats stats_;
  std::set<std::pair<int, int>> in_los_;
  std::set<std::pair<int, int>> in_nmac_;
};

}  // namespace uavcr

#endif  // UAVCR_CORE_SIMULATOR_H_
