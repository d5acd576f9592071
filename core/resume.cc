#include "core/resume.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

#include "core/angles.h"
#include "core/flight_path.h"
#include "core/route_path.h"

namespace uavcr {
namespace {

bool ConflictsBehind(const ConflictGraph& graph, int i) {
  if (i >= graph.num_nodes()) return true;
  for (const int e : graph.EdgesOf(i)) {
    if (graph.edges()[e].geometry.t_cpa_s > 0.0) return false;
  }
  return true;
}

// What `uav` is about to fly under `d`: its target track, speed and vertical speed when
// advised (speed and vertical speed where the action sets them), else its current ones.
FlightCommand BeliefCommand(const UavState& uav, const UavDecision& d) {
  if (!d.advised || !uav.cooperative) return {uav.track_deg, uav.speed_mps, std::nullopt};
  return {d.target_track_deg, d.target_speed_mps.value_or(uav.speed_mps),
          d.target_vertical_speed_mps};
}

// The UAVs of `traffic` ordered by east coordinate, so that the candidates a way back can
// meet are a window of it: O(N log N) once per decision instead of every pair.
class EastIndex {
 public:
  // max_speed_mps covers the speeds the UAVs fly now and those `decision` sends them to.
  EastIndex(const Traffic& traffic, const Decision& decision) : traffic_(traffic) {
    order_.resize(traffic.uavs.size());
    for (int i = 0; i < traffic.size(); ++i) {
      order_[i] = i;
      max_speed_mps_ = std::max(max_speed_mps_, traffic.uavs[i].speed_mps);
      const std::optional<double>& target = decision.uavs[i].target_speed_mps;
      if (target && std::isfinite(*target)) max_speed_mps_ = std::max(max_speed_mps_, *target);
    }
    std::sort(order_.begin(), order_.end(), [&](int a, int b) {
      const double ea = traffic.uavs[a].east_m, eb = traffic.uavs[b].east_m;
      return ea != eb ? ea < eb : a < b;
    });
  }
  double max_speed_mps() const { return max_speed_mps_; }
  // Calls f(j) for every UAV whose east coordinate lies within [east - reach, east + reach].
  template <typename F>
  void ForEachWithin(double east_m, double reach_m, F&& f) const {
    auto it = std::lower_bound(order_.begin(), order_.end(), east_m - reach_m,
                               [&](int j, double e) { return traffic_.uavs[j].east_m < e; });
    for (; it != order_.end() && traffic_.uavs[*it].east_m <= east_m + reach_m; ++it) f(*it);
  }

 private:
  const Traffic& traffic_;
  std::vector<int> order_;
  double max_speed_mps_ = 0.0;
};

// Whether the way back is free (see the header); the smallest predicted distance in *min_m.
// The answer does not depend on the order in which the others are looked at.
bool WayBackFree(const ConflictGraph& graph, const Traffic& traffic, const EastIndex& index,
                 const Decision& decision, int i, double track_deg, const ResumeOptions& o,
                 double* min_m) {
  const SeparationParams& sep = graph.separation();
  const UavState& ui = traffic.uavs[i];
  const double horizon_s = std::max(o.horizon_s, sep.lookahead_s);
  const FlightPath pi = PlanFlight(ui, track_deg, o.yaw_rate_deg_per_s, horizon_s);
  // Back on its route it turns at its next waypoints, and so do the others on theirs: the
  // flights above hold their tracks after the commanded turn, so the turns are checked along
  // the predicted route paths as well (core/route_path.h; the return turn itself, under 2 s,
  // is left to the flight above).
  const PredictedPath route_i = PredictPath(ui, track_deg, ui.speed_mps, horizon_s);
  const double wanted_m = sep.radius_m + o.clearance_m;
  *min_m = std::numeric_limits<double>::infinity();
  bool free = true;
  // Nobody further east or west than this can come within wanted_m over the horizon.
  const double reach_m = (ui.speed_mps + index.max_speed_mps()) * horizon_s + wanted_m + 1.0;
  index.ForEachWithin(ui.east_m, reach_m, [&](int j) {
    if (!free || j == i) return;
    const UavState& uj = traffic.uavs[j];
    // Neither can close faster than the sum of the speeds.
    const double d0 = std::hypot(uj.east_m - ui.east_m, uj.north_m - ui.north_m);
    const FlightCommand cj = BeliefCommand(uj, decision.uavs[j]);
    if (d0 - (ui.speed_mps + std::max(uj.speed_mps, cj.speed_mps)) * horizon_s > wanted_m + 1.0) {
      return;
    }
    const FlightPath pj =
        PlanFlight(uj, cj, FlightLimits{.yaw_rate_deg_per_s = o.yaw_rate_deg_per_s}, horizon_s);
    const PairPassage p = PassPair(pi, pj, sep);
    *min_m = std::min(*min_m, p.min_distance_m);
    if (p.los_entries > 0 || p.nmac) {
      free = false;
      return;
    }
    // Closer than now counts only beyond the arc tolerance of PassPair.
    const double floor_m = std::min(wanted_m, d0 - kArcDistanceTolM);
    if (std::isfinite(p.min_distance_m) && p.min_distance_m < floor_m) {
      free = false;
      return;
    }
    const PredictedPath route_j = PredictPath(uj, cj.track_deg, cj.speed_mps, horizon_s);
    if (route_i.straight() && route_j.straight()) return;
    SeparationParams within = sep;
    within.radius_m = floor_m;
    within.lookahead_s = horizon_s;
    const PairGeometry g = ComputePairOnPaths(route_i, route_j, within);
    if (g.conflict && g.t_in_s > 0.0) {
      *min_m = std::min(*min_m, g.d_cpa_m);
      free = false;
    }
  });
  return free;
}

}  // namespace

Decision ApplyResumption(const ConflictGraph& graph, const Traffic& traffic, Decision decision,
                         const ResumeOptions& options) {
  if (decision.uavs.size() != traffic.uavs.size()) {
    throw std::logic_error("ApplyResumption: decision has " + std::to_string(decision.uavs.size()) +
                           " entries for " + std::to_string(traffic.uavs.size()) + " UAVs");
  }
  std::optional<EastIndex> index;  // built at the first candidate: most decisions have none
  for (int i = 0; i < traffic.size(); ++i) {
    const UavState& u = traffic.uavs[i];
    if (!u.cooperative || OnRoute(u, options.tolerance_deg) || !ConflictsBehind(graph, i)) {
      continue;
    }
    const double track = RouteTrack(u);
    double min_m = 0.0;
    if (!index) index.emplace(traffic, decision);
    if (!WayBackFree(graph, traffic, *index, decision, i, track, options, &min_m)) continue;
    UavDecision d;
    d.scores.Reset(decision.uavs[i].scores.size());
    d.advised = true;
    d.resume = true;
    d.action = Action::kNone;
    d.target_track_deg = track;
    d.predicted_min_separation_m = min_m;
    decision.uavs[i] = d;
  }
  return decision;
}

int CountResumes(const Decision& decision) {
  int n = 0;
  for (const UavDecision& d : decision.uavs) n += d.resume ? 1 : 0;
  return n;
}

ResumePolicy::ResumePolicy(std::shared_ptr<const Policy> inner, ResumeOptions options)
    : inner_(std::move(inner)), options_(options) {
  if (!inner_) throw std::invalid_argument("ResumePolicy: null inner policy");
  if (!(options_.horizon_s > 0.0) || !(options_.yaw_rate_deg_per_s > 0.0) ||
      !(options_.clearance_m >= 0.0) || !(options_.tolerance_deg >= 0.0)) {
    throw std::invalid_argument(
        "ResumePolicy: horizon and yaw rate must be positive, clearance and tolerance "
        "non-negative");
  }
}

std::string ResumePolicy::Name() const { return inner_->Name() + std::string(kResumeSuffix); }

Decision ResumePolicy::Decide(const ConflictGraph& graph, const Traffic& traffic) const {
  return ApplyResumption(graph, traffic, inner_->Decide(graph, traffic), options_);
}

}  // namespace uavcr
