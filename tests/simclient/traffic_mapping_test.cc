#include "simclient/traffic_mapping.h"

#include <gtest/gtest.h>

#include "core/action_set.h"
#include "core/angles.h"
#include "core/scenario.h"

namespace uavcr::sim {
namespace {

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

TEST_F(DecisionFromResponseTest, CarriesTheShieldsVerdict) {
  v1::GetAdvisoriesResponse r;
  r.set_unresolvable_components(2);
  v1::Advisory* changed = r.add_advisories();
  changed->set_uav_id(traffic_.uavs[0].id);
  changed->set_action(v1::ADVISORY_ACTION_RIGHT);
  changed->set_delta_track_deg(15.0);
  changed->set_shield_changed(true);
  changed->set_predicted_min_separation_m(312.5);
  v1::Advisory* plain = r.add_advisories();
  plain->set_uav_id(traffic_.uavs[1].id);
  plain->set_action(v1::ADVISORY_ACTION_NONE);
  auto d = DecisionFromResponse(r, traffic_);
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->unresolvable_components, 2);
  EXPECT_TRUE(d->uavs[0].shield_changed);
  EXPECT_EQ(d->uavs[0].predicted_min_separation_m, 312.5);
  EXPECT_FALSE(d->uavs[1].shield_changed);
  EXPECT_FALSE(d->uavs[1].predicted_min_separation_m.has_value());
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

// A model's own actions (issue 13): the client flies what an in-process policy would.
TEST_F(DecisionFromResponseTest, SetActionsCarryTheirIndexAndTargets) {
  const ActionSet& turns = *ActionSet::Builtin("turns15_45");
  v1::GetAdvisoriesResponse r;
  v1::Advisory* wide = r.add_advisories();
  wide->set_uav_id(traffic_.uavs[0].id);
  wide->set_action(v1::ADVISORY_ACTION_SET_ACTION);
  wide->set_action_index(turns.Find("RIGHT_45"));
  wide->set_action_name("RIGHT_45");
  wide->set_delta_track_deg(45.0 - 2e-13);
  for (float q : {0.1f, 0.2f, 0.3f, 0.4f, 0.9f}) wide->add_scores(q);
  v1::Advisory* climb = r.add_advisories();
  climb->set_uav_id(traffic_.uavs[1].id);
  climb->set_action(v1::ADVISORY_ACTION_SET_ACTION);
  climb->set_action_index(3);
  climb->set_action_name("CLIMB");
  climb->set_target_vertical_speed_mps(2.5);
  v1::Advisory* fast = r.add_advisories();
  fast->set_uav_id(traffic_.uavs[2].id);
  fast->set_action(v1::ADVISORY_ACTION_SET_ACTION);
  fast->set_action_index(3);
  fast->set_target_speed_mps(12.5);
  auto d = DecisionFromResponse(r, traffic_);
  ASSERT_TRUE(d.ok()) << d.status();
  const ActionCommand c = turns.Command(traffic_.uavs[0], turns.Find("RIGHT_45"));
  EXPECT_EQ(ActionIndex(d->uavs[0].action), turns.Find("RIGHT_45"));
  EXPECT_EQ(d->uavs[0].target_track_deg, c.track_deg);
  ASSERT_EQ(d->uavs[0].scores.size(), 5);
  EXPECT_EQ(d->uavs[0].scores[4], 0.9f);
  EXPECT_FALSE(d->uavs[0].target_speed_mps.has_value());
  EXPECT_EQ(d->uavs[1].target_vertical_speed_mps, 2.5);
  EXPECT_EQ(d->uavs[1].target_track_deg, traffic_.uavs[1].track_deg);
  EXPECT_EQ(d->uavs[2].target_speed_mps, 12.5);

  fast->set_action_index(1);
  const auto bad = DecisionFromResponse(r, traffic_);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("action_index=1"), std::string::npos) << bad.status();
}

}  // namespace
}  // namespace uavcr::sim
