#include "core/flight_path.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/angles.h"

namespace uavcr {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// sin(x) / x, 1 at 0: the chord of an arc is v t sinc(w t / 2), which stays accurate as w -> 0
// where v/w (cos psi0 - cos psi1) would cancel.
double Sinc(double x) { return x == 0.0 ? 1.0 : std::sin(x) / x; }

// One protected volume: a horizontal radius and the window in which the pair overlaps
// vertically.
struct Volume {
  double radius_m = 0.0;
  double half_height_m = 0.0;
  TimeWindow vertical;
};

// The pair at one instant: b - a.
struct Sample {
  double t_s = 0.0;
  Eigen::Vector2d rel_m;
  double distance_m = 0.0;
  double gap_m = 0.0;  // |alt_b - alt_a|
};

// The pair at t_s with a at pa and b at pb.
Sample MakeSample(const FlightPathEval& a, const FlightPathEval& b, double t_s,
                  const Eigen::Vector2d& pa, const Eigen::Vector2d& pb) {
  Sample s;
  s.t_s = t_s;
  s.rel_m = pb - pa;
  // The same arithmetic as ComputePair's distance, so LoS at an instant agrees with it.
  s.distance_m = std::sqrt(s.rel_m.x() * s.rel_m.x() + s.rel_m.y() * s.rel_m.y());
  s.gap_m = std::abs(b.AltAt(t_s) - a.AltAt(t_s));
  return s;
}

// Positions along a turn at equal steps of time from `from` (the position at t0_s), for the
// sub-steps of an arc piece: on the arc p(t) = c + (v/w) (-cos psi, sin psi), so each step
// rotates that radius vector by w step. Two sines and cosines for the piece instead of two per
// sub-step; the positions differ from At's by rounding (about 1e-15 of the turn radius a
// step), far inside the sub-steps' tolerance.
class ArcSteps {
 public:
  ArcSteps() = default;
  ArcSteps(const FlightPathEval& e, double t0_s, double step_s, const Eigen::Vector2d& from)
      : from_(from) {
    const double w = e.turn_rate_rad_per_s();
    const double psi = e.track_rad_at_start() + w * t0_s;
    const double r = e.path().speed_mps / w;
    q0_ = Eigen::Vector2d(-r * std::cos(psi), r * std::sin(psi));
    q_ = q0_;
    cos_ = std::cos(w * step_s);
    sin_ = std::sin(w * step_s);
  }
  Eigen::Vector2d Next() {
    q_ = Eigen::Vector2d(q_.x() * cos_ + q_.y() * sin_, q_.y() * cos_ - q_.x() * sin_);
    return from_ + (q_ - q0_);
  }

 private:
  Eigen::Vector2d from_{0.0, 0.0};
  Eigen::Vector2d q0_{0.0, 0.0};
  Eigen::Vector2d q_{0.0, 0.0};
  double cos_ = 1.0;
  double sin_ = 0.0;
};

bool Inside(const Sample& s, const Volume& v) {
  return s.distance_m < v.radius_m && s.gap_m < v.half_height_m;
}

// The smallest distance over the part of [s0.t, s1.t] inside the volume's vertical window,
// the relative motion taken as straight from s0 to s1. Endpoints are evaluated from their
// samples, not from the line, so a minimum at a step boundary is the same number whichever
// passage it is looked at from. Returns false when the window misses the segment.
bool SegmentMinimum(const Sample& s0, const Sample& s1, const Volume& v, double* distance_m,
                    double* t_s) {
  const TimeWindow& w = v.vertical;
  if (!(w.t_in_s < s1.t_s && w.t_out_s > s0.t_s && w.t_in_s < w.t_out_s)) return false;
  const double lo = std::max(s0.t_s, w.t_in_s);
  const double hi = std::min(s1.t_s, w.t_out_s);
  const double tau = s1.t_s - s0.t_s;
  const Eigen::Vector2d vel = (s1.rel_m - s0.rel_m) / tau;
  const double v2 = vel.squaredNorm();
  const double t_cpa = v2 > 0.0 ? s0.t_s - s0.rel_m.dot(vel) / v2 : s0.t_s;
  const double t = std::clamp(t_cpa, lo, hi);
  *t_s = t;
  if (t == s0.t_s) {
    *distance_m = s0.distance_m;
  } else if (t == s1.t_s) {
    *distance_m = s1.distance_m;
  } else {
    const Eigen::Vector2d p = s0.rel_m + vel * (t - s0.t_s);
    *distance_m = std::sqrt(p.x() * p.x() + p.y() * p.y());
  }
  return true;
}

// Entries and occupancy of one volume, segment by segment.
struct VolumeTally {
  bool any = false;
  int entries = 0;
};

// Within one straight segment the set of instants inside the volume is one interval (a
// quadratic below R^2 intersected with the vertical window). It holds some instant when an
// endpoint is inside or when the clipped minimum is below the radius; it is a new entry unless
// it starts inside. Deciding the endpoints by their samples alone means a stretch crossing a
// segment boundary is seen as one stretch from both sides.
// `below` says whether the clipped minimum is below the radius, computed only if needed.
template <typename Below>
void Tally(const Sample& s0, const Sample& s1, const Volume& v, Below below, VolumeTally* tally) {
  const bool in0 = Inside(s0, v);
  const bool some = in0 || Inside(s1, v) || below();
  if (!some) return;
  tally->any = true;
  if (!in0) ++tally->entries;
}

// Rounding between the windows of two nested volumes (m).
constexpr double kNestedSlackM = 1e-6;

// Sub-steps of an arc piece of tau seconds: (tau / n)^2 / 8 * acceleration <= tol / 2.
int ArcSubsteps(double tau_s, double acceleration_mps2) {
  if (acceleration_mps2 <= 0.0) return 1;
  const double n = std::ceil(tau_s * std::sqrt(acceleration_mps2 / (4.0 * kArcDistanceTolM)));
  if (!(n >= 1.0)) return 1;
  return n >= kMaxArcSubsteps ? kMaxArcSubsteps : static_cast<int>(n);
}

}  // namespace

FlightPathEval::FlightPathEval(const FlightPath& p) : p_(p) {
  const bool turning = p.turn_rate_deg_per_s != 0.0 && p.turn_s > 0.0;
  turn_s_ = turning ? std::min(p.turn_s, p.duration_s) : 0.0;
  w_rad_ = turning ? p.turn_rate_deg_per_s * kDegToRad : 0.0;
  psi0_rad_ = p.track_deg * kDegToRad;
  turn_end_m_ = Arc(turn_s_);
  const double track_end = p.track_deg + p.turn_rate_deg_per_s * turn_s_;
  velocity_mps_ = VelocityFromTrack(track_end, p.speed_mps);
  accelerating_ = p.accel_mps2 != 0.0 && p.accel_s > 0.0;
  if (accelerating_) {
    accel_s_ = std::min(p.accel_s, std::max(0.0, p.duration_s - turn_s_));
    direction_ = VelocityFromTrack(track_end, 1.0);
    accel_end_m_ = turn_end_m_ + direction_ * Along(accel_s_);
    end_velocity_mps_ = direction_ * p.end_speed_mps;
  }
}

FlightPathEval::FlightPathEval(const FlightPath& p, const FlightPathEval& like) {
  FlightPath same = like.p_;
  same.duration_s = p.duration_s;
  const bool turning = p.turn_rate_deg_per_s != 0.0 && p.turn_s > 0.0;
  const double turn_s = turning ? std::min(p.turn_s, p.duration_s) : 0.0;
  const bool accelerating = p.accel_mps2 != 0.0 && p.accel_s > 0.0;
  if (same == p && turn_s == like.turn_s_ &&
      (!accelerating || std::min(p.accel_s, std::max(0.0, p.duration_s - turn_s)) == like.accel_s_)) {
    // Nothing the constructor derives depends on the duration then.
    *this = like;
    p_.duration_s = p.duration_s;
  } else {
    *this = FlightPathEval(p);
  }
}

Eigen::Vector2d FlightPathEval::At(double t_s) const {
  // Pieces of a passage end where turns do: the turn's end is known already.
  if (t_s == turn_s_) return turn_end_m_;
  if (t_s < turn_s_) return Arc(t_s);
  if (!accelerating_) return turn_end_m_ + velocity_mps_ * (t_s - turn_s_);
  const double tau = t_s - turn_s_;
  if (tau <= accel_s_) return turn_end_m_ + direction_ * Along(tau);
  return accel_end_m_ + end_velocity_mps_ * (tau - accel_s_);
}

double FlightPathEval::AltAt(double t_s) const {
  return p_.alt_m + p_.vertical_speed_mps * std::min(t_s, p_.level_s);
}

double FlightPathEval::TrackAt(double t_s) const {
  return WrapDeg360(p_.track_deg + p_.turn_rate_deg_per_s * std::clamp(t_s, 0.0, turn_s_));
}

// d_east = v/w (cos psi0 - cos psi1) = 2 v/w sin(psi0 + wt/2) sin(wt/2), and likewise
// north: a chord of length v t sinc(wt/2) along the mean track psi0 + wt/2.
Eigen::Vector2d FlightPathEval::Arc(double t_s) const {
  // Every straight path and every passage starts here: the start itself, without the
  // sine and cosine of a zero-length chord (which only add +-0 to it).
  if (t_s == 0.0) return p_.start_m;
  const double half = 0.5 * w_rad_ * t_s;
  const double chord = p_.speed_mps * t_s * Sinc(half);
  const double dir = psi0_rad_ + half;
  return p_.start_m + Eigen::Vector2d(chord * std::sin(dir), chord * std::cos(dir));
}

double FlightPathEval::Along(double tau_s) const {
  return p_.speed_mps * tau_s + 0.5 * p_.accel_mps2 * tau_s * tau_s;
}

FlightPath PlanFlight(const UavState& uav, double commanded_track_deg, double yaw_rate_deg_per_s,
                      double duration_s) {
  FlightPath p;
  p.start_m = uav.position();
  p.alt_m = uav.alt_m;
  p.track_deg = uav.track_deg;
  p.speed_mps = uav.speed_mps;
  p.vertical_speed_mps = uav.vertical_speed_mps;
  p.duration_s = duration_s;
  p.end_speed_mps = uav.speed_mps;
  const double delta_deg = AngleDiffDeg(commanded_track_deg, uav.track_deg);
  if (delta_deg != 0.0) {
    p.turn_rate_deg_per_s = delta_deg > 0.0 ? yaw_rate_deg_per_s : -yaw_rate_deg_per_s;
    p.turn_s = std::min(std::abs(delta_deg) / yaw_rate_deg_per_s, duration_s);
  }
  return p;
}

FlightPath PlanFlight(const UavState& uav, const FlightCommand& command, const FlightLimits& limits,
                      double duration_s) {
  FlightPath p = PlanFlight(uav, command.track_deg, limits.yaw_rate_deg_per_s, duration_s);
  const double dv = command.speed_mps - uav.speed_mps;
  if (dv != 0.0 && limits.acceleration_mps2 > 0.0) {
    const double needed_s = std::abs(dv) / limits.acceleration_mps2;
    const double available_s = std::max(0.0, duration_s - p.turn_s);
    p.accel_mps2 = dv > 0.0 ? limits.acceleration_mps2 : -limits.acceleration_mps2;
    p.accel_s = std::min(needed_s, available_s);
    // Reached within the path: exactly the commanded speed, so the next path holds it.
    p.end_speed_mps =
        needed_s <= available_s ? command.speed_mps : uav.speed_mps + p.accel_mps2 * p.accel_s;
  }
  if (command.vertical_speed_mps) {
    const double vs = *command.vertical_speed_mps;
    p.vertical_speed_mps = vs;
    if (vs > 0.0) {
      p.level_s = uav.alt_m >= limits.band_max_m ? 0.0 : (limits.band_max_m - uav.alt_m) / vs;
    } else if (vs < 0.0) {
      p.level_s = uav.alt_m <= limits.band_min_m ? 0.0 : (limits.band_min_m - uav.alt_m) / vs;
    }
    if (p.level_s == 0.0) p.vertical_speed_mps = 0.0;
    if (p.level_s > duration_s) p.level_s = std::numeric_limits<double>::infinity();
  }
  return p;
}

Eigen::Vector2d PositionAt(const FlightPath& path, double t_s) {
  return FlightPathEval(path).At(t_s);
}

double TrackAt(const FlightPath& path, double t_s) { return FlightPathEval(path).TrackAt(t_s); }

UavState EndState(const UavState& uav, const FlightPath& path) {
  return EndState(uav, FlightPathEval(path));
}

UavState EndState(const UavState& uav, const FlightPathEval& e) {
  const FlightPath& path = e.path();
  UavState out = uav;
  const Eigen::Vector2d p = e.At(path.duration_s);
  out.east_m = p.x();
  out.north_m = p.y();
  out.alt_m = e.AltAt(path.duration_s);
  out.track_deg = e.TrackAt(path.duration_s);
  out.speed_mps = path.accel_s > 0.0 ? path.end_speed_mps : path.speed_mps;
  out.vertical_speed_mps = path.vertical_speed_mps;
  if (path.level_s <= path.duration_s) out.vertical_speed_mps = 0.0;
  return out;
}

PairPassage PassPair(const FlightPath& a, const FlightPath& b, const SeparationParams& params,
                     double exact_below_m) {
  return PassPair(FlightPathEval(a), FlightPathEval(b), params, exact_below_m);
}

PairPassage PassPair(const FlightPathEval& ea, const FlightPathEval& eb,
                     const SeparationParams& params, double exact_below_m) {
  const FlightPath& a = ea.path();
  const FlightPath& b = eb.path();
  const double dalt = b.alt_m - a.alt_m;
  const double dvs = b.vertical_speed_mps - a.vertical_speed_mps;
  Volume los{params.radius_m, params.half_height_m,
             VerticalOverlapWindow(dalt, dvs, params.half_height_m)};
  Volume nmac{params.nmac_radius_m, params.nmac_half_height_m,
              VerticalOverlapWindow(dalt, dvs, params.nmac_half_height_m)};

  PairPassage out;
  out.min_distance_m = kInf;
  const double duration = std::max(0.0, std::min(a.duration_s, b.duration_s));
  // Where each UAV is at prev's instant.
  Eigen::Vector2d at_a = ea.At(0.0), at_b = eb.At(0.0);
  Sample prev = MakeSample(ea, eb, 0.0, at_a, at_b);
  if (prev.gap_m < params.half_height_m && prev.distance_m < kInf) {
    out.min_distance_m = prev.distance_m;
  }
  VolumeTally los_tally{Inside(prev, los), 0};
  const bool nmac_inside_los = params.nmac_radius_m <= params.radius_m &&
                               params.nmac_half_height_m <= params.half_height_m;
  VolumeTally nmac_tally{Inside(prev, nmac), 0};

  // Pieces between the two turn ends; on each, every UAV is either turning or straight. Speed
  // changes and level-offs add their ends (straight flight with neither keeps the three).
  double piece_end[7] = {std::min({ea.turn_s(), eb.turn_s(), duration}),
                         std::min(std::max(ea.turn_s(), eb.turn_s()), duration), duration};
  int pieces = 3;
  const bool level_off = a.level_s < duration || b.level_s < duration;
  for (const FlightPathEval* e : {&ea, &eb}) {
    if (e->accelerating()) piece_end[pieces++] = std::min(e->accel_end_s(), duration);
    if (e->level_s() < duration) piece_end[pieces++] = e->level_s();
  }
  // Insertion sort: a handful of values, and std::sort trips -Warray-bounds on a fixed array.
  for (int i = 3; i < pieces; ++i) {
    for (int j = i; j > 0 && piece_end[j] < piece_end[j - 1]; --j) {
      std::swap(piece_end[j], piece_end[j - 1]);
    }
  }
  double piece_start = 0.0;
  double vertical_from = 0.0;  // start of the vertical phase the windows describe
  for (int piece = 0; piece < pieces; ++piece) {
    const double end = piece_end[piece];
    const double tau = end - piece_start;
    if (!(tau > 0.0)) continue;
    if (level_off && piece_start > vertical_from &&
        (ea.VerticalSpeedAt(piece_start) != ea.VerticalSpeedAt(vertical_from) ||
         eb.VerticalSpeedAt(piece_start) != eb.VerticalSpeedAt(vertical_from))) {
      // A UAV has levelled off: the gap is linear again from here, with new rates.
      vertical_from = piece_start;
      const double gap = eb.AltAt(piece_start) - ea.AltAt(piece_start);
      const double rate = eb.VerticalSpeedAt(piece_start) - ea.VerticalSpeedAt(piece_start);
      for (Volume* v : {&los, &nmac}) {
        v->vertical = VerticalOverlapWindow(gap, rate, v->half_height_m);
        v->vertical.t_in_s += piece_start;
        v->vertical.t_out_s += piece_start;
      }
    }
    double acceleration = 0.0;
    if (ea.turn_s() >= end) acceleration += ea.ArcAccelerationMps2();
    if (eb.turn_s() >= end) acceleration += eb.ArcAccelerationMps2();
    for (const FlightPathEval* e : {&ea, &eb}) {
      if (e->accelerating() && e->accel_begin_s() <= piece_start && e->accel_end_s() >= end) {
        acceleration += e->SpeedChangeMps2();
      }
    }
    int n = ArcSubsteps(tau, acceleration);
    // Where the UAVs are at the piece's end, once known.
    bool end_known = false;
    Eigen::Vector2d end_a{0.0, 0.0}, end_b{0.0, 0.0};
    if (n > 1 && exact_below_m < kInf) {
      // From the piece's ends: the distance changes at most at the summed speeds, so it stays
      // above (d0 + d1 - (v_a + v_b) tau) / 2, and so does the chord between the ends. Beyond
      // the radius and exact_below_m one chord decides the piece as well as the sub-steps.
      end_a = ea.At(end);
      end_b = eb.At(end);
      end_known = true;
      const double lower = 0.5 * (prev.distance_m + (end_b - end_a).norm() -
                                  (ea.MaxSpeedMps() + eb.MaxSpeedMps()) * tau);
      if (lower >= std::max(exact_below_m, params.radius_m)) n = 1;
    }
    // A UAV turning through the piece (pieces end where turns do) steps along its arc.
    const bool arc_a = n > 1 && ea.turn_s() >= end;
    const bool arc_b = n > 1 && eb.turn_s() >= end;
    ArcSteps steps_a, steps_b;
    if (arc_a) steps_a = ArcSteps(ea, piece_start, tau / n, at_a);
    if (arc_b) steps_b = ArcSteps(eb, piece_start, tau / n, at_b);
    for (int k = 1; k <= n; ++k) {
      // The piece's end exactly, where the next piece (and the next passage) starts.
      const double t = k == n ? end : piece_start + tau * k / n;
      if (k == n && end_known) {
        at_a = end_a;
        at_b = end_b;
      } else {
        at_a = k < n && arc_a ? steps_a.Next() : ea.At(t);
        at_b = k < n && arc_b ? steps_b.Next() : eb.At(t);
      }
      const Sample next = MakeSample(ea, eb, t, at_a, at_b);
      double d = 0.0, t_min = 0.0;
      const bool overlaps = SegmentMinimum(prev, next, los, &d, &t_min);
      if (overlaps && d < out.min_distance_m) {
        out.min_distance_m = d;
        out.t_min_s = t_min;
      }
      Tally(prev, next, los, [&] { return overlaps && d < los.radius_m; }, &los_tally);
      // The NMAC volume lies inside the LoS one, so its clipped minimum is at least the LoS
      // one's (the slack covers rounding): only a segment that comes that close is looked at.
      Tally(
          prev, next, nmac,
          [&] {
            if (nmac_inside_los && !(overlaps && d < nmac.radius_m + kNestedSlackM)) return false;
            double dn = 0.0, tn = 0.0;
            return SegmentMinimum(prev, next, nmac, &dn, &tn) && dn < nmac.radius_m;
          },
          &nmac_tally);
      prev = next;
    }
    piece_start = end;
  }
  out.los = los_tally.any;
  out.los_entries = los_tally.entries;
  out.nmac = nmac_tally.any;
  out.nmac_entries = nmac_tally.entries;
  return out;
}

}  // namespace uavcr
