// Closest point of approach and the state-based pairwise conflict test (SPEC §2, §11; the
// same rules as BlueSky's statebased.py): straight-line extrapolation of both UAVs.
#ifndef UAVCR_CORE_CPA_H_
#define UAVCR_CORE_CPA_H_

#include "core/params.h"
#include "core/traffic.h"

namespace uavcr {

struct SeparationParams {
  double radius_m = kSelfSeparationRadiusM;    // horizontal well-clear radius R
  double half_height_m = kDefaultHalfHeightM;  // vertical gap below which a pair overlaps
  double lookahead_s = kDefaultLookaheadS;     // conflicts must start before this
  double nmac_radius_m = kNmacRadiusM;
  double nmac_half_height_m = kNmacHalfHeightM;
};

// Geometry of one pair at t = 0, times in seconds from now.
struct PairGeometry {
  double distance_m = 0.0;      // current horizontal distance
  double vertical_gap_m = 0.0;  // current |alt_a - alt_b|
  double t_cpa_s = 0.0;         // time of horizontal CPA; may be negative (diverging)
  double d_cpa_m = 0.0;         // horizontal distance at CPA
  // Combined horizontal and vertical conflict window: predicted inside the puck during
  // [t_in_s, t_out_s]. t_in_s > t_out_s when there is no such interval.
  double t_in_s = 0.0;
  double t_out_s = 0.0;
  bool conflict = false;  // d_cpa < R, window non-empty, t_out > 0, t_in < look-ahead
  bool los = false;       // loss of separation now: distance < R and gap < half-height
  bool nmac = false;      // distance < R_nmac and gap < NMAC half-height
};

// Pure and symmetric: ComputePair(a, b) equals ComputePair(b, a).
PairGeometry ComputePair(const UavState& a, const UavState& b, const SeparationParams& params);

}  // namespace uavcr

#endif  // UAVCR_CORE_CPA_H_
