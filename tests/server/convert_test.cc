// Proto <-> core mapping: frame origin, projection to the snapshot time, defaults, and
// tracks back to true north.
#include "server/convert.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/action_set.h"
#include "core/angles.h"
#include "core/conflict_graph.h"
#include "server/proto_time.h"

namespace uavcr::server {
namespace {

uavcr::v1::UavState State(const char* id, double lat, double lon, double track, double speed) {
  uavcr::v1::UavState s;
  s.set_id(id);
  s.set_latitude_deg(lat);
  s.set_longitude_deg(lon);
  s.set_altitude_m(100);
  s.set_track_deg(track);
  s.set_ground_speed_mps(speed);
  return s;
}

TEST(SnapshotCentroid, UsesACircularMeanOfLongitudeAcrossTheAntimeridian) {
  uavcr::v1::TrafficSnapshot s;
  *s.add_uavs() = State("W", -17.0, 179.9, 0, 0);
  *s.add_uavs() = State("E", -17.2, -179.9, 0, 0);
  const GeoPoint c = SnapshotCentroid(s);
  EXPECT_NEAR(c.lat_deg, -17.1, 1e-12);
  EXPECT_NEAR(std::abs(c.lon_deg), 180.0, 1e-9);  // not 0 (the arithmetic mean)
}

TEST(ResolveFrameOrigin, PrefersTheRequestsOrigin) {
  uavcr::v1::TrafficSnapshot s;
  *s.add_uavs() = State("A", 41.4, 2.15, 0, 0);
  uavcr::v1::RequestOptions o;
  EXPECT_NEAR(ResolveFrameOrigin(s, o).lon_deg, 2.15, 1e-12);
  o.mutable_frame_origin()->set_latitude_deg(41.0);
  o.mutable_frame_origin()->set_longitude_deg(2.0);
  EXPECT_EQ(ResolveFrameOrigin(s, o).lat_deg, 41.0);
  EXPECT_EQ(ResolveFrameOrigin(s, o).lon_deg, 2.0);
}

TEST(SnapshotToTraffic, FillsDefaultsForUnsetOptionalFields) {
  uavcr::v1::TrafficSnapshot s;
  *s.add_uavs() = State("A", 41.4, 2.15, 30, 12);
  *s.add_uavs() = State("B", 41.401, 2.15, 200, 5);
  s.mutable_uavs(1)->set_intended_track_deg(180);
  s.mutable_uavs(1)->set_vertical_speed_mps(-1.5);
  s.mutable_uavs(1)->set_cooperative(false);
  const LocalFrame frame(GeoPoint{41.4, 2.15, 0});
  const absl::StatusOr<Traffic> t = SnapshotToTraffic(s, frame, absl::Now());
  ASSERT_TRUE(t.ok()) << t.status();
  ASSERT_EQ(t->size(), 2);
  EXPECT_EQ(t->uavs[0].id, "A");
  EXPECT_NEAR(t->uavs[0].track_deg, 30, 1e-6);  // grid = true at the origin
  EXPECT_EQ(t->uavs[0].intended_track_deg, t->uavs[0].track_deg);
  EXPECT_EQ(t->uavs[0].vertical_speed_mps, 0.0);
  EXPECT_TRUE(t->uavs[0].cooperative);
  EXPECT_NEAR(t->uavs[1].north_m, 111.0, 1.0);
  EXPECT_NEAR(t->uavs[1].intended_track_deg, 180, 1e-4);
  EXPECT_EQ(t->uavs[1].vertical_speed_mps, -1.5);
  EXPECT_FALSE(t->uavs[1].cooperative);
}

TEST(SnapshotToTraffic, ProjectsEachStateToTheSnapshotTime) {
  const absl::Time t0 = absl::FromUnixSeconds(1700000000);
  uavcr::v1::TrafficSnapshot s;
  *s.add_uavs() = State("A", 41.4, 2.15, 90, 10);  // east at 10 m/s, measured 2.5 s early
  ToProtoTime(t0 - absl::Milliseconds(2500), s.mutable_uavs(0)->mutable_measured_at());
  s.mutable_uavs(0)->set_vertical_speed_mps(2);
  *s.add_uavs() = State("B", 41.4, 2.15, 90, 10);  // measured at the snapshot time
  const LocalFrame frame(GeoPoint{41.4, 2.15, 0});
  const absl::StatusOr<Traffic> t = SnapshotToTraffic(s, frame, t0);
  ASSERT_TRUE(t.ok()) << t.status();
  EXPECT_NEAR(t->uavs[0].east_m - t->uavs[1].east_m, 25.0, 1e-6);
  EXPECT_NEAR(t->uavs[0].alt_m, 105.0, 1e-9);
  EXPECT_NEAR(t->uavs[0].north_m, t->uavs[1].north_m, 1e-9);
}

TEST(DecisionToProto, ConvertsTargetTracksBackToTrueNorthKeepingTheDelta) {
  // Far from the origin meridian convergence makes grid and true tracks differ by degrees.
  uavcr::v1::TrafficSnapshot s;
  *s.add_uavs() = State("A", 69.0, 20.0, 10, 10);
  *s.add_uavs() = State("B", 69.0, 21.0, 350, 10);
  const LocalFrame frame(GeoPoint{69.0, 20.5, 0});
  const absl::StatusOr<Traffic> t = SnapshotToTraffic(s, frame, absl::Now());
  ASSERT_TRUE(t.ok());
  EXPECT_GT(std::abs(AngleDiffDeg(t->uavs[0].track_deg, 10)), 0.3);
  Decision d;
  d.uavs.resize(2);
  d.uavs[0].advised = true;
  d.uavs[0].action = Action::kRight;
  d.uavs[0].target_track_deg = WrapDeg360(t->uavs[0].track_deg + 15);
  d.uavs[0].scores = {1.0f, 2.0f, 3.0f};
  google::protobuf::RepeatedPtrField<uavcr::v1::Advisory> out;
  DecisionToProto(s, *t, frame, ConflictGraph(2, {}), d, false, true, &out);
  ASSERT_EQ(out.size(), 1);  // B was not advised
  EXPECT_EQ(out[0].uav_id(), "A");
  EXPECT_EQ(out[0].action(), uavcr::v1::ADVISORY_ACTION_RIGHT);
  // 20 km from the origin at 69N the projection bends angles by about 1e-4 degrees.
  EXPECT_NEAR(out[0].target_track_deg(), 25.0, 1e-3);
  EXPECT_NEAR(out[0].delta_track_deg(), 15.0, 1e-3);
  EXPECT_NEAR(out[0].delta_track_deg(), AngleDiffDeg(out[0].target_track_deg(), 10.0), 1e-12);
  ASSERT_EQ(out[0].scores_size(), 3);
  EXPECT_EQ(out[0].scores(2), 3.0f);
}

TEST(SnapshotToTraffic, RefusesATrackAtThePoleInsteadOfComputingNaN) {
  uavcr::v1::TrafficSnapshot s;
  *s.add_uavs() = State("P", 90.0, 0.0, 10, 10);
  const LocalFrame frame(GeoPoint{89.99, 0, 0});
  const absl::StatusOr<Traffic> t = SnapshotToTraffic(s, frame, absl::Now());
  if (t.ok()) {
    // Acceptable only if the projection defined a finite track there.
    EXPECT_TRUE(std::isfinite(t->uavs[0].track_deg));
  } else {
    EXPECT_EQ(t.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(t.status().message().find("uavs[0] \"P\""), absl::string_view::npos);
  }
}

// Issue 13: a model's own actions reach the client with their targets; a 3-action model's
// answer keeps exactly the fields it always had.
TEST(DecisionToProto, SpeedAndClimbActionsFillTheNewFieldsAndThePaperSetLeavesThemUnset) {
  uavcr::v1::TrafficSnapshot s;
  *s.add_uavs() = State("A", 41.4, 2.15, 90, 10);
  *s.add_uavs() = State("B", 41.401, 2.15, 270, 10);
  *s.add_uavs() = State("C", 41.402, 2.15, 0, 10);
  const LocalFrame frame(GeoPoint{41.4, 2.15, 0});
  const absl::StatusOr<Traffic> t = SnapshotToTraffic(s, frame, absl::Now());
  ASSERT_TRUE(t.ok());
  const ActionSet& speed = *ActionSet::Builtin("paper_speed");
  const ActionSet& climb = *ActionSet::Builtin("paper_climb");

  Decision d = HoldAll(*t, speed.size());
  d.uavs[0].advised = true;
  SetAction(speed, t->uavs[0], speed.Find("FASTER"), &d.uavs[0]);
  d.uavs[1].advised = true;
  SetAction(speed, t->uavs[1], 0, &d.uavs[1]);
  google::protobuf::RepeatedPtrField<uavcr::v1::Advisory> out;
  DecisionToProto(s, *t, frame, ConflictGraph(3, {}), d, false, true, &out, speed);
  ASSERT_EQ(out.size(), 2);
  EXPECT_EQ(out[0].action(), uavcr::v1::ADVISORY_ACTION_SET_ACTION);
  EXPECT_EQ(out[0].action_name(), "FASTER");
  EXPECT_EQ(out[0].action_index(), 3);
  ASSERT_TRUE(out[0].has_target_speed_mps());
  EXPECT_EQ(out[0].target_speed_mps(), 13.0);
  EXPECT_FALSE(out[0].has_target_vertical_speed_mps());
  EXPECT_EQ(out[0].scores_size(), 5);
  EXPECT_NEAR(out[0].delta_track_deg(), 0.0, 1e-9);
  // A paper action of a richer set: still LEFT to an old client, named for a new one.
  EXPECT_EQ(out[1].action(), uavcr::v1::ADVISORY_ACTION_LEFT);
  EXPECT_EQ(out[1].action_name(), "LEFT");
  EXPECT_FALSE(out[1].has_target_speed_mps());

  Decision c = HoldAll(*t, climb.size());
  c.uavs[2].advised = true;
  SetAction(climb, t->uavs[2], climb.Find("DESCEND"), &c.uavs[2]);
  out.Clear();
  DecisionToProto(s, *t, frame, ConflictGraph(3, {}), c, false, true, &out, climb);
  ASSERT_EQ(out.size(), 1);
  EXPECT_EQ(out[0].action_name(), "DESCEND");
  ASSERT_TRUE(out[0].has_target_vertical_speed_mps());
  EXPECT_EQ(out[0].target_vertical_speed_mps(), -kClimbRateMps);
  EXPECT_FALSE(out[0].has_target_speed_mps());

  // The paper's set: the message is byte for byte what it was before these fields existed.
  Decision p = HoldAll(*t);
  p.uavs[0].advised = true;
  SetAction(ActionSet::Paper(), t->uavs[0], ActionIndex(Action::kRight), &p.uavs[0]);
  out.Clear();
  DecisionToProto(s, *t, frame, ConflictGraph(3, {}), p, false, true, &out);
  ASSERT_EQ(out.size(), 1);
  uavcr::v1::Advisory legacy;
  legacy.set_uav_id("A");
  legacy.set_action(uavcr::v1::ADVISORY_ACTION_RIGHT);
  legacy.set_target_track_deg(out[0].target_track_deg());
  legacy.set_delta_track_deg(out[0].delta_track_deg());
  for (int a = 0; a < 3; ++a) legacy.add_scores(0.0f);
  EXPECT_EQ(out[0].SerializeAsString(), legacy.SerializeAsString());
}

}  // namespace
}  // namespace uavcr::server
