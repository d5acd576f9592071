#include "core/simulator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/angles.h"
#include "core/detection.h"
#include "core/flight_path.h"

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
  for (UavState& u : traffic_.uavs) {
    u.track_deg = WrapDeg360(u.track_deg);
    commanded_track_deg_.push_back(u.track_deg);
  }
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
    if (!d.advised || !traffic_.uavs[i].cooperative) continue;
    commanded_track_deg_[i] = WrapDeg360(d.target_track_deg);
    ++stats_.action_counts[static_cast<int>(d.action)];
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
}

void Simulator::Step(double dt_s) {
  if (!(dt_s > 0.0)) {
    throw std::invalid_argument("Simulator::Step: dt_s=" + std::to_string(dt_s) +
                                " must be positive");
  }
  PlanPaths(dt_s);
  AccountSeparation(/*count_inside_at_start=*/false);
  for (size_t i = 0; i < traffic_.uavs.size(); ++i) {
    UavState& u = traffic_.uavs[i];
    const FlightPath& path = paths_[i];
    u = EndState(u, path);
    // A turn that ends within the step lands on the commanded track exactly: track + rate *
    // turn_s may miss it by an ulp, which would leave a turn of 1e-14 deg for the next step.
    if (path.turn_s < dt_s) u.track_deg = commanded_track_deg_[i];
  }
  time_s_ += dt_s;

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
  for (size_t i = 0; i < traffic_.uavs.size(); ++i) {
    paths_[i] =
        PlanFlight(traffic_.uavs[i], commanded_track_deg_[i], options_.yaw_rate_deg_per_s, dt_s);
  }
}

void Simulator::AccountSeparation(bool count_inside_at_start) {
  const SeparationParams& sep = options_.separation;
  const double dt = paths_.empty() ? 0.0 : paths_.front().duration_s;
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
        const double reach = (ua.speed_mps + ub.speed_mps) * dt + kBroadPhaseMarginM;
        const double d0 = std::hypot(ub.east_m - ua.east_m, ub.north_m - ua.north_m);
        if (d0 - reach >= std::max(sep.radius_m, stats_.min_separation_m)) continue;
        account(a, b);
      }
    }
  } else {
    // City scale: the detection grid, with R and the half-height grown by what two UAVs can
    // close in one step, gives every pair that can be inside the LoS volume during it.
    double max_speed = 0.0, max_vertical_speed = 0.0;
    for (const UavState& u : traffic_.uavs) {
      max_speed = std::max(max_speed, u.speed_mps);
      max_vertical_speed = std::max(max_vertical_speed, std::abs(u.vertical_speed_mps));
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
