#include "core/action_set.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "core/angles.h"
#include "core/params.h"

namespace uavcr {
namespace {

std::vector<ActionSpec> PaperSpecs() {
  return {{"LEFT", -kTurnStepDeg, 0.0, 0.0},
          {"NONE", 0.0, 0.0, 0.0},
          {"RIGHT", kTurnStepDeg, 0.0, 0.0}};
}

std::vector<ActionSpec> With(std::vector<ActionSpec> extra) {
  std::vector<ActionSpec> specs = PaperSpecs();
  for (ActionSpec& s : extra) specs.push_back(std::move(s));
  return specs;
}

struct NamedSet {
  const char* name;
  ActionSet set;
};

const std::vector<NamedSet>& Builtins() {
  static const std::vector<NamedSet>* const sets = new std::vector<NamedSet>{
      {"paper", ActionSet(PaperSpecs())},
      {"turns15_45", ActionSet(With({{"LEFT_45", -45.0, 0.0, 0.0}, {"RIGHT_45", 45.0, 0.0, 0.0}}))},
      {"paper_speed", ActionSet(With({{"FASTER", 0.0, kSpeedStepMps, 0.0},
                                      {"SLOWER", 0.0, -kSpeedStepMps, 0.0}}))},
      {"paper_climb", ActionSet(With({{"CLIMB", 0.0, 0.0, kClimbRateMps},
                                      {"DESCEND", 0.0, 0.0, -kClimbRateMps}}))},
      {"turns15_45_speed", ActionSet(With({{"LEFT_45", -45.0, 0.0, 0.0},
                                           {"RIGHT_45", 45.0, 0.0, 0.0},
                                           {"FASTER", 0.0, kSpeedStepMps, 0.0},
                                           {"SLOWER", 0.0, -kSpeedStepMps, 0.0}}))},
  };
  return *sets;
}

bool ValidName(const std::string& name) {
  if (name.empty()) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
  });
}

std::string Num(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

}  // namespace

std::string ActionSet::Validate(const std::vector<ActionSpec>& specs) {
  const int n = static_cast<int>(specs.size());
  if (n < 3 || n > kMaxActions) {
    return "action_specs has " + std::to_string(n) + " actions, expected 3 to " +
           std::to_string(kMaxActions);
  }
  const std::vector<ActionSpec> paper = PaperSpecs();
  for (int a = 0; a < 3; ++a) {
    if (specs[a] != paper[a]) {
      return "action_specs[" + std::to_string(a) + "] \"" + specs[a].name +
             "\": the first three actions must be the paper's LEFT (-15 deg), NONE, RIGHT "
             "(+15 deg) with no other change";
    }
  }
  for (int a = 0; a < n; ++a) {
    const ActionSpec& s = specs[a];
    const std::string where = "action_specs[" + std::to_string(a) + "] \"" + s.name + "\": ";
    if (!ValidName(s.name)) return where + "name must be non-empty, of A-Z, 0-9 and '_'";
    if (!std::isfinite(s.track_change_deg) || std::abs(s.track_change_deg) > 90.0) {
      return where + "track_change_deg=" + Num(s.track_change_deg) + " outside [-90, 90]";
    }
    if (!std::isfinite(s.speed_change_mps) || std::abs(s.speed_change_mps) > kMaxSpeedMps) {
      return where + "speed_change_mps=" + Num(s.speed_change_mps) + " outside [-" +
             Num(kMaxSpeedMps) + ", " + Num(kMaxSpeedMps) + "]";
    }
    if (!std::isfinite(s.vertical_speed_mps) ||
        std::abs(s.vertical_speed_mps) > kMaxVerticalSpeedMps) {
      return where + "vertical_speed_mps=" + Num(s.vertical_speed_mps) + " outside [-" +
             Num(kMaxVerticalSpeedMps) + ", " + Num(kMaxVerticalSpeedMps) + "]";
    }
    for (int b = 0; b < a; ++b) {
      const ActionSpec& o = specs[b];
      if (o.name == s.name) return where + "name repeats action_specs[" + std::to_string(b) + "]";
      if (o.track_change_deg == s.track_change_deg && o.speed_change_mps == s.speed_change_mps &&
          o.vertical_speed_mps == s.vertical_speed_mps) {
        return where + "does the same as action_specs[" + std::to_string(b) + "] \"" + o.name +
               "\"";
      }
    }
  }
  return "";
}

ActionSet::ActionSet(std::vector<ActionSpec> specs) : specs_(std::move(specs)) {
  const std::string error = Validate(specs_);
  if (!error.empty()) throw std::invalid_argument("ActionSet: " + error);
  for (const ActionSpec& s : specs_) {
    commands_vertical_ = commands_vertical_ || s.vertical_speed_mps != 0.0;
    changes_speed_ = changes_speed_ || s.speed_change_mps != 0.0;
    max_track_change_deg_ = std::max(max_track_change_deg_, std::abs(s.track_change_deg));
    max_speed_change_mps_ = std::max(max_speed_change_mps_, std::abs(s.speed_change_mps));
  }
}

const ActionSet* ActionSet::Builtin(std::string_view name) {
  for (const NamedSet& s : Builtins()) {
    if (name == s.name) return &s.set;
  }
  return nullptr;
}

std::vector<std::string> ActionSet::BuiltinNames() {
  std::vector<std::string> names;
  for (const NamedSet& s : Builtins()) names.emplace_back(s.name);
  return names;
}

const ActionSet& ActionSet::Paper() { return Builtins().front().set; }

std::vector<std::string> ActionSet::Names() const {
  std::vector<std::string> names;
  for (const ActionSpec& a : specs_) names.push_back(a.name);
  return names;
}

int ActionSet::Find(std::string_view name) const {
  for (int a = 0; a < size(); ++a) {
    if (specs_[static_cast<size_t>(a)].name == name) return a;
  }
  return -1;
}

std::string_view ActionSet::BuiltinName() const {
  for (const NamedSet& s : Builtins()) {
    if (s.set == *this) return s.name;
  }
  return "";
}

double AdvisedSpeedMps(double speed_mps, double change_mps) {
  if (change_mps == 0.0) return speed_mps;
  const double target = speed_mps + change_mps;
  if (change_mps > 0.0) return std::max(speed_mps, std::min(target, kMaxSpeedMps));
  return std::min(speed_mps, std::max(target, kMinAdvisedSpeedMps));
}

ActionCommand ActionSet::Command(const UavState& uav, int a) const {
  const ActionSpec& s = specs_[static_cast<size_t>(a)];
  ActionCommand c;
  c.track_deg = WrapDeg360(uav.track_deg + s.track_change_deg);
  c.speed_mps = AdvisedSpeedMps(uav.speed_mps, s.speed_change_mps);
  if (commands_vertical_) c.vertical_speed_mps = s.vertical_speed_mps;
  return c;
}

}  // namespace uavcr
