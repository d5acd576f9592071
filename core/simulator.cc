#include "core/simulator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/angles.h"
#include "core/detection.h"

namespace uavcr {
namespace {

// Times within this of a boundary count as on it (sums of non-dyadic steps drift).
constexpr double kTimeEpsS = 1e-9;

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
  // A pair already in LoS at t = 0 counts as one event; no step has ended yet.
  UpdateSeparationStats();
  stats_.los_steps = 0;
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
  }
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
  const double yaw_rate = options_.yaw_rate_deg_per_s;
  for (size_t i = 0; i < traffic_.uavs.size(); ++i) {
    UavState& u = traffic_.uavs[i];
    double straight_s = dt_s;
    const double delta_deg = AngleDiffDeg(commanded_track_deg_[i], u.track_deg);
    if (delta_deg != 0.0) {
      // Turn at the yaw-rate limit along a circular arc, then fly straight for the rest of
      // the step. With track psi clockwise from north and psi' = w:
      //   east' = v sin(psi), north' = v cos(psi)
      //   => d_east = v/w (cos psi0 - cos psi1), d_north = v/w (sin psi1 - sin psi0).
      const double turn_time_s = std::abs(delta_deg) / yaw_rate;
      const double t = std::min(turn_time_s, dt_s);
      const double rate_deg = delta_deg > 0.0 ? yaw_rate : -yaw_rate;
      const double w = rate_deg * kDegToRad;
      const double psi0 = u.track_deg * kDegToRad;
      const double psi1 = psi0 + w * t;
      u.east_m += u.speed_mps / w * (std::cos(psi0) - std::cos(psi1));
      u.north_m += u.speed_mps / w * (std::sin(psi1) - std::sin(psi0));
      u.track_deg =
          t >= turn_time_s ? commanded_track_deg_[i] : WrapDeg360(u.track_deg + rate_deg * t);
      straight_s = dt_s - t;
    }
    if (straight_s > 0.0) {
      const Eigen::Vector2d v = VelocityFromTrack(u.track_deg, u.speed_mps);
      u.east_m += v.x() * straight_s;
      u.north_m += v.y() * straight_s;
    }
    u.alt_m += u.vertical_speed_mps * dt_s;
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
  UpdateSeparationStats();
}

void Simulator::StepToNextDecision() {
  const double interval = options_.decision_interval_s;
  const double next = (std::floor(time_s_ / interval + kTimeEpsS) + 1.0) * interval;
  const double end = std::min(next, options_.episode_length_s);
  while (time_s_ < end - kTimeEpsS) {
    Step(std::min(options_.step_s, end - time_s_));
  }
}

void Simulator::UpdateSeparationStats() {
  // Broad phase: only pairs within R are looked at, so city-scale traffic stays cheap.
  const std::vector<Conflict> los = DetectLos(traffic_, options_.separation);
  std::set<std::pair<int, int>> now_los;
  std::set<std::pair<int, int>> now_nmac;
  for (const Conflict& c : los) {
    if (!PairCounts(traffic_, c.a, c.b)) continue;
    const std::pair<int, int> key{c.a, c.b};
    now_los.insert(key);
    if (!in_los_.contains(key)) ++stats_.los_events;
    if (c.geometry.nmac) {
      now_nmac.insert(key);
      if (!in_nmac_.contains(key)) ++stats_.nmac_events;
    }
    stats_.min_separation_m = std::min(stats_.min_separation_m, c.geometry.distance_m);
  }
  if (!now_los.empty()) ++stats_.los_steps;
  in_los_ = std::move(now_los);
  in_nmac_ = std::move(now_nmac);

  // Small traffic: the minimum separation beyond R as well (all pairs is cheap here).
  const int n = traffic_.size();
  if (n > kExactMinSeparationMaxUavs) return;
  const double half_height = options_.separation.half_height_m;
  for (int a = 0; a < n; ++a) {
    const UavState& ua = traffic_.uavs[a];
    for (int b = a + 1; b < n; ++b) {
      const UavState& ub = traffic_.uavs[b];
      if (!PairCounts(traffic_, a, b) || std::abs(ua.alt_m - ub.alt_m) >= half_height) continue;
      const double d = std::hypot(ua.east_m - ub.east_m, ua.north_m - ub.north_m);
      stats_.min_separation_m = std::min(stats_.min_separation_m, d);
    }
  }
}

}  // namespace uavcr
