// Kinematic simulator in the local frame (SPEC §4). UAVs fly straight at constant speed and
// vertical speed; a commanded track is reached at the yaw-rate limit (90 deg/s: a 15 deg
// turn takes 1/6 s) along a circular arc. The motion is core/flight_path.h's, the one the
// shield predicts with. Records the paper's per-episode figures as it steps, in continuous
// time (SPEC §1): every step looks at the whole flown paths, not at their end points.
//
// Routes (issue 12, core/route.h). A UAV that is not under an advisory navigates: at the
// start of every step it is commanded toward its next waypoint (RouteTrack, re-steered only
// beyond kRouteSteerDeadBandDeg), and at the end of every step the waypoints it has passed
// (within kWaypointCaptureRadiusM, or beyond the waypoint's line square to the leg) are
// dropped, the intended track becoming the next leg's; after the last one it holds its
// track. Without a route a navigating UAV holds its command, as before routes existed.
// An advisory (advised, not a resume; but not "keep heading" to a UAV that is navigating,
// which changes nothing) takes the UAV off navigation: it holds the advised track until a
// resume (UavDecision::resume) hands it back, or until a decision leaves it unadvised while
// it is on its route (OnRoute: within kRouteTrackToleranceDeg of RouteTrack).
// Non-cooperative UAVs navigate too.
//
// Speed and altitude (issue 13, core/action_set.h). An advisory that sets a target speed
// commands it: the UAV reaches it after its turn at acceleration_mps2 (1.5 m/s^2: a 3 m/s
// step in 2 s). One that sets a target vertical speed commands it as a step, flown inside
// [band_min_m, band_max_m] (50-150 m), levelling off at the edge (core/flight_path.h). Both
// hold until another advisory sets them; routes and resumption steer the track only. A UAV
// never given a vertical command keeps its vertical speed, band or not.
//
// Not thread-safe; deterministic (no randomness, no clock).
#ifndef UAVCR_CORE_SIMULATOR_H_
#define UAVCR_CORE_SIMULATOR_H_

#include <array>
#include <limits>
#include <optional>
#include <vector>

#include "core/conflict_graph.h"
#include "core/cpa.h"
#include "core/flight_path.h"
#include "core/params.h"
#include "core/policy.h"
#include "core/traffic.h"

namespace uavcr {

// Up to this many UAVs, min_separation_m is exact over all counting, vertically overlapping
// pairs, whatever their distance. Above it (city-scale traffic) only pairs within a step's
// reach of R are looked at (a broad phase on core/detection.h's grid with R grown by
// 2 x max speed x dt): min_separation_m is then exact whenever it is below R, and otherwise
// the smallest separation among those pairs (+infinity when there are none). LoS and NMAC
// figures are exact at every size.
inline constexpr int kExactMinSeparationMaxUavs = 256;

struct SimOptions {
  double step_s = kSimStepS;
  double decision_interval_s = kDecisionIntervalS;
  double episode_length_s = kEpisodeLengthS;
  double yaw_rate_deg_per_s = kMaxYawRateDegPerS;
  double acceleration_mps2 = kMaxAccelerationMps2;
  double band_min_m = kAltitudeBandMinM;
  double band_max_m = kAltitudeBandMaxM;
  SeparationParams separation{};
};

// Per-episode figures (SPEC §9), in continuous time along the flown paths (PassPair of
// core/flight_path.h: exact on straight flight, within kArcDistanceTolM during turns).
// Pairs of two non-cooperative UAVs never count.
struct EpisodeStats {
  // Entries of a pair into the LoS volume at any instant: a pair already in LoS at t = 0
  // counts once, a pair staying in across steps once, a pair entering and leaving within one
  // step once, a pair leaving and coming back twice.
  int los_events = 0;
  // Simulation steps (the paper's seconds) holding at least one instant of LoS.
  int los_steps = 0;
  int nmac_events = 0;  // entries into the NMAC volume, counted like los_events
  // Smallest horizontal distance of a vertically overlapping pair at any instant (see
  // kExactMinSeparationMaxUavs); +infinity when no pair ever overlaps vertically (JSON: null).
  double min_separation_m = std::numeric_limits<double>::infinity();
  std::array<int, kMaxActions> action_counts{};  // advised actions, by Action index
  int decisions = 0;                             // decision steps taken
  // Mean and max over cooperative UAVs and steps of |track - intended track|, degrees.
  double mean_abs_deviation_deg = 0.0;
  double max_abs_deviation_deg = 0.0;
  double deviation_sum_deg = 0.0;  // accumulator behind the mean
  int deviation_samples = 0;
  // From the decisions applied (shielded policies, core/shield.h; zero for others), summed
  // over decisions: advisories of cooperative UAVs that the shield changed, and
  // conflict-graph components unresolvable at decision time.
  int shield_overrides = 0;
  int unresolvable_components = 0;

  // Routes and resumption (issue 12), as of the last step (the episode's end once Done()).
  // "Advised UAVs": cooperative UAVs given at least one advisory other than a resume.
  // Resume decisions that handed a cooperative UAV holding an advised track back to its
  // route (not those sent to a UAV already navigating: one caught mid-turn at a waypoint).
  int resumes = 0;
  int advised_uavs = 0;
  int back_on_route_uavs = 0;  // advised UAVs OnRoute (core/route.h) now
  // Over the advised UAVs back on route: time from the CPA of their last conflict (as
  // predicted at the last decision that saw it, NoteConflicts) to the end of their last
  // step off route (0 when they were back before it).
  double time_to_route_sum_s = 0.0;
  // Over the advised UAVs: path flown, and progress made along the route (RemainingRouteM's
  // decrease, step by step).
  double advised_flown_m = 0.0;
  double advised_progress_m = 0.0;
  // |track - intended track| of cooperative UAVs now, summed, and how many.
  double final_deviation_sum_deg = 0.0;
  int final_deviation_samples = 0;

  bool solved() const { return los_events == 0; }
};

class Simulator {
 public:
  // Throws std::invalid_argument on non-positive times or yaw rate, an NMAC volume not inside
  // the LoS volume, or a negative speed. Pairs in LoS (NMAC) at t = 0 are counted as LoS
  // (NMAC) events.
  Simulator(Traffic initial, SimOptions options = {});

  const Traffic& traffic() const { return traffic_; }
  const SimOptions& options() const { return options_; }
  double time_s() const { return time_s_; }
  bool Done() const;
  const EpisodeStats& stats() const { return stats_; }

  // Applies one decision (one entry per UAV, else std::invalid_argument): advised cooperative
  // UAVs get their target track (and target speed and vertical speed where set), counted in
  // action_counts; everything else keeps its command.
  void Apply(const Decision& decision);
  // Commands a track directly (non-counted; e.g. scripted traffic). The UAV stops navigating
  // its route until a resume.
  void CommandTrack(int uav, double track_deg);
  // The conflicts seen at the current decision (the graph's edges for traffic()): their
  // predicted CPA times feed time_to_route_sum_s. Optional; RunEpisode calls it.
  void NoteConflicts(const std::vector<Conflict>& conflicts);
  // Whether `uav` navigates its route now (not under an advisory).
  bool navigating(int uav) const { return navigating_.at(uav) != 0; }
  // Advances by dt (default options().step_s) along PlanFlight's paths and updates the
  // figures over the whole of [t, t + dt].
  void Step(double dt_s);
  void Step() { Step(options_.step_s); }
  // Steps until the next decision time (decision_interval_s / step_s steps), never past the
  // end of the episode; the last step is shortened when the times do not divide.
  void StepToNextDecision();

 private:
  // paths_ = every UAV's flight over the next dt_s from its current command.
  void PlanPaths(double dt_s);
  // Separation figures over paths_. With count_inside_at_start (t = 0 of the episode) a pair
  // inside a volume at the start counts as an event; otherwise only entries after it do.
  void AccountSeparation(bool count_inside_at_start);
  // Navigating UAVs: the command toward the next waypoint.
  void SteerAlongRoutes();
  // The route and deviation figures of stats_ from the current traffic.
  void UpdateRouteFigures();

  Traffic traffic_;
  SimOptions options_;
  std::vector<double> commanded_track_deg_;
  std::vector<double> commanded_speed_mps_;
  std::vector<std::optional<double>> commanded_vertical_speed_mps_;
  std::vector<FlightPathEval> paths_;  // scratch, reused every step
  // Per UAV: navigating its route (1) or holding an advisory (0); advised at least once;
  // when its last conflict's CPA is predicted and when it was last seen off route; path
  // flown and route progress made.
  std::vector<char> navigating_;
  std::vector<char> ever_advised_;
  std::vector<double> last_cpa_s_;
  std::vector<double> off_route_until_s_;
  std::vector<double> flown_m_;
  std::vector<double> progress_m_;
  double time_s_ = 0.0;
  EpisodeStats stats_;
};

}  // namespace uavcr

#endif  // UAVCR_CORE_SIMULATOR_H_
