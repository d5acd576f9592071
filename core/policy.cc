#include "core/policy.h"

#include <algorithm>
#include <stdexcept>

#include "core/angles.h"
#include "core/params.h"

namespace uavcr {

double ActionDeltaDeg(Action action) {
  switch (action) {
    case Action::kLeft:
      return -kTurnStepDeg;
    case Action::kRight:
      return kTurnStepDeg;
    case Action::kNone:
      break;
  }
  return 0.0;
}

double ActionTrackDeg(double track_deg, Action action) {
  return WrapDeg360(track_deg + ActionDeltaDeg(action));
}

std::string_view ActionName(Action action) {
  switch (action) {
    case Action::kLeft:
      return "LEFT";
    case Action::kRight:
      return "RIGHT";
    case Action::kNone:
      break;
  }
  return "NONE";
}

Decision HoldAll(const Traffic& traffic, int num_actions) {
  Decision decision;
  decision.uavs.resize(traffic.uavs.size());
  for (size_t i = 0; i < traffic.uavs.size(); ++i) {
    decision.uavs[i].target_track_deg = traffic.uavs[i].track_deg;
    if (num_actions != kNumActions) decision.uavs[i].scores.Reset(num_actions);
  }
  return decision;
}

void SetAction(const ActionSet& actions, const UavState& uav, int a, UavDecision* d) {
  const ActionCommand c = actions.Command(uav, a);
  d->action = static_cast<Action>(a);
  d->target_track_deg = c.track_deg;
  d->target_speed_mps.reset();
  if (actions[a].speed_change_mps != 0.0) d->target_speed_mps = c.speed_mps;
  d->target_vertical_speed_mps = c.vertical_speed_mps;
}

void Policy::DecideComponent(const ConflictGraph&, const Traffic&, const std::vector<int>&,
                             Decision*) const {
  throw std::logic_error("policy " + Name() + " does not decide one component at a time");
}

std::vector<bool> AdvisedMask(const ConflictGraph& graph, const Traffic& traffic) {
  std::vector<bool> mask(traffic.uavs.size(), false);
  const int n = std::min(graph.num_nodes(), traffic.size());
  for (int i = 0; i < n; ++i) {
    mask[i] = traffic.uavs[i].cooperative && graph.Degree(i) > 0;
  }
  return mask;
}

}  // namespace uavcr
