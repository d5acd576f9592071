// The Policy interface (ARCHITECTURE.md): one decision for every UAV of a snapshot, from the
// conflict graph. Implementations: none, mvp, mvp_continuous (core/mvp.h) and the DGN
// (core/dgn_eigen.h), built by name through core/policy_registry.h. The service, the
// trainer's evaluation and the simulated-traffic client all call the same implementations.
#ifndef UAVCR_CORE_POLICY_H_
#define UAVCR_CORE_POLICY_H_

#include <algorithm>
#include <array>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/action_set.h"
#include "core/conflict_graph.h"
#include "core/traffic.h"

namespace uavcr {

// Paper §4.3.2. The numeric values index Q-value vectors and model outputs: keep them. An
// Action is an index into the policy's ActionSet (core/action_set.h): every set begins with
// these three, and values from 3 up name the set's further actions.
enum class Action : int { kLeft = 0, kNone = 1, kRight = 2 };
// The paper's set size.
inline constexpr int kNumActions = 3;
inline int ActionIndex(Action action) { return static_cast<int>(action); }

// Scores of one UAV's actions, in the order of the policy's action set: a fixed-capacity
// array (kMaxActions), so that decisions allocate nothing per UAV. Three zeros by default.
class ActionScores {
 public:
  ActionScores() : size_(kNumActions) {}
  ActionScores(std::initializer_list<float> values) : size_(0) {
    for (float v : values) {
      if (size_ < kMaxActions) values_[static_cast<size_t>(size_++)] = v;
    }
  }
  // n zeros (n clamped to [0, kMaxActions]).
  void Reset(int n) {
    size_ = std::clamp(n, 0, kMaxActions);
    values_.fill(0.0f);
  }
  int size() const { return size_; }
  float& operator[](int a) { return values_[static_cast<size_t>(a)]; }
  float operator[](int a) const { return values_[static_cast<size_t>(a)]; }
  const float* begin() const { return values_.data(); }
  const float* end() const { return values_.data() + size_; }
  float* begin() { return values_.data(); }
  float* end() { return values_.data() + size_; }
  bool operator==(const ActionScores& o) const {
    return size_ == o.size_ && std::equal(begin(), end(), o.begin());
  }
  template <size_t N>
  bool operator==(const std::array<float, N>& o) const {
    return size_ == static_cast<int>(N) && std::equal(begin(), end(), o.begin());
  }

 private:
  std::array<float, kMaxActions> values_{};
  int size_ = 0;
};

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
  // to the resolver's heading for mvp), one per action of the policy's set. Zeros when not
  // advised.
  ActionScores scores;
  // Set where the action sets them (core/action_set.h): the speed to reach (ground speed,
  // m/s) when the action changes speed, and the vertical speed to fly (m/s, positive up)
  // in sets that command vertical speed. Unset: keep the current one.
  std::optional<double> target_speed_mps;
  std::optional<double> target_vertical_speed_mps;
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
  // The set its actions (and scores) index: the paper's unless the policy says otherwise.
  virtual const ActionSet& actions() const { return ActionSet::Paper(); }
  // `graph` must be built from `traffic`; graph.separation() is the standard the conflicts
  // were detected with. Thread-safe: const and free of shared mutable state.
  virtual Decision Decide(const ConflictGraph& graph, const Traffic& traffic) const = 0;
  // True when Decide's verdict for the UAVs of one component of the conflict graph hangs on
  // that component alone, so that it can be given one component at a time (DecideComponent).
  // The shield then checks the first components while the policy still decides the others
  // (ShieldPolicy::DecideOverlapped).
  virtual bool DecidesByComponent() const { return false; }
  // Precondition: DecidesByComponent(), and `d` began as HoldAll(traffic, actions().size()).
  // Writes the entries of `component`'s UAVs as Decide writes them: Decide equals HoldAll
  // followed by this for every component, bit for bit. The default throws std::logic_error.
  virtual void DecideComponent(const ConflictGraph& graph, const Traffic& traffic,
                               const std::vector<int>& component, Decision* d) const;
};

// A decision with every UAV unadvised and holding its track, with num_actions zero scores.
Decision HoldAll(const Traffic& traffic, int num_actions = kNumActions);
// Sets d's action, target track and the targets the action sets, for `uav` under `actions`.
void SetAction(const ActionSet& actions, const UavState& uav, int a, UavDecision* d);
// Marks cooperative UAVs with a conflict as advised; the others keep kNone (SPEC §3: UAVs
// with no edge, and non-cooperative traffic, get "no change").
std::vector<bool> AdvisedMask(const ConflictGraph& graph, const Traffic& traffic);

}  // namespace uavcr

#endif  // UAVCR_CORE_POLICY_H_
