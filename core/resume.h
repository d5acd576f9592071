// Resumption (issue 12): after a conflict, hand the UAV back to its route. A stage composed
// after a policy (and after its verifying shield, core/shield.h), so that every policy, in
// the service, `uavcr-train eval` and `uavcr-sim fly`, resumes the same way.
//
// Who resumes. A cooperative UAV
//   - that was advised before: its track differs from its route track (core/route.h
//     RouteTrack: toward the next waypoint, or the intended track without a route) by more
//     than kRouteTrackToleranceDeg. This needs no memory between decisions, and a UAV back
//     on its route is unadvised again;
//   - whose conflicts are all behind it: every edge of the conflict graph it is part of has
//     its CPA at or before now (t_cpa_s <= 0: the pair diverges; a pair still in LoS but
//     diverging does not hold a resume back);
//   - whose way back is predicted free: flying RouteTrack (a turn at the yaw-rate limit,
//     then straight, core/flight_path.h, the motion the shield predicts and the simulator
//     flies) over the horizon (ResumeOptions::horizon_s, at least the graph's look-ahead),
//     against every other UAV flying what it is about to be sent
//     (its advised target track, speed and vertical speed, a resume decided earlier in this
//     call, else its current track), no pair is predicted to enter the LoS volume or the NMAC
//     volume (PassPair), and none comes closer than radius + clearance_m unless it is closer now,
//     in which case it must not come closer than now. The same bound holds along the route
//     paths (core/route_path.h): back on its route the UAV turns at its next waypoints within
//     the horizon, and so does every other UAV that is, or is about to be, on its route; the
//     flights above hold their tracks after the commanded turn.
// Such a UAV gets UavDecision::resume (advised, action kNone, target RouteTrack, its
// predicted minimum separation). Anyone else keeps the inner decision: a UAV off its route
// whose way back is not free keeps its current track (or its advisory) until a later
// decision finds it free. UAVs are looked at in index order.
//
// Pure functions of their arguments; thread-safe as the inner policy is.
#ifndef UAVCR_CORE_RESUME_H_
#define UAVCR_CORE_RESUME_H_

#include <memory>
#include <string>
#include <string_view>

#include "core/conflict_graph.h"
#include "core/params.h"
#include "core/policy.h"
#include "core/route.h"
#include "core/traffic.h"

namespace uavcr {

struct ResumeOptions {
  // Prediction horizon of the way back; the graph's look-ahead when that is longer, so that
  // a resume never walks into a conflict the next decision's graph would see. Ours, chosen
  // on the validation domain (1,000 Algorithm 1 episodes, 4 UAVs, look-ahead 20 s, README
  // "Routes and resumption"): with 45-degree turns a UAV has further to come back, and at
  // 25 s resumption cost dgn v7 4 solved episodes, at 30 s none but one for mvp_continuous,
  // at 40 s no policy of either bundled action set any, with more UAVs back on their route
  // (0.894 against 0.872 for dgn v7); 50 and 60 s gave the same solved counts.
  double horizon_s = 40.0;
  // Ours: the shield's comfort margin, so that a resume never sets up a pass that a
  // detector with a slightly larger radius would call a conflict.
  double clearance_m = 30.0;
  double tolerance_deg = kRouteTrackToleranceDeg;
  double yaw_rate_deg_per_s = kMaxYawRateDegPerS;
};

// `decision` (one entry per UAV of `traffic`, else std::logic_error) with resumes added as
// above. The separation standard is the graph's.
Decision ApplyResumption(const ConflictGraph& graph, const Traffic& traffic, Decision decision,
                         const ResumeOptions& options = {});

// Number of resume decisions in `decision`.
int CountResumes(const Decision& decision);

// A policy followed by resumption.
class ResumePolicy final : public Policy {
 public:
  // Throws std::invalid_argument for a null inner policy or non-positive horizon or yaw
  // rate, a negative clearance or tolerance.
  ResumePolicy(std::shared_ptr<const Policy> inner, ResumeOptions options = {});

  // The inner policy's name + "+resume", e.g. "dgn+shield+resume".
  std::string Name() const override;
  bool continuous() const override { return inner_->continuous(); }
  const ActionSet& actions() const override { return inner_->actions(); }
  Decision Decide(const ConflictGraph& graph, const Traffic& traffic) const override;

  const Policy& inner() const { return *inner_; }
  const ResumeOptions& options() const { return options_; }

 private:
  std::shared_ptr<const Policy> inner_;
  ResumeOptions options_;
};

inline constexpr std::string_view kResumeSuffix = "+resume";

}  // namespace uavcr

#endif  // UAVCR_CORE_RESUME_H_
