// Conflict detection over a whole snapshot. DetectConflicts uses a uniform-grid broad phase
// and returns exactly what DetectAllPairs (the O(N^2) reference) returns: the same pairs,
// the same order (a < b, sorted), the same numbers (both call ComputePair, or
// ComputePairOnPaths for a pair with a UAV whose route turns within the look-ahead).
//
// Routes: a UAV on its route (core/route.h's OnRoute) is predicted along its legs, turning
// at its waypoints as the simulator flies it (core/route_path.h); every other UAV, and every
// UAV without a route, along its straight track. Pairs of straight UAVs get ComputePair's
// numbers bit for bit. The shield's variant with extra radii predicts everything straight,
// as the shield's own flights do.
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

// The conflicts of DetectConflicts among the pairs with at least one UAV flagged in
// `involved` (one flag per traffic index, else std::invalid_argument), through the same broad
// phase: pairs of two unflagged UAVs are skipped before the narrow phase, so a few flagged
// UAVs in a city cost little more than building the grid. Equal to filtering
// DetectAllPairs' result.
std::vector<Conflict> DetectConflictsInvolving(const Traffic& traffic,
                                               const std::vector<bool>& involved,
                                               const SeparationParams& params);
// The same with a reach of its own per UAV: the pair (a, b), a < b, is a conflict when
// ComputePair with radius params.radius_m + extra_radius_m[a] + extra_radius_m[b] (added in
// that order) says so; one finite, non-negative extra per traffic index, else
// std::invalid_argument. For a search around a few UAVs that may leave their straight paths
// while the rest hold theirs (the shield), the pairs of a moving UAV with a fixed one need
// only its own drift, not twice the largest.
std::vector<Conflict> DetectConflictsInvolving(const Traffic& traffic,
                                               const std::vector<bool>& involved,
                                               const std::vector<double>& extra_radius_m,
                                               const SeparationParams& params);

// Pairs currently in loss of separation (PairGeometry::los), sorted by (a, b); broad phase
// with zero look-ahead. Every LoS pair is also a conflict.
std::vector<Conflict> DetectLos(const Traffic& traffic, const SeparationParams& params);
// The O(N^2) reference for DetectLos.
std::vector<Conflict> DetectLosAllPairs(const Traffic& traffic, const SeparationParams& params);

// Broad phase (DetectConflicts, DetectConflictsInvolving, DetectLos): every UAV's predicted path
// over [0, look-ahead] as a box inflated by R/2 (plus its extra radius, if any, and a rounding
// margin) in a uniform grid whose cell is as large as the largest box, so each box covers at
// most 2 x 2 cells; a pair whose boxes overlap is tested once, in the lowest cell the two
// boxes share. Cost is about O(N + candidate pairs). The grid is bounded (at most 2^16 cells
// per axis, cells grow to fit any extent), so huge extents cost time, never memory. UAVs with
// non-finite kinematics never conflict (see ComputePair) and are left out; a non-finite box
// extent (e.g. infinite look-ahead) falls back to all-pairs. Scratch buffers are thread-local
// and reused, so calls from different threads are safe and repeated calls do not allocate
// once warm.

}  // namespace uavcr

#endif  // UAVCR_CORE_DETECTION_H_
