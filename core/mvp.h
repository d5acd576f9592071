// Baseline policies: `none` (unmitigated) and a geometric resolver in the spirit of BlueSky's
// Modified Voltage Potential (bluesky/traffic/asas/mvp.py), heading only. Both act with any
// action set (core/action_set.h; the paper's by default): mvp picks, among the set's actions,
// the one whose result is nearest the resolver's: by track (scores = -degrees) in sets that
// keep the speed, by velocity (scores = -m/s to the MVP velocity, whose speed is not kept) in
// sets that change it. Vertical actions never move the horizontal velocity, so they score as
// the turn they carry and lose the tie to it: MVP stays horizontal.
//   none           : every UAV holds its track; UAVs in conflict are advised NONE (so the
//                    action frequencies count them).
//   mvp            : the three actions; picks the one whose track is closest to the MVP
//                    track (scores = -|angle to the MVP track| in degrees; ties: NONE, LEFT).
//   mvp_continuous : flies the MVP track itself, the change clamped to +-90 deg per decision;
//                    `action` and `scores` are those mvp would give (for the statistics).
// MVP per conflict of the ownship (bluesky/traffic/asas/mvp.py): the velocity change that
// moves the predicted CPA to the edge of the zone enlarged by zone_factor within |t_cpa|,
// with BlueSky's head-on exception (CPA under 10 m: push perpendicular to the line of sight)
// and its tangent correction for an intruder outside the zone; pushes summed over the
// conflicts; the new track is the direction of the new velocity (speed kept). For a pair
// whose conflict is predicted along route paths (a UAV on its route turns at a waypoint
// within the look-ahead, core/route_path.h), the CPA pushed is that of the paths: the
// intruder's predicted position relative to the ownship's at the graph's t_cpa.
// The protected zone is the one of the conflict graph's standard (graph.separation()), so one
// resolver serves every standard. Non-cooperative UAVs are never advised. Thread-safe (const,
// no shared state).
#ifndef UAVCR_CORE_MVP_H_
#define UAVCR_CORE_MVP_H_

#include <array>
#include <string>

#include "core/policy.h"

namespace uavcr {

inline constexpr char kNonePolicyName[] = "none";
inline constexpr char kMvpPolicyName[] = "mvp";
inline constexpr char kMvpContinuousPolicyName[] = "mvp_continuous";

class NonePolicy final : public Policy {
 public:
  explicit NonePolicy(ActionSet actions = ActionSet::Paper());
  std::string Name() const override { return kNonePolicyName; }
  bool continuous() const override { return false; }
  const ActionSet& actions() const override { return actions_; }
  Decision Decide(const ConflictGraph& graph, const Traffic& traffic) const override;

 private:
  ActionSet actions_;
};

struct MvpOptions {
  bool continuous = false;
  double zone_factor = 1.05;  // protected zone enlarged as in BlueSky
  ActionSet actions = ActionSet::Paper();
};

// The discrete action of mvp's scores: the highest, ties going to NONE first, then the lowest
// index (LEFT). (A client reads the action of an mvp_continuous advisory back from its scores
// with it.)
Action MvpActionOfScores(const float* scores, int n);
Action MvpActionOfScores(const ActionScores& scores);

class MvpPolicy final : public Policy {
 public:
  // Throws std::invalid_argument for a zone_factor that is not positive.
  explicit MvpPolicy(MvpOptions options = {});
  std::string Name() const override;
  bool continuous() const override { return options_.continuous; }
  const ActionSet& actions() const override { return options_.actions; }
  Decision Decide(const ConflictGraph& graph, const Traffic& traffic) const override;
  // Each advised UAV's resolution sums its own conflicts, which lie in its component.
  bool DecidesByComponent() const override { return true; }
  void DecideComponent(const ConflictGraph& graph, const Traffic& traffic,
                       const std::vector<int>& component, Decision* d) const override;

  // The MVP resolution track of UAV `i` (local grid), summed over its conflicts.
  double ResolutionTrackDeg(const ConflictGraph& graph, const Traffic& traffic, int i) const;
  // The velocity behind it (east, north m/s): the ownship's plus the summed pushes.
  Eigen::Vector2d ResolutionVelocity(const ConflictGraph& graph, const Traffic& traffic,
                                     int i) const;

 private:
  // Advised UAV i's scores, action and targets.
  void DecideUav(const ConflictGraph& graph, const Traffic& traffic, int i, UavDecision* out) const;

  MvpOptions options_;
};

}  // namespace uavcr

#endif  // UAVCR_CORE_MVP_H_
