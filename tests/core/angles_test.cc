#include "core/angles.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace uavcr {
namespace {

TEST(AnglesTest, WrapDeg360) {
  EXPECT_EQ(WrapDeg360(0.0), 0.0);
  EXPECT_EQ(WrapDeg360(360.0), 0.0);
  EXPECT_EQ(WrapDeg360(720.0), 0.0);
  EXPECT_DOUBLE_EQ(WrapDeg360(-90.0), 270.0);
  EXPECT_DOUBLE_EQ(WrapDeg360(450.0), 90.0);
  EXPECT_DOUBLE_EQ(WrapDeg360(-725.0), 355.0);
  // A tiny negative angle must not round up to exactly 360.
  const double w = WrapDeg360(-1e-15);
  EXPECT_GE(w, 0.0);
  EXPECT_LT(w, 360.0);
  // Within one turn either way it skips fmod: the same bits as through it, zero signs too.
  for (double a : {-360.0, -359.999999, -180.0, -1e-300, -0.0, 0.0, 1e-300, 179.5, 359.9999999,
                   std::nextafter(360.0, 0.0), std::nextafter(-360.0, 0.0)}) {
    double through = std::fmod(a, 360.0);
    if (through < 0.0) through += 360.0;
    if (through >= 360.0) through = 0.0;
    const double got = WrapDeg360(a);
    EXPECT_EQ(got, through) << a;
    EXPECT_EQ(std::signbit(got), std::signbit(through)) << a;
  }
}

TEST(AnglesTest, WrapDeg180) {
  EXPECT_EQ(WrapDeg180(180.0), -180.0);
  EXPECT_EQ(WrapDeg180(-180.0), -180.0);
  EXPECT_DOUBLE_EQ(WrapDeg180(190.0), -170.0);
  EXPECT_DOUBLE_EQ(WrapDeg180(-190.0), 170.0);
  EXPECT_DOUBLE_EQ(WrapDeg180(359.0), -1.0);
  EXPECT_EQ(WrapDeg180(0.0), 0.0);
}

// The edges of [-180, 180): +180 wraps to -180, and a longitude a hair below -180 must not
// come out as +180 (io's former copy of the wrap did: -180 - 3e-14 + 180 + 360 rounds to 360).
TEST(AnglesTest, WrapDeg180AtTheEdges) {
  EXPECT_EQ(WrapDeg180(180.0), -180.0);
  EXPECT_EQ(WrapDeg180(-180.0), -180.0);
  EXPECT_EQ(WrapDeg180(540.0), -180.0);
  EXPECT_EQ(WrapDeg180(-540.0), -180.0);
  EXPECT_EQ(WrapDeg180(std::nextafter(-180.0, -181.0)), -180.0);
  for (double edge : {180.0, -180.0}) {
    for (double toward : {-1000.0, 1000.0}) {
      const double x = std::nextafter(edge, toward);
      const double w = WrapDeg180(x);
      EXPECT_GE(w, -180.0) << x;
      EXPECT_LT(w, 180.0) << x;
    }
  }
}

TEST(AnglesTest, WrapsStayInRangeAndPreserveTheAngle) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> any(-1e4, 1e4);
  for (int k = 0; k < 10000; ++k) {
    const double a = any(rng);
    const double w360 = WrapDeg360(a), w180 = WrapDeg180(a);
    ASSERT_GE(w360, 0.0);
    ASSERT_LT(w360, 360.0);
    ASSERT_GE(w180, -180.0);
    ASSERT_LT(w180, 180.0);
    EXPECT_NEAR(std::sin(w360 * kDegToRad), std::sin(a * kDegToRad), 1e-9);
    EXPECT_NEAR(std::cos(w180 * kDegToRad), std::cos(a * kDegToRad), 1e-9);
  }
}

TEST(AnglesTest, AngleDiffIsTheSignedShortestTurn) {
  EXPECT_DOUBLE_EQ(AngleDiffDeg(10.0, 350.0), 20.0);   // clockwise through north
  EXPECT_DOUBLE_EQ(AngleDiffDeg(350.0, 10.0), -20.0);  // counter-clockwise = left
  EXPECT_DOUBLE_EQ(AngleDiffDeg(90.0, 90.0), 0.0);
  EXPECT_DOUBLE_EQ(AngleDiffDeg(270.0, 90.0), -180.0);
  EXPECT_DOUBLE_EQ(AngleDiffDeg(-170.0, 170.0), 20.0);
}

TEST(AnglesTest, VelocityConventionEastIsXNorthIsY) {
  const Eigen::Vector2d north = VelocityFromTrack(0.0, 10.0);
  EXPECT_NEAR(north.x(), 0.0, 1e-12);
  EXPECT_NEAR(north.y(), 10.0, 1e-12);
  const Eigen::Vector2d east = VelocityFromTrack(90.0, 10.0);
  EXPECT_NEAR(east.x(), 10.0, 1e-12);
  EXPECT_NEAR(east.y(), 0.0, 1e-12);
  const Eigen::Vector2d sw = VelocityFromTrack(225.0, std::sqrt(2.0));
  EXPECT_NEAR(sw.x(), -1.0, 1e-12);
  EXPECT_NEAR(sw.y(), -1.0, 1e-12);
}

TEST(AnglesTest, TrackFromVelocityInvertsVelocityFromTrack) {
  for (double t = 0.0; t < 360.0; t += 7.5) {
    EXPECT_NEAR(AngleDiffDeg(TrackFromVelocity(VelocityFromTrack(t, 12.0)), t), 0.0, 1e-12);
  }
  EXPECT_EQ(TrackFromVelocity({0.0, 0.0}), 0.0);
  EXPECT_DOUBLE_EQ(TrackFromVelocity({-1.0, 0.0}), 270.0);
  const double t = TrackFromVelocity({-1e-300, 1.0});  // just west of north wraps below 360
  EXPECT_LT(t, 360.0);
  EXPECT_GE(t, 0.0);
}

}  // namespace
}  // namespace uavcr
