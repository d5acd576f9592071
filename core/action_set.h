// The action set of a policy (issue 13): what each discrete action of a model does to the UAV
// it advises. The paper's set is LEFT / NONE / RIGHT, 15 deg turns (SPEC §4); a model may be
// trained with a richer one, and its model.json records which (ModelInfo.action_specs).
//
// Every set begins with the paper's three actions, at indices 0, 1, 2 (Action::kLeft, kNone,
// kRight): so index 1 is always "no change" (the action of UAVs without a conflict, of the
// `none` policy and of resumption), an API client that knows only LEFT / NONE / RIGHT reads
// those three as before, and a Q vector's first three entries mean what they always meant.
// Up to kMaxActions - 3 further actions follow, each a change of track, of speed, a vertical
// speed, or a combination.
//
// What an action commands (ActionSet::Command):
//   track     current track + track_change_deg, reached at the yaw-rate limit (90 deg/s);
//   speed     current speed + speed_change_mps, clamped to the advisable speed range
//             [kMinAdvisedSpeedMps, kMaxSpeedMps] (never clamped the wrong way: a UAV already
//             outside it is not pushed further out, nor pulled in by an action that asks
//             for the other direction), reached at kMaxAccelerationMps2 after the turn;
//   vertical  only in sets that command vertical speed (some action has a non-zero
//             vertical_speed_mps): every action of such a set commands its vertical_speed_mps
//             (so NONE levels off), taken as a step, flown inside the altitude band
//             [kAltitudeBandMinM, kAltitudeBandMaxM] (core/flight_path.h levels off at its
//             edge). In the other sets vertical speed is left as it is.
// The speed and vertical commands hold until another advisory changes them.
//
// Value type, immutable after construction; thread-safe to share.
#ifndef UAVCR_CORE_ACTION_SET_H_
#define UAVCR_CORE_ACTION_SET_H_

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/traffic.h"

namespace uavcr {

// Largest action set: bounds the per-UAV score array (UavDecision::scores) so a decision
// allocates nothing per UAV.
inline constexpr int kMaxActions = 8;

// Ours (issue 13): the limits speed and vertical actions fly at. A 3 m/s speed step at
// 1.5 m/s^2 takes 2 s, one decision interval, so a speed change is complete when the next
// decision comes. The band spans +-50 m around the scenarios' 100 m altitude: room for the
// 30 m half-height of vertical separation either way. Speeds are advised within
// [kMinAdvisedSpeedMps, kMaxSpeedMps] = the scenarios' speed range (paper §4.6, Algorithm 1).
inline constexpr double kMaxAccelerationMps2 = 1.5;
inline constexpr double kSpeedStepMps = 3.0;
inline constexpr double kClimbRateMps = 2.5;
inline constexpr double kMaxVerticalSpeedMps = 5.0;
inline constexpr double kAltitudeBandMinM = 50.0;
inline constexpr double kAltitudeBandMaxM = 150.0;
inline constexpr double kMinAdvisedSpeedMps = 5.0;

struct ActionSpec {
  std::string name;                 // upper case, e.g. "LEFT", "CLIMB"
  double track_change_deg = 0.0;    // negative = left (counter-clockwise)
  double speed_change_mps = 0.0;    // change of ground speed
  double vertical_speed_mps = 0.0;  // commanded vertical speed, positive up (see above)

  bool operator==(const ActionSpec&) const = default;
};

// What an action tells one UAV to fly.
struct ActionCommand {
  double track_deg = 0.0;  // [0, 360)
  double speed_mps = 0.0;
  // Set only by sets that command vertical speed.
  std::optional<double> vertical_speed_mps;
};

class ActionSet {
 public:
  // Empty when `specs` makes a set, else what is wrong, naming the action, e.g.
  // `action_specs[3] "UP": vertical_speed_mps=9 outside [-5, 5]`. Rules: 3 to kMaxActions
  // actions; the first three are LEFT -15 deg, NONE, RIGHT +15 deg with no other change;
  // names unique, of A-Z, 0-9 and '_'; values finite, |track_change_deg| <= 90,
  // |speed_change_mps| <= kMaxSpeedMps, |vertical_speed_mps| <= kMaxVerticalSpeedMps; no two
  // actions with the same changes.
  static std::string Validate(const std::vector<ActionSpec>& specs);
  // Throws std::invalid_argument with Validate's message.
  explicit ActionSet(std::vector<ActionSpec> specs);

  // The built-in sets, by name: "paper" (the default), "turns15_45", "paper_speed",
  // "paper_climb", "turns15_45_speed". nullptr for another name.
  static const ActionSet* Builtin(std::string_view name);
  static std::vector<std::string> BuiltinNames();
  static const ActionSet& Paper();

  int size() const { return static_cast<int>(specs_.size()); }
  const ActionSpec& operator[](int a) const { return specs_[static_cast<size_t>(a)]; }
  const std::vector<ActionSpec>& specs() const { return specs_; }
  std::string_view Name(int a) const { return specs_[static_cast<size_t>(a)].name; }
  // Every action's name, in index order.
  std::vector<std::string> Names() const;
  // Index of the action called `name`, or -1.
  int Find(std::string_view name) const;
  // The built-in name when the set equals a built-in, else "".
  std::string_view BuiltinName() const;

  bool is_paper() const { return specs_.size() == 3; }
  bool commands_vertical() const { return commands_vertical_; }
  bool changes_speed() const { return changes_speed_; }
  // Largest |track_change_deg| and |speed_change_mps| of any action.
  double max_track_change_deg() const { return max_track_change_deg_; }
  double max_speed_change_mps() const { return max_speed_change_mps_; }

  // What action `a` commands `uav` to fly (see the file comment).
  ActionCommand Command(const UavState& uav, int a) const;

  bool operator==(const ActionSet& other) const { return specs_ == other.specs_; }

 private:
  std::vector<ActionSpec> specs_;
  bool commands_vertical_ = false;
  bool changes_speed_ = false;
  double max_track_change_deg_ = 0.0;
  double max_speed_change_mps_ = 0.0;
};

// The speed an action's change gives (see the file comment's clamping rule).
double AdvisedSpeedMps(double speed_mps, double change_mps);

}  // namespace uavcr

#endif  // UAVCR_CORE_ACTION_SET_H_
