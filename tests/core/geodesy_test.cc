#include "core/geodesy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "core/angles.h"

namespace uavcr {
namespace {

double Dms(int deg, int min, double sec) {
  const double v = std::abs(deg) + min / 60.0 + sec / 3600.0;
  return deg < 0 ? -v : v;
}

double LonDiffDeg(double a, double b) { return std::abs(AngleDiffDeg(a, b)); }

// Origins that exercise the frame: mid-latitudes both hemispheres, 69N, the equator, both
// sides of the antimeridian, high south, and 5.5 km from the north pole (points beyond it).
std::vector<GeoPoint> Origins() {
  return {{41.4, 2.15, 0.0},    {-33.87, 151.21, 0.0}, {69.65, 18.96, 0.0},   {0.0, 0.0, 0.0},
          {0.0, 180.0, 0.0},    {0.01, -179.995, 0.0}, {-0.02, 179.999, 0.0}, {51.5, -0.12, 0.0},
          {-75.0, 123.0, 0.0},  {85.0, -45.0, 0.0},    {89.95, 10.0, 0.0},    {69.0, 179.98, 0.0},
          {-69.0, -179.98, 0.0}};
}

// --- Vincenty against published values ----------------------------------------------

// Geoscience Australia's worked example (Flinders Peak -> Buninyong, GRS80; WGS84 differs
// from GRS80 by 1e-10 in flattening, well under a millimetre here).
TEST(VincentyTest, FlindersPeakToBuninyongMatchesPublishedSolution) {
  const GeoPoint flinders{Dms(-37, 57, 3.72030), Dms(144, 25, 29.52440), 0.0};
  const GeoPoint buninyong{Dms(-37, 39, 10.15610), Dms(143, 55, 35.38390), 0.0};
  double s = 0.0, az = 0.0;
  ASSERT_TRUE(VincentyInverse(flinders, buninyong, &s, &az));
  EXPECT_NEAR(s, 54972.271, 0.002);
  EXPECT_NEAR(az, Dms(306, 52, 5.37), 0.02 / 3600.0);
  double s_back = 0.0, az_back = 0.0;
  ASSERT_TRUE(VincentyInverse(buninyong, flinders, &s_back, &az_back));
  EXPECT_NEAR(s_back, 54972.271, 0.002);
  EXPECT_NEAR(az_back, Dms(127, 10, 25.07), 0.02 / 3600.0);

  const GeoPoint direct = VincentyDirect(flinders, Dms(306, 52, 5.37), 54972.271);
  EXPECT_NEAR(direct.lat_deg, buninyong.lat_deg, 1e-7);
  EXPECT_NEAR(direct.lon_deg, buninyong.lon_deg, 1e-7);
}

TEST(VincentyTest, QuarterMeridianAndEquatorialDegree) {
  double s = 0.0, az = 0.0;
  // WGS84 meridian quadrant: 10,001,965.729 m.
  ASSERT_TRUE(VincentyInverse({0.0, 0.0, 0.0}, {90.0, 0.0, 0.0}, &s, &az));
  EXPECT_NEAR(s, 10001965.729, 0.001);
  EXPECT_NEAR(az, 0.0, 1e-9);
  // Along the equator the geodesic is the equator itself: a * dlon.
  ASSERT_TRUE(VincentyInverse({0.0, 10.0, 0.0}, {0.0, 11.0, 0.0}, &s, &az));
  EXPECT_NEAR(s, kWgs84A * kDegToRad, 1e-6);
  EXPECT_NEAR(az, 90.0, 1e-9);
  // Across the antimeridian, westward.
  ASSERT_TRUE(VincentyInverse({0.0, -179.5, 0.0}, {0.0, 179.5, 0.0}, &s, &az));
  EXPECT_NEAR(s, kWgs84A * kDegToRad, 1e-6);
  EXPECT_NEAR(az, 270.0, 1e-9);
}

TEST(VincentyTest, CoincidentPointsHaveZeroDistance) {
  double s = -1.0, az = -1.0;
  ASSERT_TRUE(VincentyInverse({12.0, 34.0, 0.0}, {12.0, 34.0, 0.0}, &s, &az));
  EXPECT_EQ(s, 0.0);
}

TEST(VincentyTest, NearlyAntipodalPointsReportNoConvergence) {
  double s = 0.0, az = 0.0;
  EXPECT_FALSE(VincentyInverse({0.0, 0.0, 0.0}, {0.5, 179.7, 0.0}, &s, &az));
}

TEST(VincentyTest, DirectThenInverseRoundTrips) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> lat(-80.0, 80.0), lon(-180.0, 180.0), azd(0.0, 360.0),
      dist(1.0, 2.0e6);
  for (int k = 0; k < 500; ++k) {
    const GeoPoint a{lat(rng), lon(rng), 0.0};
    const double az = azd(rng), d = dist(rng);
    const GeoPoint b = VincentyDirect(a, az, d);
    double s = 0.0, az_back = 0.0;
    ASSERT_TRUE(VincentyInverse(a, b, &s, &az_back));
    EXPECT_NEAR(s, d, 1e-4) << k;
    EXPECT_NEAR(AngleDiffDeg(az_back, az), 0.0, 1e-8) << k;
  }
}

// --- ECEF --------------------------------------------------------------------------------

TEST(EcefTest, GeodeticRoundTripIncludingPolesAndAltitudes) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> lat(-90.0, 90.0), lon(-180.0, 180.0), alt(-500.0, 50000.0);
  std::vector<GeoPoint> points = {{90.0, 0.0, 100.0},
                                  {-90.0, 0.0, -20.0},
                                  {0.0, 180.0, 0.0},
                                  {89.9999999, 33.0, 10.0},
                                  {45.0, -90.0, 1e5}};
  for (int k = 0; k < 2000; ++k) points.push_back({lat(rng), lon(rng), alt(rng)});
  for (const GeoPoint& p : points) {
    const GeoPoint q = EcefToGeo(GeoToEcef(p));
    EXPECT_NEAR(q.lat_deg, p.lat_deg, 1e-11);
    if (std::abs(p.lat_deg) < 89.99999) {
      EXPECT_LT(LonDiffDeg(q.lon_deg, p.lon_deg), 1e-11);
    }
    EXPECT_NEAR(q.alt_m, p.alt_m, 1e-6);
  }
}

TEST(EcefTest, KnownCartesianValues) {
  const Eigen::Vector3d eq = GeoToEcef({0.0, 0.0, 0.0});
  EXPECT_NEAR(eq.x(), kWgs84A, 1e-9);
  EXPECT_NEAR(eq.y(), 0.0, 1e-9);
  const Eigen::Vector3d np = GeoToEcef({90.0, 0.0, 0.0});
  EXPECT_NEAR(np.z(), kWgs84A * (1.0 - kWgs84F), 1e-6);  // semi-minor axis 6356752.314 m
  EXPECT_NEAR(np.z(), 6356752.314245, 1e-5);
}

// --- Local frame -------------------------------------------------------------------------

TEST(LocalFrameTest, OriginMapsToZeroAndAltitudeIsKept) {
  for (const GeoPoint& o : Origins()) {
    const LocalFrame frame(o);
    const LocalPoint p = frame.ToLocal({o.lat_deg, o.lon_deg, 87.5});
    EXPECT_NEAR(p.east_m, 0.0, 1e-9);
    EXPECT_NEAR(p.north_m, 0.0, 1e-9);
    EXPECT_EQ(p.alt_m, 87.5);
  }
}

TEST(LocalFrameTest, GeoLocalGeoRoundTripWithin50Km) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> azd(0.0, 360.0), dist(0.0, 50000.0), alt(-100.0, 3000.0);
  for (const GeoPoint& o : Origins()) {
    const LocalFrame frame(o);
    for (int k = 0; k < 300; ++k) {
      GeoPoint p = VincentyDirect(o, azd(rng), dist(rng));
      p.alt_m = alt(rng);
      const LocalPoint l = frame.ToLocal(p);
      const GeoPoint q = frame.ToGeo(l);
      EXPECT_NEAR(q.lat_deg, p.lat_deg, 1e-9) << o.lat_deg << "," << o.lon_deg;
      EXPECT_LT(LonDiffDeg(q.lon_deg, p.lon_deg), 1e-9) << o.lat_deg << "," << o.lon_deg;
      EXPECT_EQ(q.alt_m, p.alt_m);
      // And the other way round, in metres.
      const LocalPoint l2 = frame.ToLocal(q);
      EXPECT_NEAR(l2.east_m, l.east_m, 1e-6);
      EXPECT_NEAR(l2.north_m, l.north_m, 1e-6);
    }
  }
}

TEST(LocalFrameTest, LocalGeoLocalRoundTripOnAGrid) {
  for (const GeoPoint& o : Origins()) {
    const LocalFrame frame(o);
    for (double e = -50000.0; e <= 50000.0; e += 12500.0) {
      for (double n = -50000.0; n <= 50000.0; n += 12500.0) {
        const LocalPoint l = frame.ToLocal(frame.ToGeo({e, n, 10.0}));
        EXPECT_NEAR(l.east_m, e, 1e-6);
        EXPECT_NEAR(l.north_m, n, 1e-6);
        EXPECT_EQ(l.alt_m, 10.0);
      }
    }
  }
}

TEST(LocalFrameTest, LongitudeWrapsAcrossTheAntimeridian) {
  const LocalFrame frame({0.0, 179.999, 0.0});
  const LocalPoint a = frame.ToLocal({0.0, -179.999, 0.0});
  const LocalPoint b = frame.ToLocal({0.0, 180.001 - 360.0, 0.0});
  EXPECT_NEAR(a.east_m, 2.0 * 0.001 * kDegToRad * kWgs84A, 1e-3);  // ~222.6 m east
  EXPECT_NEAR(a.east_m, b.east_m, 1e-6);
  const GeoPoint g = frame.ToGeo({300.0, 0.0, 0.0});
  EXPECT_LT(g.lon_deg, -179.99);  // crossed to the western side
}

// Distances and bearings from the origin against geodesics built with VincentyDirect.
// Orthographic: the local distance is about R sin(d/R), short by d^3/(6 R^2) (3 cm at 20 km).
TEST(LocalFrameTest, DistanceAndBearingFromOriginMatchGeodesicsWithin20Km) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> azd(0.0, 360.0), dist(10.0, 20000.0);
  double worst = 0.0;
  for (const GeoPoint& o : Origins()) {
    const LocalFrame frame(o);
    for (int k = 0; k < 200; ++k) {
      const double az = azd(rng), d = k == 0 ? 20000.0 : dist(rng);
      const LocalPoint l = frame.ToLocal(VincentyDirect(o, az, d));
      const double local_d = std::hypot(l.east_m, l.north_m);
      worst = std::max(worst, std::abs(local_d - d));
      EXPECT_NEAR(local_d, d, 0.1) << "origin " << o.lat_deg << "," << o.lon_deg;
      EXPECT_LT(std::abs(AngleDiffDeg(TrackFromVelocity({l.east_m, l.north_m}), az)), 1e-3);
    }
  }
  EXPECT_GT(worst, 0.005);  // the projection's shortening is real and visible at 20 km
  EXPECT_LT(worst, 0.04);
}

// A separation-sized pair (240 m) at 20 km from the origin: the error that matters for
// conflict detection.
TEST(LocalFrameTest, SeparationDistancesFarFromOriginMatchVincentyWithinOneCentimetre) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> azd(0.0, 360.0);
  for (const GeoPoint& o : Origins()) {
    const LocalFrame frame(o);
    for (int k = 0; k < 100; ++k) {
      const GeoPoint p = VincentyDirect(o, azd(rng), 20000.0);
      const GeoPoint q = VincentyDirect(p, azd(rng), 240.0);
      double s = 0.0;
      ASSERT_TRUE(VincentyInverse(p, q, &s, nullptr));
      const LocalPoint lp = frame.ToLocal(p), lq = frame.ToLocal(q);
      EXPECT_NEAR(std::hypot(lq.east_m - lp.east_m, lq.north_m - lp.north_m), s, 0.01);
    }
  }
}

TEST(LocalFrameTest, TrackAtTheOriginIsTheTrueTrack) {
  for (const GeoPoint& o : Origins()) {
    const LocalFrame frame(o);
    for (double t = 0.0; t < 360.0; t += 22.5) {
      EXPECT_NEAR(AngleDiffDeg(frame.TrackToLocal(o, t), t), 0.0, 1e-9);
    }
  }
}

// Independent check of TrackToLocal: step 1 m along the true track with VincentyDirect and
// look at the direction of the step in the frame.
TEST(LocalFrameTest, TrackConversionFollowsTheProjectedPath) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> azd(0.0, 360.0), dist(0.0, 20000.0);
  for (const GeoPoint& o : Origins()) {
    const LocalFrame frame(o);
    for (int k = 0; k < 100; ++k) {
      const GeoPoint p = VincentyDirect(o, azd(rng), dist(rng));
      const double true_track = azd(rng);
      const GeoPoint q = VincentyDirect(p, true_track, 1.0);
      const LocalPoint lp = frame.ToLocal(p), lq = frame.ToLocal(q);
      const double stepped = TrackFromVelocity({lq.east_m - lp.east_m, lq.north_m - lp.north_m});
      const double local = frame.TrackToLocal(p, true_track);
      EXPECT_LT(std::abs(AngleDiffDeg(local, stepped)), 1e-3);
      EXPECT_LT(std::abs(AngleDiffDeg(frame.TrackToTrue(p, local), true_track)), 1e-9);
    }
  }
}

TEST(LocalFrameTest, MeridianConvergenceAt69NorthIsAccountedFor) {
  const GeoPoint o{69.0, 18.0, 0.0};
  const LocalFrame frame(o);
  const GeoPoint east = VincentyDirect(o, 90.0, 20000.0);
  // East of the origin, true north points towards the pole, i.e. north-west in the frame:
  // a true-north track shows as a grid track of about -dlon * sin(lat) (~ -0.47 deg here).
  const double dlon = (east.lon_deg - o.lon_deg) * kDegToRad;
  const double expected = -dlon * std::sin(o.lat_deg * kDegToRad) * kRadToDeg;
  const double local = AngleDiffDeg(frame.TrackToLocal(east, 0.0), 0.0);
  EXPECT_NEAR(local, expected, 0.01);
  EXPECT_GT(std::abs(local), 0.4);
}

}  // namespace
}  // namespace uavcr
