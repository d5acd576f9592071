// Conflict detection over a whole snapshot. DetectConflicts uses a uniform-grid broad phase
// and returns exactly what DetectAllPairs (the O(N^2) reference) returns: the same pairs,
// the same order (a < b, sorted), the same numbers (both call ComputePair).
#ifndef UAVCR_CORE_DETECTION_H_
#define UAVCR_CORE_DETECTION_H_

#include <vector>

#include "core/cpa.h"
#include "core/traffic.h"

namespace uavcr {

// A detected pairwise conflict between traffic indices a < b.
struct Conflict {
  int a = 0;
  int b = 0;
  PairGeometry geometry;
};

// Conflicting pairs (PairGeometry::conflict), sorted by (a, b).
std::vector<Conflict> DetectAllPairs(const Traffic& traffic, const SeparationParams& params);
std::vector<Conflict> DetectConflicts(const Traffic& traffic, const SeparationParams& params);

// Pairs currently in loss of separation (PairGeometry::los), sorted by (a, b); broad phase
// with zero look-ahead. Every LoS pair is also a conflict.
std::vector<Conflict> DetectLos(const Traffic& traffic, const SeparationParams& params);

}  // namespace uavcr

#endif  // UAVCR_CORE_DETECTION_H_
