#include "core/cpa.h"

#include <algorithm>
#include <cmath>

#include "core/angles.h"

namespace uavcr {

Kinematics KinematicsOf(const UavState& uav) {
  const Eigen::Vector2d v = VelocityFromTrack(uav.track_deg, uav.speed_mps);
  return {uav.east_m, uav.north_m, uav.alt_m, v.x(), v.y(), uav.vertical_speed_mps};
}

PairGeometry ComputePair(const UavState& a, const UavState& b, const SeparationParams& params) {
  return ComputePair(KinematicsOf(a), KinematicsOf(b), params);
}

bool IsFinite(const Kinematics& k) {
  return std::isfinite(k.east_m) && std::isfinite(k.north_m) && std::isfinite(k.alt_m) &&
         std::isfinite(k.v_east_mps) && std::isfinite(k.v_north_mps) &&
         std::isfinite(k.vertical_speed_mps);
}

TimeWindow VerticalOverlapWindow(double dalt_m, double dvs_mps, double half_height_m) {
  if (std::abs(dvs_mps) < kMinRelVerticalSpeedMps) {
    const bool inside = std::abs(dalt_m) < half_height_m;
    return inside ? TimeWindow{-kUnboundedWindowS, kUnboundedWindowS}
                  : TimeWindow{kUnboundedWindowS, -kUnboundedWindowS};
  }
  // The gap crosses +h and -h at these times; which comes first depends on the sign of dvs.
  const double t_hi = (dalt_m + half_height_m) / -dvs_mps;
  const double t_lo = (dalt_m - half_height_m) / -dvs_mps;
  return {std::min(t_hi, t_lo), std::max(t_hi, t_lo)};
}

// Symmetry is exact, not approximate: swapping a and b negates d, v, dalt and dvs exactly,
// which leaves d.v, |d|^2 and |v|^2 bit-identical and only exchanges the two vertical
// crossing times (fl(H - x) == -fl(x - H) under round-to-nearest).
PairGeometry ComputePair(const Kinematics& a, const Kinematics& b, const SeparationParams& params) {
  PairGeometry g;
  const double dx = b.east_m - a.east_m;
  const double dy = b.north_m - a.north_m;
  const double vx = b.v_east_mps - a.v_east_mps;
  const double vy = b.v_north_mps - a.v_north_mps;
  const double dalt = b.alt_m - a.alt_m;
  const double dvs = b.vertical_speed_mps - a.vertical_speed_mps;

  const double d2 = dx * dx + dy * dy;
  const double v2 = std::max(vx * vx + vy * vy, kMinRelSpeedSq);
  const double r = params.radius_m;
  const double h = params.half_height_m;
  g.distance_m = std::sqrt(d2);
  g.vertical_gap_m = std::abs(dalt);
  // + 0.0 turns -0.0 (d = 0 or v = 0) into +0.0.
  g.t_cpa_s = -(dx * vx + dy * vy) / v2 + 0.0;
  const double dcpa2 = std::max(0.0, d2 - g.t_cpa_s * g.t_cpa_s * v2);
  g.d_cpa_m = std::sqrt(dcpa2);

  // Horizontal window.
  const double r2 = r * r;
  const bool horizontal = dcpa2 < r2;
  double t_in_h = kUnboundedWindowS, t_out_h = -kUnboundedWindowS;
  if (horizontal) {
    const double dt = std::sqrt(r2 - dcpa2) / std::sqrt(v2);
    t_in_h = g.t_cpa_s - dt;
    t_out_h = g.t_cpa_s + dt;
  }

  const TimeWindow vertical = VerticalOverlapWindow(dalt, dvs, h);
  g.t_in_s = std::max(t_in_h, vertical.t_in_s);
  g.t_out_s = std::min(t_out_h, vertical.t_out_s);
  // Clamp fast/slow geometry into the representable range (|v| floored at 1e-3 m/s gives
  // windows of R/1e-3 s; a huge R could exceed the bound).
  // + 0.0: a crossing time of exactly zero carries the sign of dvs, which flips with the order.
  g.t_in_s = std::clamp(g.t_in_s, -kUnboundedWindowS, kUnboundedWindowS) + 0.0;
  g.t_out_s = std::clamp(g.t_out_s, -kUnboundedWindowS, kUnboundedWindowS) + 0.0;

  const bool finite = IsFinite(a) && IsFinite(b);
  g.los = finite && g.distance_m < r && g.vertical_gap_m < h;
  g.nmac =
      finite && g.distance_m < params.nmac_radius_m && g.vertical_gap_m < params.nmac_half_height_m;
  const bool window =
      horizontal && g.t_in_s <= g.t_out_s && g.t_out_s > 0.0 && g.t_in_s < params.lookahead_s;
  g.conflict = finite && (window || g.los);
  if (g.los) {
    // Exactly at the boundary, rounding may leave t = 0 just outside the computed window.
    g.t_in_s = std::min(g.t_in_s, 0.0);
    g.t_out_s = std::max(g.t_out_s, 0.0);
  }
  return g;
}

}  // namespace uavcr
