// Where a UAV is during one stretch of time as the simulator flies it (SPEC §1, §4): a turn
// toward a commanded track at the yaw-rate limit along a circular arc, then straight; a
// commanded speed is reached after the turn, at the acceleration limit, along the new track
// (the turn is flown at the speed held: turns take at most 2 s, a speed step 2 s); altitude
// changes linearly at the vertical speed, which a vertical command sets as a step and which
// levels off at the edge of the altitude band (core/action_set.h: kMaxAccelerationMps2,
// kAltitudeBandMinM / kAltitudeBandMaxM). This is the one description of motion that the
// simulator's stepping, its continuous-time separation accounting and the shield's predictor
// share, so what the shield predicts is what the simulator flies.
//
// Pure functions, no allocation, thread-safe.
#ifndef UAVCR_CORE_FLIGHT_PATH_H_
#define UAVCR_CORE_FLIGHT_PATH_H_

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "core/action_set.h"
#include "core/cpa.h"
#include "core/params.h"
#include "core/traffic.h"

namespace uavcr {

// One UAV's motion over [0, duration_s] from its state at t = 0: for turn_s seconds it turns
// at turn_rate_deg_per_s (signed: positive = clockwise = increasing track), then it flies
// straight on the track reached. turn_s may be 0 (straight all along) and is never longer
// than duration_s. From turn_s on, for accel_s seconds, the speed changes at accel_mps2
// (signed) from speed_mps to end_speed_mps; after that it holds end_speed_mps. The vertical
// speed holds until level_s, then is 0 (+infinity: never levels off).
struct FlightPath {
  Eigen::Vector2d start_m{0.0, 0.0};  // east, north at t = 0 (local frame)
  double alt_m = 0.0;
  double track_deg = 0.0;  // at t = 0
  double speed_mps = 0.0;
  double vertical_speed_mps = 0.0;
  double turn_rate_deg_per_s = 0.0;
  double turn_s = 0.0;
  double duration_s = 0.0;
  double accel_mps2 = 0.0;
  double accel_s = 0.0;
  double end_speed_mps = 0.0;  // speed_mps when accel_s is 0
  double level_s = std::numeric_limits<double>::infinity();

  bool operator==(const FlightPath&) const = default;
};

// What a UAV is commanded to fly (core/action_set.h's ActionCommand, as the simulator holds
// it): a track, a speed, and a vertical speed when a vertical action set it (unset: keep the
// state's vertical speed, outside the band's control).
struct FlightCommand {
  double track_deg = 0.0;
  double speed_mps = 0.0;
  std::optional<double> vertical_speed_mps;

  bool operator==(const FlightCommand&) const = default;
};

// The limits commands are flown at.
struct FlightLimits {
  double yaw_rate_deg_per_s = kMaxYawRateDegPerS;
  double acceleration_mps2 = kMaxAccelerationMps2;
  double band_min_m = kAltitudeBandMinM;
  double band_max_m = kAltitudeBandMaxM;
};

// The path `uav` flies over duration_s when commanded to commanded_track_deg with the given
// yaw-rate limit (deg/s, > 0): the shorter way round, as Simulator::Step flies it.
FlightPath PlanFlight(const UavState& uav, double commanded_track_deg, double yaw_rate_deg_per_s,
                      double duration_s);
// The general form: the track as above; the speed from uav.speed_mps toward command.speed_mps
// at limits.acceleration_mps2 once the turn is over; with a vertical command, that vertical
// speed from t = 0, levelling off where the altitude would leave the band (a UAV at or beyond
// an edge moving further out stays level; one outside moving in flies on to the far edge).
// With command {track, uav.speed_mps, unset} it is the form above, field for field.
FlightPath PlanFlight(const UavState& uav, const FlightCommand& command, const FlightLimits& limits,
                      double duration_s);

// A path with the trigonometry of its turn done once, for a path looked at many times (the
// shield's plans, each against many others). Every function below evaluates a FlightPath
// through one of these, so a FlightPathEval gives the same numbers, bit for bit.
class FlightPathEval {
 public:
  FlightPathEval() : FlightPathEval(FlightPath{}) {}
  explicit FlightPathEval(const FlightPath& path);
  // The same, its trigonometry taken from `like` when `like` evaluates the same flight over
  // another duration (every field but duration_s equal, the turn and any speed change ending
  // within both): a plan's long tail and its first decision interval, say.
  FlightPathEval(const FlightPath& path, const FlightPathEval& like);

  const FlightPath& path() const { return p_; }
  // PositionAt, TrackAt below; the altitude at t.
  Eigen::Vector2d At(double t_s) const;
  double TrackAt(double t_s) const;
  double AltAt(double t_s) const;

  double turn_s() const { return turn_s_; }
  // The turn rate (rad/s, 0 when straight) and the track at t = 0 (rad).
  double turn_rate_rad_per_s() const { return w_rad_; }
  double track_rad_at_start() const { return psi0_rad_; }
  double MaxSpeedMps() const { return std::max(p_.speed_mps, p_.end_speed_mps); }
  // Magnitude of the acceleration on the arc, v |w| (m/s^2); 0 when straight.
  double ArcAccelerationMps2() const { return p_.speed_mps * std::abs(w_rad_); }
  // The speed change's window [accel_begin_s, accel_end_s] and its acceleration (m/s^2).
  bool accelerating() const { return accelerating_; }
  double accel_begin_s() const { return turn_s_; }
  double accel_end_s() const { return turn_s_ + accel_s_; }
  double SpeedChangeMps2() const { return std::abs(p_.accel_mps2); }
  double level_s() const { return p_.level_s; }
  double VerticalSpeedAt(double t_s) const {
    return t_s < p_.level_s ? p_.vertical_speed_mps : 0.0;
  }

 private:
  Eigen::Vector2d Arc(double t_s) const;
  // Distance along the track tau seconds into the speed change.
  double Along(double tau_s) const;

  FlightPath p_;
  double turn_s_ = 0.0;
  double w_rad_ = 0.0;
  double psi0_rad_ = 0.0;
  Eigen::Vector2d turn_end_m_{0.0, 0.0};
  Eigen::Vector2d velocity_mps_{0.0, 0.0};
  bool accelerating_ = false;
  double accel_s_ = 0.0;
  Eigen::Vector2d direction_{0.0, 0.0};
  Eigen::Vector2d accel_end_m_{0.0, 0.0};
  Eigen::Vector2d end_velocity_mps_{0.0, 0.0};
};

// Position and track at time t in [0, duration_s] (exact on the arc, in the closed form
// d_east = v/w (cos psi0 - cos psi1), d_north = v/w (sin psi1 - sin psi0), evaluated as a
// chord so that short arcs lose no digits). PositionAt(path, 0) is start_m exactly. Track in
// [0, 360). A turn_rate_deg_per_s of 0 or a turn_s of 0 is straight flight.
Eigen::Vector2d PositionAt(const FlightPath& path, double t_s);
double TrackAt(const FlightPath& path, double t_s);
// The state at the end of the path (position, track, altitude, speed, vertical speed; the
// rest copied from `uav`). A speed change or level-off completed within the path lands on its
// target exactly.
// Its position is PositionAt(path, duration_s) bit for bit, so the next stretch starts where
// this one's accounting ended.
UavState EndState(const UavState& uav, const FlightPath& path);
UavState EndState(const UavState& uav, const FlightPathEval& path);

// Two paths flown over the same [0, duration] (the shorter of the two durations).
struct PairPassage {
  // Smallest horizontal distance at any instant at which the pair overlaps vertically
  // (|alt gap| < half_height_m); +infinity when it never overlaps vertically.
  double min_distance_m = 0.0;
  double t_min_s = 0.0;  // when that minimum is reached
  // Inside the LoS volume (distance < radius_m and gap < half_height_m) at some instant of
  // [0, duration]; likewise for the NMAC volume.
  bool los = false;
  bool nmac = false;
  // Stretches of LoS (NMAC) that begin after t = 0: a pair inside at t = 0 and staying in has
  // none (it entered before), a pair entering and leaving inside the passage has one. So
  // summing these over consecutive passages, plus the pairs inside at the very start, counts
  // every entry once. los == (los_entries > 0 || inside at t = 0); likewise for NMAC.
  int los_entries = 0;
  int nmac_entries = 0;

  bool operator==(const PairPassage&) const = default;
};

// Exact on straight pieces (closed-form CPA per pair of straight pieces, clipped to the
// vertical-overlap window of core/cpa.h's VerticalOverlapWindow). While either UAV is on an
// arc, not exact but sub-stepped: each arc piece is cut into n equal sub-steps and the
// relative motion is taken as straight within each (its chord; the positions at the
// sub-steps come from rotating the turn's radius vector, which differs from PositionAt by
// rounding only). Linear interpolation of a
// path with acceleration of magnitude v |w| errs by at most tau^2/8 * max |acceleration| over a
// sub-step of tau seconds, so the relative path errs by at most
// tau^2/8 * (v_a |w_a| + v_b |w_b|); n is the smallest that keeps this below
// kArcDistanceTolM / 2, and the minimum distance and the LoS/NMAC flags are decided on the
// sub-stepped path (a pass grazing the boundary by less than the bound during a turn may go
// either way). Every UAV of the paper (15 m/s, 90 deg/s) needs at most 16 sub-steps in a 1 s
// arc. A piece on which a UAV changes speed is sub-stepped the same way, its acceleration
// |accel_mps2| added to the bound. Pieces also end where a UAV levels off, so the vertical
// overlap window is exact on each. n is capped at kMaxArcSubsteps, beyond which ((v_a |w_a| + v_b
// |w_b|) tau^2 above about 2e11 m, far from any aircraft) the bound no longer holds. Durations must
// be finite and >= 0; with a duration of 0 only t = 0 is looked at. Non-finite positions give no
// LoS and an infinite minimum. Symmetric: PassPair(a, b, p) == PassPair(b, a, p), bit for bit.
//
// exact_below_m, for callers that need the minimum only where it is small (the shield ranks
// separations capped): a sub-stepped piece whose ends and the speeds keep the pair at least
// max(exact_below_m, radius) apart throughout is taken as one chord. The flags and entries are
// the same as without it, and so are min_distance_m and t_min_s whenever min_distance_m <
// exact_below_m; otherwise min_distance_m is still at least exact_below_m.
PairPassage PassPair(const FlightPath& a, const FlightPath& b, const SeparationParams& params,
                     double exact_below_m = std::numeric_limits<double>::infinity());
PairPassage PassPair(const FlightPathEval& a, const FlightPathEval& b,
                     const SeparationParams& params,
                     double exact_below_m = std::numeric_limits<double>::infinity());

// Error bound of PassPair's minimum distance while either UAV is on an arc.
inline constexpr double kArcDistanceTolM = 0.05;
inline constexpr int kMaxArcSubsteps = 1 << 20;

}  // namespace uavcr

#endif  // UAVCR_CORE_FLIGHT_PATH_H_
