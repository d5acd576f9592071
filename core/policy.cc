#include "core/policy.h"

#include <algorithm>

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

Decision HoldAll(const Traffic& traffic) {
  Decision decision;
  decision.uavs.resize(traffic.uavs.size());
  for (size_t i = 0; i < traffic.uavs.size(); ++i) {
    decision.uavs[i].target_track_deg = traffic.uavs[i].track_deg;
  }
  return decision;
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
