// Core traffic <-> uavcr.v1 messages: a snapshot keeps every state anywhere on Earth, and
// unset optional fields take the API's defaults.
#include "io/uav_mapping.h"

#include <gtest/gtest.h>

#include "core/angles.h"
#include "core/city.h"

namespace uavcr::io {
namespace {

Traffic TrafficAt(const GeoPoint& origin) {
  CityParams p;
  p.uavs = 50;
  p.side_m = 8000.0;
  p.origin = origin;
  Traffic t = GenerateCityTraffic(p, 5);
  t.uavs[3].cooperative = false;
  t.uavs[4].vertical_speed_mps = -2.0;
  t.uavs[5].intended_track_deg = WrapDeg360(t.uavs[5].track_deg + 40.0);
  return t;
}

TEST(UavMappingTest, SnapshotRoundTripKeepsStatesAnywhereOnEarth) {
  // Frames on the antimeridian itself put UAVs on both sides of +-180.
  for (const GeoPoint& origin :
       {GeoPoint{41.4, 2.15, 0.0}, GeoPoint{69.0, 18.9, 0.0}, GeoPoint{-16.5, 179.99, 0.0},
        GeoPoint{0.0, 0.0, 0.0}, GeoPoint{0.0, 180.0, 0.0}, GeoPoint{-30.0, -180.0, 0.0}}) {
    const Traffic in = TrafficAt(origin);
    v1::TrafficSnapshot snapshot;
    TrafficToSnapshot(in, &snapshot);
    EXPECT_FALSE(snapshot.has_time());
    ASSERT_EQ(snapshot.uavs_size(), in.size());
    for (const v1::UavState& u : snapshot.uavs()) {
      EXPECT_GE(u.longitude_deg(), -180.0);
      EXPECT_LT(u.longitude_deg(), 180.0);
      EXPECT_GE(u.track_deg(), 0.0);
      EXPECT_LT(u.track_deg(), 360.0);
      EXPECT_TRUE(u.has_vertical_speed_mps());
      EXPECT_TRUE(u.has_intended_track_deg());
    }
    EXPECT_TRUE(snapshot.uavs(3).has_cooperative());
    EXPECT_FALSE(snapshot.uavs(3).cooperative());
    EXPECT_FALSE(snapshot.uavs(0).has_cooperative());
    const Traffic out = TrafficFromSnapshot(snapshot, origin);
    ASSERT_EQ(out.size(), in.size());
    for (int i = 0; i < in.size(); ++i) {
      const UavState& a = in.uavs[i];
      const UavState& b = out.uavs[i];
      EXPECT_EQ(a.id, b.id);
      EXPECT_NEAR(a.east_m, b.east_m, 1e-6) << origin.lat_deg;
      EXPECT_NEAR(a.north_m, b.north_m, 1e-6) << origin.lat_deg;
      EXPECT_NEAR(a.alt_m, b.alt_m, 1e-6);
      EXPECT_NEAR(AngleDiffDeg(a.track_deg, b.track_deg), 0.0, 1e-9);
      EXPECT_NEAR(AngleDiffDeg(a.intended_track_deg, b.intended_track_deg), 0.0, 1e-9);
      EXPECT_EQ(a.speed_mps, b.speed_mps);
      EXPECT_EQ(a.vertical_speed_mps, b.vertical_speed_mps);
      EXPECT_EQ(a.cooperative, b.cooperative);
    }
  }
}

TEST(UavMappingTest, UnsetOptionalFieldsTakeTheApiDefaults) {
  v1::UavState u;
  u.set_id("X");
  u.set_latitude_deg(41.4);
  u.set_longitude_deg(2.15);
  u.set_track_deg(10.0);
  u.set_ground_speed_mps(5.0);
  const UavState s = UavFromProto(u, LocalFrame(GeoPoint{41.4, 2.15, 0.0}));
  EXPECT_EQ(s.vertical_speed_mps, 0.0);
  EXPECT_NEAR(s.intended_track_deg, s.track_deg, 1e-12);
  EXPECT_TRUE(s.cooperative);
}

}  // namespace
}  // namespace uavcr::io
