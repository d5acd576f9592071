// The Policy interface (ARCHITECTURE.md): one decision for every UAV of a snapshot, from the
// conflict graph. Implementations: none, mvp, mvp_continuous (core/mvp.h) and the DGN
// (core/dgn_eigen.h), built by name through core/policy_registry.h. The service, the
// trainer's evaluation and the simulated-traffic client all call the same implementations.
#ifndef UAVCR_CORE_POLICY_H_
#define UAVCR_CORE_POLICY_H_

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/conflict_graph.h"
#include "core/traffic.h"

namespace uavcr {

// Paper §4.3.2. The numeric values index Q-value vectors and model outputs: keep them.
enum class Action : int { kLeft = 0, kNone = 1, kRight = 2 };
inline constexpr int kNumActions = 3;

// -15, 0, +15 (left = counter-clockwise = decreasing track).
double ActionDeltaDeg(Action action);
// The track a discrete action flies from `track_deg`: WrapDeg360(track + ActionDeltaDeg).
double ActionTrackDeg(double track_deg, Action action);
std::string_view ActionName(Action action);  // "LEFT", "NONE", "RIGHT"

struct UavDecision {
  // True for a cooperative UAV with at least one conflict: it gets an advisory.
  bool advised = false;
  Action action = Action::kNone;
  // Track to fly (local grid); ActionTrackDeg(track, action) for discrete policies, any
  // value for continuous ones. Equals the current track when not advised.
  double target_track_deg = 0.0;
  // Scores behind the choice, indexed by Action (Q values for the DGN, minus the distance
  // to the resolver's heading for mvp). Zeros when not advised.
  std::array<float, kNumActions> scores{};
  // Set by the verifying shield (core/shield.h) for advised UAVs, untouched otherwise:
  // whether it sent something other than the inner policy's proposal, and the predicted
  // minimum horizontal distance to any vertically overlapping UAV over its horizon along the
  // plan it chose (+infinity when no UAV comes within reach).
  bool shield_changed = false;
  std::optional<double> predicted_min_separation_m;
  // Set by resumption (core/resume.h): "resume navigation" (ADVISORY_ACTION_RESUME in the
  // API). Then advised is true, action kNone, scores zeros, target_track_deg the track
  // toward the route's next waypoint (core/route.h RouteTrack), and
  // predicted_min_separation_m the smallest distance predicted along it. Resumes are no
  // paper action: they are not counted in action_counts.
  bool resume = false;
};

struct Decision {
  std::vector<UavDecision> uavs;  // one per traffic index
  // Shielded decisions only: conflict-graph components for which every alternative the
  // shield examined is predicted to lose separation ("unresolvable at decision time").
  int unresolvable_components = 0;
};

class Policy {
 public:
  virtual ~Policy() = default;
  // The name it is registered under: "none", "mvp", "mvp_continuous", "dgn".
  virtual std::string Name() const = 0;
  // True when its target tracks are free (any track; ADVISORY_ACTION_TRACK in the API), false
  // when they are track + ActionDeltaDeg(action).
  virtual bool continuous() const = 0;
  // `graph` must be built from `traffic`; graph.separation() is the standard the conflicts
  // were detected with. Thread-safe: const and free of shared mutable state.
  virtual Decision Decide(const ConflictGraph& graph, const Traffic& traffic) const = 0;
};

// A decision with every UAV unadvised and holding its track.
Decision HoldAll(const Traffic& traffic);
// Marks cooperative UAVs with a conflict as advised; the others keep kNone (SPEC §3: UAVs
// with no edge, and non-cooperative traffic, get "no change").
std::vector<bool> AdvisedMask(const ConflictGraph& graph, const Traffic& traffic);

}  // namespace uavcr

#endif  // UAVCR_CORE_POLICY_H_
