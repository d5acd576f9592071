#include "core/geodesy.h"

#include <Eigen/Dense>
#include <cmath>

#include "core/angles.h"

namespace uavcr {
namespace {

constexpr double kB = kWgs84A * (1.0 - kWgs84F);   // semi-minor axis
constexpr double kE2 = kWgs84F * (2.0 - kWgs84F);  // first eccentricity squared
constexpr double kEp2 = kE2 / (1.0 - kE2);         // second eccentricity squared

// East, north and up unit vectors (ECEF) at a geodetic latitude/longitude, as matrix rows.
Eigen::Matrix3d EnuRows(double lat_deg, double lon_deg) {
  const double lat = lat_deg * kDegToRad;
  const double lon = lon_deg * kDegToRad;
  const double sl = std::sin(lat), cl = std::cos(lat);
  const double so = std::sin(lon), co = std::cos(lon);
  Eigen::Matrix3d m;
  m << -so, co, 0.0,           //
      -sl * co, -sl * so, cl,  //
      cl * co, cl * so, sl;
  return m;
}

}  // namespace

Eigen::Vector3d GeoToEcef(const GeoPoint& p) {
  const double lat = p.lat_deg * kDegToRad;
  const double lon = p.lon_deg * kDegToRad;
  const double sl = std::sin(lat), cl = std::cos(lat);
  const double n = kWgs84A / std::sqrt(1.0 - kE2 * sl * sl);
  return {(n + p.alt_m) * cl * std::cos(lon), (n + p.alt_m) * cl * std::sin(lon),
          (n * (1.0 - kE2) + p.alt_m) * sl};
}

GeoPoint EcefToGeo(const Eigen::Vector3d& ecef) {
  const double x = ecef.x(), y = ecef.y(), z = ecef.z();
  const double p = std::hypot(x, y);
  GeoPoint g;
  g.lon_deg = (x == 0.0 && y == 0.0) ? 0.0 : std::atan2(y, x) * kRadToDeg;
  if (p == 0.0) {  // on the polar axis
    g.lat_deg = z >= 0.0 ? 90.0 : -90.0;
    g.alt_m = std::abs(z) - kB;
    return g;
  }
  // Bowring's (1976) starting value, then the fixed-point iteration
  // lat = atan2(z + e^2 N(lat) sin(lat), p), which is exact at its fixed point and contracts by
  // about e^2 per step near the surface; a few steps reach machine precision.
  const double beta0 = std::atan2(z * kWgs84A, p * kB);
  double lat = std::atan2(z + kEp2 * kB * std::pow(std::sin(beta0), 3),
                          p - kE2 * kWgs84A * std::pow(std::cos(beta0), 3));
  for (int i = 0; i < 8; ++i) {
    const double s = std::sin(lat);
    const double n = kWgs84A / std::sqrt(1.0 - kE2 * s * s);
    const double next = std::atan2(z + kE2 * n * s, p);
    const bool done = std::abs(next - lat) < 1e-15;
    lat = next;
    if (done) break;
  }
  const double s = std::sin(lat), c = std::cos(lat);
  const double n = kWgs84A / std::sqrt(1.0 - kE2 * s * s);
  g.lat_deg = lat * kRadToDeg;
  // Valid at every latitude (no division by cos(lat)).
  g.alt_m = p * c + z * s - kWgs84A * kWgs84A / n;
  return g;
}

LocalFrame::LocalFrame(const GeoPoint& origin) : origin_(origin) {
  origin_ecef_ = GeoToEcef({origin.lat_deg, origin.lon_deg, 0.0});
  ecef_to_enu_ = EnuRows(origin.lat_deg, origin.lon_deg);
}

LocalPoint LocalFrame::ToLocal(const GeoPoint& p) const {
  const Eigen::Vector3d enu =
      ecef_to_enu_ * (GeoToEcef({p.lat_deg, p.lon_deg, 0.0}) - origin_ecef_);
  return {enu.x(), enu.y(), p.alt_m};
}

GeoPoint LocalFrame::ToGeo(const LocalPoint& p) const {
  // The foot X = O + e E + n N + u U lies on the ellipsoid x^2/a^2 + y^2/a^2 + z^2/b^2 = 1.
  // With the metric D = diag(1/a^2, 1/a^2, 1/b^2) and P = O + e E + n N this is the quadratic
  // (U'DU) u^2 + 2 (P'DU) u + (P'DP - 1) = 0; the root near the tangent plane has small |u|.
  const Eigen::Vector3d e_axis = ecef_to_enu_.row(0).transpose();
  const Eigen::Vector3d n_axis = ecef_to_enu_.row(1).transpose();
  const Eigen::Vector3d u_axis = ecef_to_enu_.row(2).transpose();
  const Eigen::Vector3d w(1.0 / (kWgs84A * kWgs84A), 1.0 / (kWgs84A * kWgs84A), 1.0 / (kB * kB));
  // P - O is small compared with O: evaluate P'DP - 1 as (O'DO - 1) + 2 O'D d + d'D d with
  // O'DO - 1 == 0 up to rounding, which keeps the constant term free of cancellation.
  const Eigen::Vector3d d = p.east_m * e_axis + p.north_m * n_axis;
  const Eigen::Vector3d od = w.cwiseProduct(origin_ecef_);
  const double qa = u_axis.dot(w.cwiseProduct(u_axis));
  const double qb = 2.0 * (od.dot(u_axis) + d.dot(w.cwiseProduct(u_axis)));
  const double qc = 2.0 * od.dot(d) + d.dot(w.cwiseProduct(d));
  const double disc = std::max(0.0, qb * qb - 4.0 * qa * qc);
  // qb > 0 (the up axis points out of the ellipsoid): the small root in the stable form.
  const double u = -2.0 * qc / (qb + std::sqrt(disc));
  GeoPoint g = EcefToGeo(origin_ecef_ + d + u * u_axis);
  g.alt_m = p.alt_m;
  return g;
}

namespace {

// Local (frame-grid) components of the true east and north unit vectors at `at`, as the
// columns of a 2x2 matrix: local velocity = M * (v_east, v_north).
Eigen::Matrix2d TangentToFrame(const Eigen::Matrix3d& ecef_to_enu, const GeoPoint& at) {
  const Eigen::Matrix3d at_rows = EnuRows(at.lat_deg, at.lon_deg);
  const Eigen::Matrix<double, 2, 3> frame = ecef_to_enu.topRows<2>();
  Eigen::Matrix2d m;
  m.col(0) = frame * at_rows.row(0).transpose();
  m.col(1) = frame * at_rows.row(1).transpose();
  return m;
}

}  // namespace

double LocalFrame::TrackToLocal(const GeoPoint& at, double true_track_deg) const {
  const Eigen::Vector2d v = VelocityFromTrack(true_track_deg, 1.0);
  return TrackFromVelocity(TangentToFrame(ecef_to_enu_, at) * v);
}

double LocalFrame::TrackToTrue(const GeoPoint& at, double local_track_deg) const {
  const Eigen::Vector2d v = VelocityFromTrack(local_track_deg, 1.0);
  return TrackFromVelocity(TangentToFrame(ecef_to_enu_, at).inverse() * v);
}

// Vincenty, T. (1975), "Direct and inverse solutions of geodesics on the ellipsoid with
// application of nested equations", Survey Review 23(176), equations as numbered there.
bool VincentyInverse(const GeoPoint& a, const GeoPoint& b, double* distance_m,
                     double* azimuth_deg) {
  const double f = kWgs84F;
  const double u1 = std::atan((1.0 - f) * std::tan(a.lat_deg * kDegToRad));
  const double u2 = std::atan((1.0 - f) * std::tan(b.lat_deg * kDegToRad));
  const double l = WrapDeg180(b.lon_deg - a.lon_deg) * kDegToRad;
  const double su1 = std::sin(u1), cu1 = std::cos(u1);
  const double su2 = std::sin(u2), cu2 = std::cos(u2);
  double lambda = l;
  double sin_sigma = 0.0, cos_sigma = 1.0, sigma = 0.0, cos2_alpha = 1.0, cos_2sm = 0.0;
  bool converged = false;
  for (int iter = 0; iter < 200; ++iter) {
    const double sl = std::sin(lambda), cl = std::cos(lambda);
    sin_sigma = std::hypot(cu2 * sl, cu1 * su2 - su1 * cu2 * cl);  // (14)
    if (sin_sigma == 0.0) {                                        // coincident points
      if (distance_m) *distance_m = 0.0;
      if (azimuth_deg) *azimuth_deg = 0.0;
      return true;
    }
    cos_sigma = su1 * su2 + cu1 * cu2 * cl;               // (15)
    sigma = std::atan2(sin_sigma, cos_sigma);             // (16)
    const double sin_alpha = cu1 * cu2 * sl / sin_sigma;  // (17)
    cos2_alpha = 1.0 - sin_alpha * sin_alpha;
    // (18); on the equator cos^2(alpha) = 0 and the term drops out.
    cos_2sm = cos2_alpha != 0.0 ? cos_sigma - 2.0 * su1 * su2 / cos2_alpha : 0.0;
    const double c = f / 16.0 * cos2_alpha * (4.0 + f * (4.0 - 3.0 * cos2_alpha));  // (10)
    const double prev = lambda;
    lambda = l + (1.0 - c) * f * sin_alpha *
                     (sigma +
                      c * sin_sigma * (cos_2sm + c * cos_sigma * (-1.0 + 2.0 * cos_2sm * cos_2sm)));
    if (std::abs(lambda - prev) < 1e-12) {
      converged = true;
      break;
    }
  }
  if (!converged) return false;
  const double uu = cos2_alpha * (kWgs84A * kWgs84A - kB * kB) / (kB * kB);
  const double aa =
      1.0 + uu / 16384.0 * (4096.0 + uu * (-768.0 + uu * (320.0 - 175.0 * uu)));      // (3)
  const double bb = uu / 1024.0 * (256.0 + uu * (-128.0 + uu * (74.0 - 47.0 * uu)));  // (4)
  const double dsigma = bb * sin_sigma *
                        (cos_2sm + bb / 4.0 *
                                       (cos_sigma * (-1.0 + 2.0 * cos_2sm * cos_2sm) -
                                        bb / 6.0 * cos_2sm * (-3.0 + 4.0 * sin_sigma * sin_sigma) *
                                            (-3.0 + 4.0 * cos_2sm * cos_2sm)));  // (6)
  if (distance_m) *distance_m = kB * aa * (sigma - dsigma);                      // (19)
  if (azimuth_deg) {
    const double sl = std::sin(lambda), cl = std::cos(lambda);
    *azimuth_deg = WrapDeg360(std::atan2(cu2 * sl, cu1 * su2 - su1 * cu2 * cl) * kRadToDeg);
  }
  return true;
}

GeoPoint VincentyDirect(const GeoPoint& a, double azimuth_deg, double distance_m) {
  const double f = kWgs84F;
  const double alpha1 = azimuth_deg * kDegToRad;
  const double sa1 = std::sin(alpha1), ca1 = std::cos(alpha1);
  const double tu1 = (1.0 - f) * std::tan(a.lat_deg * kDegToRad);
  const double cu1 = 1.0 / std::sqrt(1.0 + tu1 * tu1), su1 = tu1 * cu1;
  const double sigma1 = std::atan2(tu1, ca1);  // (1)
  const double sin_alpha = cu1 * sa1;          // (2)
  const double cos2_alpha = 1.0 - sin_alpha * sin_alpha;
  const double uu = cos2_alpha * (kWgs84A * kWgs84A - kB * kB) / (kB * kB);
  const double aa = 1.0 + uu / 16384.0 * (4096.0 + uu * (-768.0 + uu * (320.0 - 175.0 * uu)));
  const double bb = uu / 1024.0 * (256.0 + uu * (-128.0 + uu * (74.0 - 47.0 * uu)));
  double sigma = distance_m / (kB * aa);
  double sin_sigma = 0.0, cos_sigma = 1.0, cos_2sm = 1.0;
  for (int iter = 0; iter < 200; ++iter) {
    cos_2sm = std::cos(2.0 * sigma1 + sigma);  // (5)
    sin_sigma = std::sin(sigma);
    cos_sigma = std::cos(sigma);
    const double dsigma =
        bb * sin_sigma *
        (cos_2sm + bb / 4.0 *
                       (cos_sigma * (-1.0 + 2.0 * cos_2sm * cos_2sm) -
                        bb / 6.0 * cos_2sm * (-3.0 + 4.0 * sin_sigma * sin_sigma) *
                            (-3.0 + 4.0 * cos_2sm * cos_2sm)));  // (6)
    const double prev = sigma;
    sigma = distance_m / (kB * aa) + dsigma;  // (7)
    if (std::abs(sigma - prev) < 1e-12) break;
  }
  cos_2sm = std::cos(2.0 * sigma1 + sigma);
  sin_sigma = std::sin(sigma);
  cos_sigma = std::cos(sigma);
  const double tmp = su1 * sin_sigma - cu1 * cos_sigma * ca1;
  const double lat = std::atan2(su1 * cos_sigma + cu1 * sin_sigma * ca1,
                                (1.0 - f) * std::hypot(sin_alpha, tmp));  // (8)
  const double lambda =
      std::atan2(sin_sigma * sa1, cu1 * cos_sigma - su1 * sin_sigma * ca1);       // (9)
  const double c = f / 16.0 * cos2_alpha * (4.0 + f * (4.0 - 3.0 * cos2_alpha));  // (10)
  const double l =
      lambda -
      (1.0 - c) * f * sin_alpha *
          (sigma +
           c * sin_sigma * (cos_2sm + c * cos_sigma * (-1.0 + 2.0 * cos_2sm * cos_2sm)));  // (11)
  GeoPoint out;
  out.lat_deg = lat * kRadToDeg;
  out.lon_deg = WrapDeg180(a.lon_deg + l * kRadToDeg);
  out.alt_m = a.alt_m;
  return out;
}

}  // namespace uavcr
