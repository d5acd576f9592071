#include "core/simulator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/angles.h"
#include "core/detection.h"
#include "core/flight_path.h"
#include "core/route.h"

namespace uavcr {
namespace {

// Times within this of a boundary count as on it (sums of non-dyadic steps drift).
constexpr double kTimeEpsS = 1e-9;
// Added to broad-phase reaches so that rounding in positions never drops a pair.
constexpr double kBroadPhaseMarginM = 1e-3;

bool PairCounts(const Traffic& traffic, int a, int b) {
  return traffic.uavs[a].cooperative || traffic.uavs[b].cooperative;
}

void Validate(const Traffic& traffic, const SimOptions& o) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("SimOptions: " + what); };
  if (!(o.step_s > 0.0)) fail("step_s=" + std::to_string(o.step_s) + " must be positive");
  if (!(o.decision_interval_s > 0.0)) {
    fail("decision_interval_s=" + std::to_string(o.decision_interval_s) + " must be positive");
  }
  if (!(o.episode_length_s > 0.0)) {
    fail("episode_length_s=" + std::to_string(o.episode_length_s) + " must be positive");
  }
  if (!(o.yaw_rate_deg_per_s > 0.0)) {
    fail("yaw_rate_deg_per_s=" + std::to_string(o.yaw_rate_deg_per_s) + " must be positive");
  }
  if (!(o.acceleration_mps2 > 0.0)) {
    fail("acceleration_mps2=" + std::to_string(o.acceleration_mps2) + " must be positive");
  }
  if (!(o.band_min_m < o.band_max_m)) fail("band_min_m must be below band_max_m");
  const SeparationParams& s = o.separation;
  if (!(s.radius_m > 0.0)) fail("separation.radius_m must be positive");
  // NMAC is looked for among the LoS pairs only.
  if (s.nmac_radius_m > s.radius_m || s.nmac_half_height_m > s.half_height_m) {
    fail("the NMAC volume must lie inside the LoS volume");
  }
  for (int i = 0; i < traffic.size(); ++i) {
    const UavState& u = traffic.uavs[i];
    if (!(u.speed_mps >= 0.0) || !std::isfinite(u.speed_mps)) {
      throw std::invalid_argument("uav[" + std::to_string(i) + "] \"" + u.id +
                                  "\": speed_mps=" + std::to_string(u.speed_mps) +
                                  " is not a finite non-negative number");
    }
  }
}

}  // namespace

Simulator::Simulator(Traffic initial, SimOptions options)
    : traffic_(std::move(initial)), options_(options) {
  Validate(traffic_, options_);
  commanded_track_deg_.reserve(traffic_.uavs.size());
  commanded_speed_mps_.reserve(traffic_.uavs.size());
  for (UavState& u : traffic_.uavs) {
    u.track_deg = WrapDeg360(u.track_deg);
    commanded_track_deg_.push_back(u.track_deg);
    commanded_speed_mps_.push_back(u.speed_mps);
  }
  commanded_vertical_speed_mps_.assign(traffic_.uavs.size(), std::nullopt);
  const size_t n = traffic_.uavs.size();
  navigating_.assign(n, 1);
  ever_advised_.assign(n, 0);
  last_cpa_s_.assign(n, 0.0);
  off_route_until_s_.assign(n, 0.0);
  flown_m_.assign(n, 0.0);
  progress_m_.assign(n, 0.0);
  UpdateRouteFigures();
  // A pair already in LoS at t = 0 counts as one event; no step has been flown yet.
  PlanPaths(0.0);
  AccountSeparation(/*count_inside_at_start=*/true);
}

bool Simulator::Done() const { return time_s_ >= options_.episode_length_s - kTimeEpsS; }

void Simulator::Apply(const Decision& decision) {
  if (decision.uavs.size() != traffic_.uavs.size()) {
    throw std::invalid_argument("Simulator::Apply: decision has " +
                                std::to_string(decision.uavs.size()) + " entries for " +
                                std::to_string(traffic_.uavs.size()) + " UAVs");
  }
  for (size_t i = 0; i < decision.uavs.size(); ++i) {
    const UavDecision& d = decision.uavs[i];
    // Non-cooperative traffic takes no advice, whatever the policy says.
    if (!traffic_.uavs[i].cooperative) continue;
    if (!d.advised) {
      // Unadvised and back on its route (core/resume.h's rule): navigating again, so that a
      // UAV told to keep its heading while on its route still turns at its next waypoint.
      if (!navigating_[i] && OnRoute(traffic_.uavs[i])) navigating_[i] = 1;
      continue;
    }
    // "Keep heading" to a UAV on its route changes nothing: it goes on navigating (so that
    // the unmitigated policy, which advises every UAV in conflict so, flies the routes).
    const bool keep_navigating =
        !d.resume && d.action == Action::kNone && navigating_[i] &&
        std::abs(AngleDiffDeg(d.target_track_deg, traffic_.uavs[i].track_deg)) < 1e-9;
    if (!keep_navigating) commanded_track_deg_[i] = WrapDeg360(d.target_track_deg);
    if (!d.resume && d.target_speed_mps) commanded_speed_mps_[i] = *d.target_speed_mps;
    if (!d.resume && d.target_vertical_speed_mps) {
      commanded_vertical_speed_mps_[i] = *d.target_vertical_speed_mps;
    }
    if (d.resume) {
      // Counted when it hands back a UAV that holds an advised track: the service's rule
      // (core/resume.h) cannot tell a UAV still turning onto its next leg at a waypoint from
      // one that was advised, and sends it a resume too, which changes nothing.
      if (!navigating_[i]) ++stats_.resumes;
      navigating_[i] = 1;
      continue;
    }
    if (!keep_navigating) navigating_[i] = 0;
    if (!ever_advised_[i]) {
      ever_advised_[i] = 1;
      last_cpa_s_[i] = time_s_;
      off_route_until_s_[i] = time_s_;
    }
    const int a = static_cast<int>(d.action);
    if (a >= 0 && a < kMaxActions) ++stats_.action_counts[static_cast<size_t>(a)];
    if (d.shield_changed) ++stats_.shield_overrides;
  }
  stats_.unresolvable_components += decision.unresolvable_components;
  ++stats_.decisions;
}

void Simulator::CommandTrack(int uav, double track_deg) {
  if (uav < 0 || uav >= traffic_.size()) {
    throw std::out_of_range("Simulator::CommandTrack: uav index " + std::to_string(uav) +
                            " outside [0, " + std::to_string(traffic_.size()) + ")");
  }
  commanded_track_deg_[uav] = WrapDeg360(track_deg);
  navigating_[uav] = 0;
}

void Simulator::NoteConflicts(const std::vector<Conflict>& conflicts) {
  for (const Conflict& c : conflicts) {
    const double t = time_s_ + std::max(0.0, c.geometry.t_cpa_s);
    for (const int i : {c.a, c.b}) {
      if (i >= 0 && i < traffic_.size()) last_cpa_s_[i] = std::max(last_cpa_s_[i], t);
    }
  }
}

void Simulator::SteerAlongRoutes() {
  for (size_t i = 0; i < traffic_.uavs.size(); ++i) {
    const UavState& u = traffic_.uavs[i];
    if (!navigating_[i] || u.route.empty()) continue;
    const double to = RouteTrack(u);
    if (std::abs(AngleDiffDeg(to, commanded_track_deg_[i])) > kRouteSteerDeadBandDeg) {
      commanded_track_deg_[i] = to;
    }
  }
}

void Simulator::UpdateRouteFigures() {
  stats_.advised_uavs = 0;
  stats_.back_on_route_uavs = 0;
  stats_.time_to_route_sum_s = 0.0;
  stats_.advised_flown_m = 0.0;
  stats_.advised_progress_m = 0.0;
  stats_.final_deviation_sum_deg = 0.0;
  stats_.final_deviation_samples = 0;
  for (size_t i = 0; i < traffic_.uavs.size(); ++i) {
    const UavState& u = traffic_.uavs[i];
    if (!u.cooperative) continue;
    stats_.final_deviation_sum_deg += std::abs(AngleDiffDeg(u.track_deg, u.intended_track_deg));
    ++stats_.final_deviation_samples;
    if (!ever_advised_[i]) continue;
    ++stats_.advised_uavs;
    stats_.advised_flown_m += flown_m_[i];
    stats_.advised_progress_m += progress_m_[i];
    if (OnRoute(u)) {
      ++stats_.back_on_route_uavs;
      stats_.time_to_route_sum_s += std::max(0.0, off_route_until_s_[i] - last_cpa_s_[i]);
    }
  }
}

void Simulator::Step(double dt_s) {
  if (!(dt_s > 0.0)) {
    throw std::invalid_argument("Simulator::Step: dt_s=" + std::to_string(dt_s) +
                                " must be positive");
  }
  SteerAlongRoutes();
  PlanPaths(dt_s);
  AccountSeparation(/*count_inside_at_start=*/false);
  for (size_t i = 0; i < traffic_.uavs.size(); ++i) {
    UavState& u = traffic_.uavs[i];
    const FlightPathEval& eval = paths_[i];
    const FlightPath& path = eval.path();
    const double remaining_before = RemainingRouteM(u);
    // In place rather than u = EndState(u, path): the route would be copied every step.
    const UavState moved = EndState(UavState{}, eval);
    u.east_m = moved.east_m;
    u.north_m = moved.north_m;
    u.alt_m = moved.alt_m;
    u.track_deg = moved.track_deg;
    u.speed_mps = moved.speed_mps;
    u.vertical_speed_mps = moved.vertical_speed_mps;
    // A turn that ends within the step lands on the commanded track exactly: track + rate *
    // turn_s may miss it by an ulp, which would leave a turn of 1e-14 deg for the next step.
    if (path.turn_s < dt_s) u.track_deg = commanded_track_deg_[i];
    if (path.accel_s > 0.0) {
      const double turn_s = std::min(path.turn_s, dt_s);
      flown_m_[i] += path.speed_mps * turn_s + 0.5 * (path.speed_mps + u.speed_mps) * path.accel_s +
                     u.speed_mps * std::max(0.0, dt_s - turn_s - path.accel_s);
    } else {
      flown_m_[i] += u.speed_mps * dt_s;
    }
    progress_m_[i] += remaining_before - RemainingRouteM(u);
    SequenceWaypoints(&u);
  }
  time_s_ += dt_s;
  for (size_t i = 0; i < traffic_.uavs.size(); ++i) {
    if (ever_advised_[i] && !OnRoute(traffic_.uavs[i])) off_route_until_s_[i] = time_s_;
  }
  UpdateRouteFigures();

  for (const UavState& u : traffic_.uavs) {
    if (!u.cooperative) continue;
    const double dev = std::abs(AngleDiffDeg(u.track_deg, u.intended_track_deg));
    stats_.deviation_sum_deg += dev;
    ++stats_.deviation_samples;
    stats_.max_abs_deviation_deg = std::max(stats_.max_abs_deviation_deg, dev);
  }
  if (stats_.deviation_samples > 0) {
    stats_.mean_abs_deviation_deg = stats_.deviation_sum_deg / stats_.deviation_samples;
  }
}

void Simulator::StepToNextDecision() {
  const double interval = options_.decision_interval_s;
  const double next = (std::floor(time_s_ / interval + kTimeEpsS) + 1.0) * interval;
  const double end = std::min(next, options_.episode_length_s);
  while (time_s_ < end - kTimeEpsS) {
    Step(std::min(options_.step_s, end - time_s_));
  }
}

void Simulator::PlanPaths(double dt_s) {
  paths_.resize(traffic_.uavs.size());
  const FlightLimits limits{options_.yaw_rate_deg_per_s, options_.acceleration_mps2,
                            options_.band_min_m, options_.band_max_m};
  for (size_t i = 0; i < traffic_.uavs.size(); ++i) {
    const FlightCommand command{commanded_track_deg_[i], commanded_speed_mps_[i],
                                commanded_vertical_speed_mps_[i]};
    paths_[i] = FlightPathEval(PlanFlight(traffic_.uavs[i], command, limits, dt_s));
  }
}

void Simulator::AccountSeparation(bool count_inside_at_start) {
  const SeparationParams& sep = options_.separation;
  const double dt = paths_.empty() ? 0.0 : paths_.front().path().duration_s;
  bool any_los = false;
  const auto account = [&](int a, int b) {
    const PairPassage p = PassPair(paths_[a], paths_[b], sep);
    stats_.min_separation_m = std::min(stats_.min_separation_m, p.min_distance_m);
    // Entries after t = 0 only: a pair inside at the start of a step was inside at the end of
    // the one before, and counted when it entered.
    stats_.los_events += p.los_entries + (count_inside_at_start && p.los ? 1 : 0);
    stats_.nmac_events += p.nmac_entries + (count_inside_at_start && p.nmac ? 1 : 0);
    any_los = any_los || p.los;
  };

  const int n = traffic_.size();
  if (n <= kExactMinSeparationMaxUavs) {
    // Every pair, but PassPair only where the step could bring it within R or below the
    // smallest separation seen so far: it closes by at most (v_a + v_b) dt.
    for (int a = 0; a < n; ++a) {
      const UavState& ua = traffic_.uavs[a];
      for (int b = a + 1; b < n; ++b) {
        if (!PairCounts(traffic_, a, b)) continue;
        const UavState& ub = traffic_.uavs[b];
        // A speed change flies between its start and end speeds.
        const double reach = (std::max(ua.speed_mps, paths_[a].path().end_speed_mps) +
                              std::max(ub.speed_mps, paths_[b].path().end_speed_mps)) *
                                 dt +
                             kBroadPhaseMarginM;
        const double d0 = std::hypot(ub.east_m - ua.east_m, ub.north_m - ua.north_m);
        if (d0 - reach >= std::max(sep.radius_m, stats_.min_separation_m)) continue;
        account(a, b);
      }
    }
  } else {
    // City scale: the detection grid, with R and the half-height grown by what two UAVs can
    // close in one step, gives every pair that can be inside the LoS volume during it.
    double max_speed = 0.0, max_vertical_speed = 0.0;
    for (size_t i = 0; i < traffic_.uavs.size(); ++i) {
      const UavState& u = traffic_.uavs[i];
      const FlightPath& path = paths_[i].path();
      max_speed = std::max({max_speed, u.speed_mps, path.end_speed_mps});
      max_vertical_speed = std::max({max_vertical_speed, std::abs(u.vertical_speed_mps),
                                     std::abs(path.vertical_speed_mps)});
    }
    SeparationParams reach = sep;
    reach.radius_m += 2.0 * max_speed * dt + kBroadPhaseMarginM;
    reach.half_height_m += 2.0 * max_vertical_speed * dt + kBroadPhaseMarginM;
    for (const Conflict& c : DetectLos(traffic_, reach)) {
      if (PairCounts(traffic_, c.a, c.b)) account(c.a, c.b);
    }
  }
  if (any_los && !count_inside_at_start) ++stats_.los_steps;
}

}  // namespace uavcr
