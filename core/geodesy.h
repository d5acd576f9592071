// WGS84 geodetic coordinates <-> a local east-north frame around a reference point.
//
// The local frame is the orthographic projection of the ellipsoid surface onto the tangent
// plane at the reference point (exact ECEF -> ENU rotation of the point's foot on the
// ellipsoid), with the altitude kept as given. Distances between nearby points are exact to
// second order in (distance from the reference / Earth radius): at 20 km from the reference
// a 240 m separation is off by about a millimetre, at 100 km by about 3 cm.
//
// Tracks are converted with the local north at the point itself, so meridian convergence far
// from the reference (large near the poles) is taken into account.
//
// ToGeo inverts ToLocal exactly (to ~1e-13 deg): it intersects the line through the local
// point along the reference's up axis with the ellipsoid (the root nearer the tangent plane)
// and converts that foot from ECEF by Bowring's start and a fixed-point iteration. Longitude
// wraps naturally, so frames across the antimeridian work; results are in [-180, 180].
// Meant for points within a few hundred km of the reference; a local point farther than the
// tangent plane's horizon (about an Earth radius) has no foot, and the result is finite but
// approximate.
// At the geographic poles east and north are undefined: a frame or a track at exactly
// +-90 deg latitude takes them from the given longitude (consistent, but arbitrary).
//
// Thread safety: LocalFrame is immutable after construction.
#ifndef UAVCR_CORE_GEODESY_H_
#define UAVCR_CORE_GEODESY_H_

#include <Eigen/Core>

namespace uavcr {

// WGS84 ellipsoid.
inline constexpr double kWgs84A = 6378137.0;
inline constexpr double kWgs84F = 1.0 / 298.257223563;

struct GeoPoint {
  double lat_deg = 0.0;  // WGS84 latitude, [-90, 90]
  double lon_deg = 0.0;  // WGS84 longitude, any value (wrapped internally)
  double alt_m = 0.0;    // altitude; the frame keeps it as is
};

struct LocalPoint {
  double east_m = 0.0;
  double north_m = 0.0;
  double alt_m = 0.0;
};

// Earth-centred, earth-fixed coordinates of a geodetic point, metres.
Eigen::Vector3d GeoToEcef(const GeoPoint& p);
GeoPoint EcefToGeo(const Eigen::Vector3d& ecef);

class LocalFrame {
 public:
  explicit LocalFrame(const GeoPoint& origin);

  const GeoPoint& origin() const { return origin_; }

  LocalPoint ToLocal(const GeoPoint& p) const;
  GeoPoint ToGeo(const LocalPoint& p) const;

  // True track at geodetic point `at` -> track in the frame's grid, and back.
  double TrackToLocal(const GeoPoint& at, double true_track_deg) const;
  double TrackToTrue(const GeoPoint& at, double local_track_deg) const;

 private:
  GeoPoint origin_;
  Eigen::Vector3d origin_ecef_;  // foot of the origin on the ellipsoid
  Eigen::Matrix3d ecef_to_enu_;  // rows: east, north, up unit vectors at the origin
};

// Geodesic (ellipsoidal) distance and initial azimuth between two points on WGS84 by
// Vincenty's inverse formula; used as the independent reference for the projection.
// Returns false when the iteration does not converge (near-antipodal points).
bool VincentyInverse(const GeoPoint& a, const GeoPoint& b, double* distance_m, double* azimuth_deg);
// Vincenty's direct formula: the point at `distance_m` along initial azimuth from `a`.
GeoPoint VincentyDirect(const GeoPoint& a, double azimuth_deg, double distance_m);

}  // namespace uavcr

#endif  // UAVCR_CORE_GEODESY_H_
