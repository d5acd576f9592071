#include "core/mvp.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/angles.h"
#include "core/route_path.h"

namespace uavcr {
namespace {

// BlueSky's head-on exception: below this CPA distance the push direction is taken
// perpendicular to the line of sight instead of from the (ill-defined) CPA offset.
constexpr double kHeadOnCpaM = 10.0;
// Floor of |t_cpa| in the push: a pair at its CPA right now would divide by zero.
constexpr double kMinTcpaS = 1e-3;
// Continuous mode: at most this change of track per decision.
constexpr double kMaxContinuousChangeDeg = 90.0;

}  // namespace

Action MvpActionOfScores(const float* scores, int n) {
  int best = ActionIndex(Action::kNone);
  for (int a = 0; a < n; ++a) {
    if (a != best && scores[a] > scores[best]) best = a;
  }
  return static_cast<Action>(best);
}

Action MvpActionOfScores(const ActionScores& scores) {
  return MvpActionOfScores(scores.begin(), scores.size());
}

NonePolicy::NonePolicy(ActionSet actions) : actions_(std::move(actions)) {}

Decision NonePolicy::Decide(const ConflictGraph& graph, const Traffic& traffic) const {
  Decision decision = HoldAll(traffic, actions_.size());
  const std::vector<bool> advised = AdvisedMask(graph, traffic);
  for (size_t i = 0; i < advised.size(); ++i) decision.uavs[i].advised = advised[i];
  return decision;
}

MvpPolicy::MvpPolicy(MvpOptions options) : options_(std::move(options)) {
  if (!(options_.zone_factor > 0.0)) {
    throw std::invalid_argument("MvpOptions: zone_factor must be positive");
  }
}

std::string MvpPolicy::Name() const {
  return options_.continuous ? kMvpContinuousPolicyName : kMvpPolicyName;
}

double MvpPolicy::ResolutionTrackDeg(const ConflictGraph& graph, const Traffic& traffic,
                                     int i) const {
  const Eigen::Vector2d v_new = ResolutionVelocity(graph, traffic, i);
  // Heading only: the speed is kept, only the direction of the new velocity is used.
  if (v_new.squaredNorm() < 1e-12) return traffic.uavs[i].track_deg;
  return TrackFromVelocity(v_new);
}

Eigen::Vector2d MvpPolicy::ResolutionVelocity(const ConflictGraph& graph, const Traffic& traffic,
                                              int i) const {
  const UavState& own = traffic.uavs[i];
  const Eigen::Vector2d v_own = own.velocity();
  const double pz = options_.zone_factor * graph.separation().radius_m;
  Eigen::Vector2d dv = Eigen::Vector2d::Zero();
  // bluesky/traffic/asas/mvp.py, MVP(): per conflict, move the predicted CPA to the edge of
  // the enlarged zone within t_cpa; the ownship takes the whole push (each UAV of a
  // cooperative pair does the same, as in BlueSky).
  for (int e : graph.EdgesOf(i)) {
    const Conflict& c = graph.edges()[e];
    const UavState& other = traffic.uavs[c.a == i ? c.b : c.a];
    const Eigen::Vector2d d_rel = other.position() - own.position();
    const Eigen::Vector2d v_rel = other.velocity() - v_own;
    const double dist = d_rel.norm();
    const double t_cpa = c.geometry.t_cpa_s;
    Eigen::Vector2d d_cpa = d_rel + v_rel * t_cpa;  // intruder relative to ownship at CPA
    if (t_cpa > 0.0 && (!own.route.empty() || !other.route.empty())) {
      // A UAV on its route turns at its waypoints, and the graph's CPA is along the route
      // paths (core/route_path.h): the intruder where those put it then, not where the
      // straight motion would.
      const double horizon_s = graph.separation().lookahead_s;
      const PredictedPath own_path = PredictPath(own, horizon_s);
      const PredictedPath other_path = PredictPath(other, horizon_s);
      if (!own_path.straight() || !other_path.straight()) {
        d_cpa = PositionOnPath(other_path, t_cpa) - PositionOnPath(own_path, t_cpa);
      }
    }
    double d_cpa_abs = d_cpa.norm();
    const double intrusion = pz - d_cpa_abs;
    if (d_cpa_abs <= kHeadOnCpaM) {
      // Line of sight turned clockwise: the ownship is pushed to its left of the intruder.
      const Eigen::Vector2d los =
          dist > 0.0 ? Eigen::Vector2d(d_rel / dist) : VelocityFromTrack(own.track_deg, 1.0);
      d_cpa_abs = kHeadOnCpaM;
      d_cpa = Eigen::Vector2d(los.y(), -los.x()) * kHeadOnCpaM;
    }
    double push = intrusion;
    if (pz < dist && d_cpa_abs < dist) {
      // Outside the zone: aim past its tangent so the new path does not graze it.
      const double erratum = std::cos(std::asin(pz / dist) - std::asin(d_cpa_abs / dist));
      push = pz / erratum - d_cpa_abs;
    }
    const double t = std::max(std::abs(t_cpa), kMinTcpaS);
    dv -= push * d_cpa / (t * d_cpa_abs);
  }
  return v_own + dv;
}

// Each advised UAV's resolution sums its own conflicts alone: Decide and DecideComponent
// share this, so they agree by construction.
void MvpPolicy::DecideUav(const ConflictGraph& graph, const Traffic& traffic, int i,
                          UavDecision* out) const {
  const ActionSet& actions = options_.actions;
  UavDecision& d = *out;
  const UavState& own = traffic.uavs[i];
  const double track = own.track_deg;
  const Eigen::Vector2d mvp_velocity = ResolutionVelocity(graph, traffic, i);
  const double mvp_track =
      mvp_velocity.squaredNorm() < 1e-12 ? track : TrackFromVelocity(mvp_velocity);
  for (int a = 0; a < actions.size(); ++a) {
    double score = 0.0;
    if (actions.changes_speed()) {
      // The action whose velocity lands nearest the resolver's (speed included).
      const Eigen::Vector2d v =
          VelocityFromTrack(track + actions[a].track_change_deg,
                            AdvisedSpeedMps(own.speed_mps, actions[a].speed_change_mps));
      score = -(v - mvp_velocity).norm();
    } else {
      score = -std::abs(AngleDiffDeg(mvp_track, track + actions[a].track_change_deg));
    }
    d.scores[a] = static_cast<float>(score);
  }
  const Action best = MvpActionOfScores(d.scores);
  d.advised = true;
  SetAction(actions, own, ActionIndex(best), &d);
  if (options_.continuous) {
    const double change = std::clamp(AngleDiffDeg(mvp_track, track), -kMaxContinuousChangeDeg,
                                     kMaxContinuousChangeDeg);
    d.target_track_deg = WrapDeg360(track + change);
    d.target_speed_mps.reset();
  }
}

Decision MvpPolicy::Decide(const ConflictGraph& graph, const Traffic& traffic) const {
  Decision decision = HoldAll(traffic, options_.actions.size());
  const std::vector<bool> advised = AdvisedMask(graph, traffic);
  for (int i = 0; i < traffic.size(); ++i) {
    if (advised[i]) DecideUav(graph, traffic, i, &decision.uavs[i]);
  }
  return decision;
}

void MvpPolicy::DecideComponent(const ConflictGraph& graph, const Traffic& traffic,
                                const std::vector<int>& component, Decision* decision) const {
  for (int i : component) {
    // AdvisedMask's rule, for this component's UAVs.
    if (traffic.uavs[i].cooperative && graph.Degree(i) > 0) {
      DecideUav(graph, traffic, i, &decision->uavs[i]);
    }
  }
}

}  // namespace uavcr
