#include "core/route.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/angles.h"
#include "core/policy.h"
#include "core/scenario.h"
#include "core/simulator.h"

namespace uavcr {
namespace {

UavState Uav(double east, double north, double track, double speed) {
  UavState u;
  u.id = std::string("A");
  u.east_m = east;
  u.north_m = north;
  u.alt_m = 100.0;
  u.track_deg = track;
  u.intended_track_deg = track;
  u.speed_mps = speed;
  return u;
}

Traffic One(UavState u) {
  Traffic t;
  t.uavs.push_back(std::move(u));
  return t;
}

Decision Advise(double target_track_deg, bool resume = false) {
  Decision d;
  d.uavs.resize(1);
  d.uavs[0].advised = true;
  d.uavs[0].resume = resume;
  d.uavs[0].target_track_deg = target_track_deg;
  return d;
}

TEST(RouteTest, RouteTrackPointsAtTheNextWaypoint) {
  UavState u = Uav(0.0, 0.0, 0.0, 10.0);
  EXPECT_DOUBLE_EQ(RouteTrack(u), 0.0);  // no route: the intended track
  u.route = {Waypoint{100.0, 100.0, 100.0}};
  EXPECT_NEAR(RouteTrack(u), 45.0, 1e-12);
  EXPECT_FALSE(OnRoute(u));
  u.track_deg = 41.0;
  EXPECT_TRUE(OnRoute(u));
  u.track_deg = 39.9;
  EXPECT_FALSE(OnRoute(u));
}

TEST(RouteTest, WaypointIsPassedWithinTheCaptureRadiusOrBeyondItsLine) {
  UavState u = Uav(0.0, 0.0, 0.0, 10.0);
  u.route = {Waypoint{0.0, 100.0, 100.0}, Waypoint{100.0, 100.0, 100.0}};
  EXPECT_FALSE(PassedNextWaypoint(u));
  u.north_m = 100.0 - kWaypointCaptureRadiusM + 0.1;
  EXPECT_TRUE(PassedNextWaypoint(u));
  // Pushed 200 m off the leg by an advisory: passes the waypoint's line far from it.
  u.east_m = -200.0;
  u.north_m = 99.0;
  EXPECT_FALSE(PassedNextWaypoint(u));
  u.north_m = 100.5;
  EXPECT_TRUE(PassedNextWaypoint(u));
  EXPECT_EQ(SequenceWaypoints(&u), 1);
  ASSERT_EQ(u.route.size(), 1u);
  EXPECT_NEAR(u.intended_track_deg, 90.0, 1e-12);  // the new leg's track
}

TEST(RouteTest, SimulatorCapturesWaypointSwitchesLegAndHoldsTrackAfterTheLast) {
  UavState u = Uav(0.0, 0.0, 0.0, 10.0);
  u.route = {Waypoint{0.0, 500.0, 100.0}, Waypoint{500.0, 500.0, 100.0}};
  SimOptions o;
  o.episode_length_s = 300.0;
  Simulator sim(One(u), o);
  // Straight north at 10 m/s: inside the 30 m radius of (0, 500) at the end of second 47.
  for (int s = 0; s < 46; ++s) sim.Step();
  EXPECT_EQ(sim.traffic().uavs[0].route.size(), 2u);
  sim.Step();
  ASSERT_EQ(sim.traffic().uavs[0].route.size(), 1u);
  EXPECT_NEAR(sim.traffic().uavs[0].north_m, 470.0, 1e-9);
  EXPECT_NEAR(sim.traffic().uavs[0].intended_track_deg, 90.0, 1e-9);
  // Then toward (500, 500), which it reaches within the capture radius.
  double closest = 1e9;
  double track_at_capture = 0.0;
  int steps = 0;
  while (!sim.traffic().uavs[0].route.empty() && steps < 100) {
    sim.Step();
    ++steps;
    const UavState& s = sim.traffic().uavs[0];
    closest = std::min(closest, std::hypot(s.east_m - 500.0, s.north_m - 500.0));
    track_at_capture = s.track_deg;
  }
  ASSERT_TRUE(sim.traffic().uavs[0].route.empty());
  EXPECT_LE(closest, kWaypointCaptureRadiusM);
  // Direct toward (500, 500) from (0, 470), give or take the 6 m turn radius's offset.
  EXPECT_NEAR(track_at_capture, std::atan2(500.0, 30.0) * kRadToDeg, 1.0);
  // After the last waypoint it holds its track.
  for (int s = 0; s < 10; ++s) sim.Step();
  EXPECT_DOUBLE_EQ(sim.traffic().uavs[0].track_deg, track_at_capture);
}

TEST(RouteTest, OneLegRouteAheadFliesExactlyAsHoldingTheTrack) {
  const Scenario s = GenerateScenario(ScenarioParams{.target = 4}, 77);
  ASSERT_EQ(s.traffic.uavs[0].route.size(), 1u);
  Traffic bare = s.traffic;
  for (UavState& u : bare.uavs) u.route.clear();
  Simulator with(s.traffic), without(bare);
  while (!with.Done()) {
    with.Step();
    without.Step();
  }
  for (int i = 0; i < with.traffic().size(); ++i) {
    EXPECT_EQ(with.traffic().uavs[i].east_m, without.traffic().uavs[i].east_m);
    EXPECT_EQ(with.traffic().uavs[i].north_m, without.traffic().uavs[i].north_m);
    EXPECT_EQ(with.traffic().uavs[i].track_deg, without.traffic().uavs[i].track_deg);
  }
  EXPECT_EQ(with.stats().los_events, without.stats().los_events);
  EXPECT_EQ(with.stats().min_separation_m, without.stats().min_separation_m);
}

TEST(RouteTest, AdvisedUavHoldsItsAdvisoryUntilResumed) {
  UavState u = Uav(0.0, 0.0, 0.0, 10.0);
  u.route = {Waypoint{0.0, 10000.0, 100.0}};
  SimOptions o;
  o.episode_length_s = 100.0;
  Simulator sim(One(u), o);
  sim.Apply(Advise(30.0));
  EXPECT_FALSE(sim.navigating(0));
  for (int s = 0; s < 10; ++s) sim.Step();
  EXPECT_DOUBLE_EQ(sim.traffic().uavs[0].track_deg, 30.0);
  EXPECT_EQ(sim.stats().advised_uavs, 1);
  EXPECT_EQ(sim.stats().back_on_route_uavs, 0);
  sim.Apply(Advise(RouteTrack(sim.traffic().uavs[0]), /*resume=*/true));
  EXPECT_TRUE(sim.navigating(0));
  EXPECT_EQ(sim.stats().resumes, 1);
  sim.Step();
  EXPECT_TRUE(OnRoute(sim.traffic().uavs[0]));
  EXPECT_EQ(sim.stats().back_on_route_uavs, 1);
  // Off route until the end of second 10, its conflicts' CPA noted at t = 0: 10 s.
  EXPECT_NEAR(sim.stats().time_to_route_sum_s, 10.0, 1e-9);
  // 11 s flown, 110 m; progress: 10 s at 30 deg off (cos 30) plus about one second straight.
  EXPECT_NEAR(sim.stats().advised_flown_m, 110.0, 1e-9);
  EXPECT_GT(sim.stats().advised_progress_m, 100.0 * std::cos(30.0 * kDegToRad));
  EXPECT_LT(sim.stats().advised_progress_m, 100.0 * std::cos(30.0 * kDegToRad) + 10.1);
}

TEST(RouteTest, KeepHeadingLeavesANavigatingUavOnItsRoute) {
  UavState u = Uav(0.0, 0.0, 0.0, 10.0);
  u.route = {Waypoint{0.0, 100.0, 100.0}, Waypoint{1000.0, 100.0, 100.0}};
  Simulator sim(One(u));
  sim.Apply(Advise(0.0));
  EXPECT_TRUE(sim.navigating(0));
  EXPECT_EQ(sim.stats().action_counts[static_cast<int>(Action::kNone)], 1);
  for (int s = 0; s < 12; ++s) sim.Step();
  EXPECT_GT(sim.traffic().uavs[0].track_deg, 80.0);  // turned at its waypoint
  EXPECT_EQ(sim.stats().advised_uavs, 1);
  EXPECT_EQ(sim.stats().back_on_route_uavs, 1);
}

TEST(RouteTest, UnadvisedUavOnItsRouteNavigatesAgainAfterKeepHeading) {
  UavState u = Uav(0.0, 0.0, 0.0, 10.0);
  u.route = {Waypoint{0.0, 100.0, 100.0}, Waypoint{1000.0, 100.0, 100.0}};
  Simulator sim(One(u));
  sim.Apply(Advise(10.0));  // turned off its route
  sim.Step(0.05);
  sim.Apply(Advise(sim.traffic().uavs[0].track_deg));  // keep heading, still within 5 deg
  EXPECT_FALSE(sim.navigating(0));
  sim.Apply(HoldAll(sim.traffic()));  // the conflict is gone: unadvised, on its route
  EXPECT_TRUE(sim.navigating(0));
  for (int s = 0; s < 12; ++s) sim.Step();
  EXPECT_EQ(sim.traffic().uavs[0].route.size(), 1u);
  EXPECT_GT(sim.traffic().uavs[0].track_deg, 80.0);  // turned onto the second leg
  // Off its route, an unadvised UAV keeps holding its advisory until resumed.
  Simulator off(One(u));
  off.Apply(Advise(40.0));
  off.Step();
  off.Apply(HoldAll(off.traffic()));
  EXPECT_FALSE(off.navigating(0));
}

}  // namespace
}  // namespace uavcr
