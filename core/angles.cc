#include "core/angles.h"

#include <cmath>

namespace uavcr {

double WrapDeg360(double deg) {
  // Within one turn either way fmod (which is exact) returns deg itself: skip the call, hot
  // in every flight path and plan.
  double w = deg > -360.0 && deg < 360.0 ? deg : std::fmod(deg, 360.0);
  if (w < 0.0) w += 360.0;
  // fmod of a tiny negative number plus 360 can round to exactly 360.
  return w >= 360.0 ? 0.0 : w;
}

double WrapDeg180(double deg) { return WrapDeg360(deg + 180.0) - 180.0; }

double AngleDiffDeg(double to_deg, double from_deg) { return WrapDeg180(to_deg - from_deg); }

Eigen::Vector2d VelocityFromTrack(double track_deg, double speed_mps) {
  const double t = track_deg * kDegToRad;
  return {speed_mps * std::sin(t), speed_mps * std::cos(t)};
}

double TrackFromVelocity(const Eigen::Vector2d& velocity_mps) {
  if (velocity_mps.x() == 0.0 && velocity_mps.y() == 0.0) return 0.0;
  return WrapDeg360(std::atan2(velocity_mps.x(), velocity_mps.y()) * kRadToDeg);
}

}  // namespace uavcr
