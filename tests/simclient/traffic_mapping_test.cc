#include "simclient/traffic_mapping.h"

#include <gtest/gtest.h>

#include "core/angles.h"
#include "core/city.h"
#include "simclient/fly.h"

namespace uavcr::sim {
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

TEST(TrafficMappingTest, SnapshotRoundTripKeepsStatesAnywhereOnEarth) {
  for (const GeoPoint& origin : {GeoPoint{41.4, 2.15, 0.0}, GeoPoint{69.0, 18.9, 0.0},
                                 GeoPoint{-16.5, 179.99, 0.0}, GeoPoint{0.0, 0.0, 0.0}}) {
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

TEST(TrafficMappingTest, UnsetOptionalFieldsTakeTheApiDefaults) {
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

class DecisionFromResponseTest : public ::testing::Test {
 protected:
  void SetUp() override { traffic_ = EvalScenarios(3, 1, 2, 0)[0].traffic; }
  Traffic traffic_;
};

TEST_F(DecisionFromResponseTest, MapsActionsByIdAndLeavesOthersHolding) {
  v1::GetAdvisoriesResponse r;
  v1::Advisory* left = r.add_advisories();
  left->set_uav_id(traffic_.uavs[2].id);
  left->set_action(v1::ADVISORY_ACTION_LEFT);
  left->set_delta_track_deg(-15.0 + 3e-14);  // as a server's own projection may give it
  for (float q : {1.0f, 0.5f, 0.2f}) left->add_scores(q);
  v1::Advisory* none = r.add_advisories();
  none->set_uav_id(traffic_.uavs[0].id);
  none->set_action(v1::ADVISORY_ACTION_NONE);

  auto d = DecisionFromResponse(r, traffic_);
  ASSERT_TRUE(d.ok()) << d.status();
  ASSERT_EQ(d->uavs.size(), 3u);
  EXPECT_TRUE(d->uavs[2].advised);
  EXPECT_EQ(d->uavs[2].action, Action::kLeft);
  EXPECT_EQ(d->uavs[2].target_track_deg, WrapDeg360(traffic_.uavs[2].track_deg - 15.0));
  EXPECT_EQ(d->uavs[2].scores[0], 1.0f);
  EXPECT_TRUE(d->uavs[0].advised);
  EXPECT_EQ(d->uavs[0].action, Action::kNone);
  EXPECT_EQ(d->uavs[0].target_track_deg, traffic_.uavs[0].track_deg);
  EXPECT_FALSE(d->uavs[1].advised);
  EXPECT_EQ(d->uavs[1].target_track_deg, traffic_.uavs[1].track_deg);
}

TEST_F(DecisionFromResponseTest, TrackAdvisoriesTurnToTheLocalGridAndTakeTheScoresAction) {
  const LocalFrame frame(traffic_.origin);
  const UavState& u = traffic_.uavs[1];
  const GeoPoint at = frame.ToGeo(LocalPoint{u.east_m, u.north_m, u.alt_m});
  v1::GetAdvisoriesResponse r;
  v1::Advisory* a = r.add_advisories();
  a->set_uav_id(u.id);
  a->set_action(v1::ADVISORY_ACTION_TRACK);
  a->set_target_track_deg(WrapDeg360(frame.TrackToTrue(at, u.track_deg + 37.0)));
  for (float q : {-52.0f, -37.0f, -22.0f}) a->add_scores(q);
  auto d = DecisionFromResponse(r, traffic_);
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_NEAR(AngleDiffDeg(d->uavs[1].target_track_deg, u.track_deg), 37.0, 1e-9);
  EXPECT_EQ(d->uavs[1].action, Action::kRight);
}

TEST_F(DecisionFromResponseTest, RefusesUnknownRepeatedAndUnspecifiedAdvisories) {
  v1::GetAdvisoriesResponse r;
  r.add_advisories()->set_uav_id("ghost");
  r.mutable_advisories(0)->set_action(v1::ADVISORY_ACTION_LEFT);
  auto d = DecisionFromResponse(r, traffic_);
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.status().message().find("\"ghost\" is not in the snapshot"), std::string::npos);

  r.mutable_advisories(0)->set_uav_id(traffic_.uavs[0].id);
  *r.add_advisories() = r.advisories(0);
  d = DecisionFromResponse(r, traffic_);
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.status().message().find("advised twice"), std::string::npos);

  r.mutable_advisories()->RemoveLast();
  r.mutable_advisories(0)->set_action(v1::ADVISORY_ACTION_UNSPECIFIED);
  EXPECT_FALSE(DecisionFromResponse(r, traffic_).ok());
}

}  // namespace
}  // namespace uavcr::sim
