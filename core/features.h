// Observations of the UAVs fed to the DGN (SPEC §6), in one place.
//
// kPaper (the paper's s_i = [lat, lon, hdg, spd] in [0, 1]): lat/180 + 0.5, lon/360 + 0.5,
//   true track/360, speed/15. Kept to reproduce the paper; it ties a model to one place.
// kRelative (default): invariant to where the conflict is and to a rotation of the whole
//   scene. Own part: speed/15, sin and cos of the deviation from the intended track,
//   degree/4, non-cooperative flag. Then, for up to kRelativeSlots conflicts of the UAV
//   ordered by t_cpa (ties by d_cpa, then by the intruder's relative bearing), in the
//   ownship's own track-aligned frame (x forward, y to the right): relative position / R,
//   relative velocity / 15, t_cpa / look-ahead (clipped to [-2, 2]), d_cpa / R, LoS flag,
//   intruder non-cooperative flag, slot-used flag. Unused slots are all zero. Ties are
//   broken on values rounded to 1 ms, 1 mm and 0.001 deg (then by traffic index), so rounding
//   noise does not reorder conflicts that are equal in exact arithmetic. 5 + 4 x 9 = 41 values.
#ifndef UAVCR_CORE_FEATURES_H_
#define UAVCR_CORE_FEATURES_H_

#include <Eigen/Core>
#include <optional>
#include <string_view>
#include <vector>

#include "core/conflict_graph.h"
#include "core/cpa.h"
#include "core/traffic.h"

namespace uavcr {

enum class FeatureSet { kPaper, kRelative };

inline constexpr int kRelativeSlots = 4;

std::string_view FeatureSetName(FeatureSet set);  // "paper", "relative"
std::optional<FeatureSet> ParseFeatureSet(std::string_view name);
int FeatureDim(FeatureSet set);

using FeatureMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// One row per entry of `nodes` (traffic indices), FeatureDim(set) columns. `separation` is
// the one the graph was built with (its radius and look-ahead scale the features).
FeatureMatrix ComputeFeatures(FeatureSet set, const ConflictGraph& graph, const Traffic& traffic,
                              const std::vector<int>& nodes, const SeparationParams& separation);

}  // namespace uavcr

#endif  // UAVCR_CORE_FEATURES_H_
