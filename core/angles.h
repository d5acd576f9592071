// Heading and track conventions, in one place: degrees clockwise from north (true north in
// WGS84, grid north in a local frame), east = +x, north = +y. "Left" is counter-clockwise,
// so it decreases the track.
#ifndef UAVCR_CORE_ANGLES_H_
#define UAVCR_CORE_ANGLES_H_

#include <Eigen/Core>

namespace uavcr {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kRadToDeg = 180.0 / kPi;

// Wraps to [0, 360).
double WrapDeg360(double deg);
// Wraps to [-180, 180).
double WrapDeg180(double deg);
// Signed smallest difference to - from, in [-180, 180).
double AngleDiffDeg(double to_deg, double from_deg);

// Horizontal velocity (east, north) in m/s of a track and ground speed.
Eigen::Vector2d VelocityFromTrack(double track_deg, double speed_mps);
// Track in [0, 360) of a horizontal velocity; 0 for a zero vector.
double TrackFromVelocity(const Eigen::Vector2d& velocity_mps);

}  // namespace uavcr

#endif  // UAVCR_CORE_ANGLES_H_
