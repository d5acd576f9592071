#include "core/route_path.h"

#include <algorithm>
#include <cmath>

#include "core/angles.h"
#include "core/route.h"

namespace uavcr {
namespace {

// The index of the piece of `p` flown just after time `t` (the last one starting at or
// before it).
int PieceAt(const PredictedPath& p, double t) {
  int k = 0;
  while (k + 1 < p.size && p.pieces[k + 1].t_start_s <= t) ++k;
  return k;
}

}  // namespace

PredictedPath StraightPath(const Kinematics& k) {
  PredictedPath p;
  p.pieces[0] = {0.0, k};
  return p;
}

Eigen::Vector2d PositionOnPath(const PredictedPath& path, double t_s) {
  const Kinematics& l = path.pieces[PieceAt(path, t_s)].line;
  return {l.east_m + l.v_east_mps * t_s, l.north_m + l.v_north_mps * t_s};
}

PredictedPath PredictPath(const UavState& uav, double horizon_s) {
  return PredictPath(uav, uav.track_deg, uav.speed_mps, horizon_s);
}

PredictedPath PredictPath(const UavState& uav, double track_deg, double speed_mps,
                          double horizon_s) {
  Kinematics now = KinematicsOf(uav);
  const Eigen::Vector2d v = VelocityFromTrack(track_deg, speed_mps);
  now.v_east_mps = v.x();
  now.v_north_mps = v.y();
  PredictedPath p = StraightPath(now);
  const double speed = speed_mps;
  if (uav.route.empty() || !(speed > 0.0) || !(horizon_s > 0.0) || !IsFinite(now) ||
      !(std::abs(AngleDiffDeg(track_deg, RouteTrack(uav))) <= kRouteTrackToleranceDeg)) {
    return p;
  }
  double t = 0.0;  // start of the piece being flown
  for (size_t k = 0; k + 1 < uav.route.size() && p.size < kMaxPathPieces; ++k) {
    const Kinematics& cur = p.pieces[p.size - 1].line;
    const double e = cur.east_m + cur.v_east_mps * t;
    const double n = cur.north_m + cur.v_north_mps * t;
    const Waypoint& w = uav.route[k];
    const double dist = std::hypot(w.east_m - e, w.north_m - n);
    const double t_turn = t + std::max(0.0, dist - kWaypointCaptureRadiusM) / speed;
    if (!(t_turn < horizon_s)) break;
    const double te = cur.east_m + cur.v_east_mps * t_turn;
    const double tn = cur.north_m + cur.v_north_mps * t_turn;
    const Waypoint& next = uav.route[k + 1];
    const double de = next.east_m - te, dn = next.north_m - tn;
    const double len = std::hypot(de, dn);
    t = t_turn;
    if (!(len > 0.0)) continue;  // on the next waypoint already: its leg begins from there
    Kinematics line = cur;
    line.v_east_mps = speed * de / len;
    line.v_north_mps = speed * dn / len;
    line.east_m = te - line.v_east_mps * t_turn;
    line.north_m = tn - line.v_north_mps * t_turn;
    p.pieces[p.size++] = {t_turn, line};
  }
  return p;
}

PairGeometry ComputePairOnPaths(const PredictedPath& a, const PredictedPath& b,
                                const SeparationParams& params) {
  PairGeometry g = ComputePair(a.pieces[0].line, b.pieces[0].line, params);
  if (a.straight() && b.straight()) return g;
  if (!IsFinite(a.pieces[0].line) || !IsFinite(b.pieces[0].line)) return g;

  // Both paths change pieces only at these times; between two of them the relative motion
  // is straight.
  std::array<double, 2 * (kMaxPathPieces - 1)> cuts{};
  int m = 0;
  for (int k = 1; k < a.size; ++k) cuts[m++] = a.pieces[k].t_start_s;
  for (int k = 1; k < b.size; ++k) cuts[m++] = b.pieces[k].t_start_s;
  std::sort(cuts.begin(), cuts.begin() + m);

  // The altitude lines are the same in every piece.
  const TimeWindow vertical = VerticalOverlapWindow(
      b.pieces[0].line.alt_m - a.pieces[0].line.alt_m,
      b.pieces[0].line.vertical_speed_mps - a.pieces[0].line.vertical_speed_mps,
      params.half_height_m);
  const double r2 = params.radius_m * params.radius_m;

  double best_t = 0.0, best_d2 = HUGE_VAL;  // closest approach from now on
  bool in_window = false, window_done = false;
  TimeWindow window{kUnboundedWindowS, -kUnboundedWindowS};  // the first future window
  for (int s = 0; s <= m; ++s) {
    const double lo = s == 0 ? -HUGE_VAL : cuts[s - 1];
    const double hi = s == m ? HUGE_VAL : cuts[s];
    const Kinematics& pa = a.pieces[PieceAt(a, lo)].line;
    const Kinematics& pb = b.pieces[PieceAt(b, lo)].line;
    const double dx = pb.east_m - pa.east_m, dy = pb.north_m - pa.north_m;
    const double vx = pb.v_east_mps - pa.v_east_mps, vy = pb.v_north_mps - pa.v_north_mps;
    const double v2 = std::max(vx * vx + vy * vy, kMinRelSpeedSq);
    const double t_star = -(dx * vx + dy * vy) / v2 + 0.0;

    const double from = std::max(lo, 0.0);
    if (from <= hi) {
      const double tc = std::clamp(t_star, from, hi);
      const double px = dx + vx * tc, py = dy + vy * tc;
      const double d2 = px * px + py * py;
      if (d2 < best_d2) {
        best_d2 = d2;
        best_t = tc;
      }
    }

    const double dcpa2 = std::max(0.0, dx * dx + dy * dy - t_star * t_star * v2);
    if (window_done || !(dcpa2 < r2)) {
      if (in_window) window_done = true;
      continue;
    }
    const double dt = std::sqrt(r2 - dcpa2) / std::sqrt(v2);
    const double w_in = std::max({t_star - dt, lo, vertical.t_in_s});
    const double w_out = std::min({t_star + dt, hi, vertical.t_out_s});
    if (!(w_in <= w_out)) {
      if (in_window) window_done = true;
      continue;
    }
    if (in_window) {
      if (w_in <= window.t_out_s) {
        window.t_out_s = std::max(window.t_out_s, w_out);
      } else {
        window_done = true;
      }
    } else if (w_out > 0.0) {
      window = {w_in, w_out};
      in_window = true;
    }
  }

  if (best_t > 0.0) {
    g.t_cpa_s = best_t;
    g.d_cpa_m = std::sqrt(best_d2);
  }
  if (in_window) {
    g.t_in_s = std::clamp(window.t_in_s, -kUnboundedWindowS, kUnboundedWindowS) + 0.0;
    g.t_out_s = std::clamp(window.t_out_s, -kUnboundedWindowS, kUnboundedWindowS) + 0.0;
  } else if (g.t_out_s > 0.0) {
    g.t_in_s = kUnboundedWindowS;
    g.t_out_s = -kUnboundedWindowS;
  }
  const bool future =
      in_window && g.t_in_s <= g.t_out_s && g.t_out_s > 0.0 && g.t_in_s < params.lookahead_s;
  g.conflict = future || g.los;
  if (g.los) {
    g.t_in_s = std::min(g.t_in_s, 0.0);
    g.t_out_s = std::max(g.t_out_s, 0.0);
  }
  return g;
}

}  // namespace uavcr
