#include "core/mvp.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/angles.h"

namespace uavcr {
namespace {

// BlueSky's head-on exception: below this CPA distance the push direction is taken
// perpendicular to the line of sight instead of from the (ill-defined) CPA offset.
constexpr double kHeadOnCpaM = 10.0;
// Floor of |t_cpa| in the push: a pair at its CPA right now would divide by zero.
constexpr double kMinTcpaS = 1e-3;
// Continuous mode: at most this change of track per decision.
constexpr double kMaxContinuousChangeDeg = 90.0;

constexpr Action kActions[kNumActions] = {Action::kLeft, Action::kNone, Action::kRight};

}  // namespace

Action MvpActionOfScores(const std::array<float, kNumActions>& scores) {
  Action best = Action::kNone;
  for (Action a : {Action::kLeft, Action::kRight}) {
    if (scores[static_cast<int>(a)] > scores[static_cast<int>(best)]) best = a;
  }
  return best;
}

Decision NonePolicy::Decide(const ConflictGraph& graph, const Traffic& traffic) const {
  Decision decision = HoldAll(traffic);
  const std::vector<bool> advised = AdvisedMask(graph, traffic);
  for (size_t i = 0; i < advised.size(); ++i) decision.uavs[i].advised = advised[i];
  return decision;
}

MvpPolicy::MvpPolicy(MvpOptions options) : options_(options) {
  if (!(options_.zone_factor > 0.0)) {
    throw std::invalid_argument("MvpOptions: zone_factor must be positive");
  }
}

std::string MvpPolicy::Name() const {
  return options_.continuous ? kMvpContinuousPolicyName : kMvpPolicyName;
}

double MvpPolicy::ResolutionTrackDeg(const ConflictGraph& graph, const Traffic& traffic,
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
  const Eigen::Vector2d v_new = v_own + dv;
  // Heading only: the speed is kept, only the direction of the new velocity is used.
  if (v_new.squaredNorm() < 1e-12) return own.track_deg;
  return TrackFromVelocity(v_new);
}

Decision MvpPolicy::Decide(const ConflictGraph& graph, const Traffic& traffic) const {
  Decision decision = HoldAll(traffic);
  const std::vector<bool> advised = AdvisedMask(graph, traffic);
  for (int i = 0; i < traffic.size(); ++i) {
    if (!advised[i]) continue;
    UavDecision& d = decision.uavs[i];
    const double track = traffic.uavs[i].track_deg;
    const double mvp_track = ResolutionTrackDeg(graph, traffic, i);
    for (Action a : kActions) {
      const double score = -std::abs(AngleDiffDeg(mvp_track, track + ActionDeltaDeg(a)));
      d.scores[static_cast<int>(a)] = static_cast<float>(score);
    }
    const Action best = MvpActionOfScores(d.scores);
    d.advised = true;
    d.action = best;
    if (options_.continuous) {
      const double change = std::clamp(AngleDiffDeg(mvp_track, track), -kMaxContinuousChangeDeg,
                                       kMaxContinuousChangeDeg);
      d.target_track_deg = WrapDeg360(track + change);
    } else {
      d.target_track_deg = ActionTrackDeg(track, best);
    }
  }
  return decision;
}

}  // namespace uavcr
