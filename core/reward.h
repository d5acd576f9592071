// The paper's reward (§4.3.3, SPEC §7), in one place:
//   r_i = -w1 * deg(i) + w2 * dev_i - w3 * sum_{j in E(i)} sev_ij
//   dev_i = -|mu - mu'| / 90 when |mu - mu'| < 90 deg, else -10
//   sev_ij = 1 - exp(1 - 1 / sqrt(d_cpa / R))   (in [0, 1]; applied as a penalty)
// so every r_i <= 0. The team reward is the sum over the UAVs.
#ifndef UAVCR_CORE_REWARD_H_
#define UAVCR_CORE_REWARD_H_

#include <vector>

#include "core/conflict_graph.h"
#include "core/traffic.h"

namespace uavcr {

struct RewardWeights {
  double conflicts = 1.0;  // w1
  double deviation = 1.0;  // w2
  double severity = 1.0;   // w3
};

// In [0, 1]: 1 at d_cpa = 0, 0 at d_cpa >= radius.
double SeverityTerm(double d_cpa_m, double radius_m);
// In {-10} U (-1, 0]: deviation = current track - intended track.
double DeviationTerm(double deviation_deg);

// One reward per traffic index (non-cooperative UAVs get 0). Throws std::invalid_argument
// on a negative weight or a graph whose node count differs from the traffic's.
std::vector<double> ComputeRewards(const ConflictGraph& graph, const Traffic& traffic,
                                   double radius_m, const RewardWeights& weights = {});

}  // namespace uavcr

#endif  // UAVCR_CORE_REWARD_H_
