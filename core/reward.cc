#include "core/reward.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "core/angles.h"

namespace uavcr {

double SeverityTerm(double d_cpa_m, double radius_m) {
  if (!(d_cpa_m < radius_m)) return 0.0;
  if (!(d_cpa_m > 0.0)) return 1.0;
  // Paper §4.3.3 as printed; 1/sqrt(x) -> inf as d_cpa -> 0, so the term tends to 1.
  return 1.0 - std::exp(1.0 - 1.0 / std::sqrt(d_cpa_m / radius_m));
}

double DeviationTerm(double deviation_deg) {
  const double dev = std::abs(WrapDeg180(deviation_deg));
  return dev < 90.0 ? -dev / 90.0 : -10.0;
}

std::vector<double> ComputeRewards(const ConflictGraph& graph, const Traffic& traffic,
                                   double radius_m, const RewardWeights& weights) {
  if (weights.conflicts < 0.0 || weights.deviation < 0.0 || weights.severity < 0.0) {
    throw std::invalid_argument("RewardWeights: weights (" + std::to_string(weights.conflicts) +
                                ", " + std::to_string(weights.deviation) + ", " +
                                std::to_string(weights.severity) + ") must be non-negative");
  }
  if (graph.num_nodes() != traffic.size()) {
    throw std::invalid_argument("ComputeRewards: graph has " + std::to_string(graph.num_nodes()) +
                                " nodes for " + std::to_string(traffic.size()) + " UAVs");
  }
  std::vector<double> rewards(traffic.uavs.size(), 0.0);
  for (int i = 0; i < traffic.size(); ++i) {
    const UavState& u = traffic.uavs[i];
    if (!u.cooperative) continue;
    double severity = 0.0;
    for (int e : graph.EdgesOf(i)) {
      severity += SeverityTerm(graph.edges()[e].geometry.d_cpa_m, radius_m);
    }
    rewards[i] = -weights.conflicts * graph.Degree(i) +
                 weights.deviation * DeviationTerm(u.track_deg - u.intended_track_deg) -
                 weights.severity * severity;
  }
  return rewards;
}

}  // namespace uavcr
