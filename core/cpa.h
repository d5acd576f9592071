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

// Pure and symmetric: ComputePair(a, b) equals ComputePair(b, a), bit for bit.
//
// Rules (BlueSky statebased.py): with relative position d and velocity v, |v|^2 floored at
// kMinRelSpeedSq, t_cpa = -(d.v)/|v|^2, d_cpa^2 = max(0, |d|^2 - t_cpa^2 |v|^2), horizontal
// window t_cpa -+ sqrt(R^2 - d_cpa^2)/|v| when d_cpa < R; vertical window from the times the
// altitude gap crosses -+half-height (all time when the gap is inside and the vertical rates
// differ by less than kMinRelVerticalSpeedMps, never when outside). Windows that do not end
// are represented by -+kUnboundedWindowS, never by inf or NaN; with no window,
// t_in_s = +kUnboundedWindowS and t_out_s = -kUnboundedWindowS. A pair in LoS is a conflict
// (SPEC §2) and its window contains t = 0.
// Non-finite inputs give non-finite fields and no conflict.
PairGeometry ComputePair(const UavState& a, const UavState& b, const SeparationParams& params);

inline constexpr double kMinRelSpeedSq = 1e-6;           // m^2/s^2, BlueSky's floor
inline constexpr double kMinRelVerticalSpeedMps = 1e-6;  // below: vertical gap held
inline constexpr double kUnboundedWindowS = 1e9;         // stands for +-infinity in windows

// An open interval of time (t_in_s, t_out_s), seconds from now; empty when t_in_s >= t_out_s.
struct TimeWindow {
  double t_in_s = 0.0;
  double t_out_s = 0.0;
};

// ComputePair's vertical rule: when the altitude gap dalt_m + dvs_mps t (b - a) lies strictly
// inside (-half_height_m, half_height_m). A gap held (|dvs| < kMinRelVerticalSpeedMps) gives
// (-kUnboundedWindowS, kUnboundedWindowS) when inside and (kUnboundedWindowS,
// -kUnboundedWindowS) when not. Swapping a and b (negating both) gives the same window.
TimeWindow VerticalOverlapWindow(double dalt_m, double dvs_mps, double half_height_m);

// Straight-line kinematics of one UAV in the local frame: what ComputePair reads from a
// UavState. Detection precomputes these once per UAV.
struct Kinematics {
  double east_m = 0.0;
  double north_m = 0.0;
  double alt_m = 0.0;
  double v_east_mps = 0.0;
  double v_north_mps = 0.0;
  double vertical_speed_mps = 0.0;
};
Kinematics KinematicsOf(const UavState& uav);
// Every field finite: what ComputePair requires before it reports a conflict.
bool IsFinite(const Kinematics& k);
// The same computation on precomputed kinematics:
// ComputePair(a, b, p) == ComputePair(KinematicsOf(a), KinematicsOf(b), p) exactly.
PairGeometry ComputePair(const Kinematics& a, const Kinematics& b, const SeparationParams& params);

}  // namespace uavcr

#endif  // UAVCR_CORE_CPA_H_
