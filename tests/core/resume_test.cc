#include "core/resume.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "core/angles.h"
#include "core/conflict_graph.h"
#include "core/episode.h"
#include "core/mvp.h"
#include "core/policy_registry.h"
#include "core/scenario.h"

namespace uavcr {
namespace {

UavState Uav(const char* id, double east, double north, double track, double speed,
             double intended) {
  UavState u;
  u.id = std::string(id);
  u.east_m = east;
  u.north_m = north;
  u.alt_m = 100.0;
  u.track_deg = track;
  u.intended_track_deg = intended;
  u.speed_mps = speed;
  const Eigen::Vector2d w = u.position() + VelocityFromTrack(intended, 10000.0);
  u.route = {Waypoint{w.x(), w.y(), 100.0}};
  return u;
}

Decision Resumed(const Traffic& t) {
  const ConflictGraph g = BuildConflictGraph(t, SeparationParams{});
  return ApplyResumption(g, t, HoldAll(t));
}

// A flew 30 deg right of its route (north) to pass B, which flew south; now they are past
// each other, 300 m apart and diverging.
Traffic PastEncounter() {
  Traffic t;
  t.uavs.push_back(Uav("A", 150.0, 0.0, 30.0, 10.0, 0.0));
  t.uavs.push_back(Uav("B", -150.0, 0.0, 180.0, 10.0, 180.0));
  return t;
}

TEST(ResumeTest, ResumesAnOffRouteUavWhoseConflictIsBehindAndWayBackIsFree) {
  const Traffic t = PastEncounter();
  const Decision d = Resumed(t);
  ASSERT_TRUE(d.uavs[0].advised);
  EXPECT_TRUE(d.uavs[0].resume);
  EXPECT_EQ(d.uavs[0].action, Action::kNone);
  EXPECT_NEAR(d.uavs[0].target_track_deg, RouteTrack(t.uavs[0]), 1e-12);
  ASSERT_TRUE(d.uavs[0].predicted_min_separation_m.has_value());
  EXPECT_GE(*d.uavs[0].predicted_min_separation_m, 270.0);
  // B is on its route: unadvised.
  EXPECT_FALSE(d.uavs[1].advised);
  EXPECT_EQ(CountResumes(d), 1);
}

TEST(ResumeTest, NoResumeBeforeTheCpa) {
  Traffic t = PastEncounter();
  // B still ahead of A and closing: their CPA lies ahead.
  t.uavs[1] = Uav("B", 300.0, 260.0, 210.0, 10.0, 210.0);
  const ConflictGraph g = BuildConflictGraph(t, SeparationParams{});
  ASSERT_EQ(g.edges().size(), 1u);
  ASSERT_GT(g.edges()[0].geometry.t_cpa_s, 0.0);
  EXPECT_FALSE(ApplyResumption(g, t, HoldAll(t)).uavs[0].resume);
}

TEST(ResumeTest, NoResumeWhenTheWayBackIsNotFree) {
  Traffic t = PastEncounter();
  // C flies south down A's route, 400 m ahead: on A's current track their LoS would begin
  // after 12 s, beyond the 8 s look-ahead (no edge); turning back north, A would meet it
  // head-on after 10.7 s, inside the 25 s horizon.
  t.uavs.push_back(Uav("C", 150.0, 400.0, 180.0, 5.0, 180.0));
  const ConflictGraph g = BuildConflictGraph(t, SeparationParams{});
  for (const Conflict& c : g.edges()) EXPECT_TRUE(c.a != 0 && c.b != 0);
  const Decision d = ApplyResumption(g, t, HoldAll(t));
  EXPECT_FALSE(d.uavs[0].advised);
  EXPECT_FALSE(d.uavs[0].resume);
}

TEST(ResumeTest, TheTurnAtTheNextWaypointIsPartOfTheWayBack) {
  // A's route turns at (150, 100): back on it, A flies north, enters the waypoint's capture
  // radius at (150, 70) after 7 s and turns toward (1150, 100), nearly east. D hovers at
  // (600, 90), 450 m east of A's way north (free, straight) but on the leg after the turn:
  // inside 270 m about 25 s in, within the 40 s horizon. Turning west instead, the way is free.
  for (const double next_east : {1150.0, -850.0}) {
    Traffic t = PastEncounter();
    t.uavs[0].route = {Waypoint{150.0, 100.0, 100.0}, Waypoint{next_east, 100.0, 100.0}};
    ASSERT_FALSE(OnRoute(t.uavs[0]));
    t.uavs.push_back(Uav("D", 600.0, 90.0, 0.0, 0.0, 0.0));
    t.uavs.back().route.clear();
    const Decision d = Resumed(t);
    EXPECT_EQ(d.uavs[0].resume, next_east < 0.0) << next_east;
  }
}

TEST(ResumeTest, UavOnItsRouteAndNonCooperativeUavsAreNotResumed) {
  Traffic t = PastEncounter();
  t.uavs[0].track_deg = RouteTrack(t.uavs[0]) + 0.5 * kRouteTrackToleranceDeg;
  EXPECT_EQ(CountResumes(Resumed(t)), 0);
  t = PastEncounter();
  t.uavs[0].cooperative = false;
  EXPECT_EQ(CountResumes(Resumed(t)), 0);
}

// A UAV alone on a route of three legs is never advised, yet at each waypoint the decision
// after the capture sees it still on the last leg's track, off its next one: the rule sends it
// a resume toward the next waypoint, where it is turning anyway. The episode counts none of
// these: none handed back a UAV holding an advised track.
TEST(ResumeTest, AResumeSentAtAWaypointTurnIsNotCountedAsAHandBack) {
  Traffic t;
  UavState u = Uav("L", 0.0, 0.0, 90.0, 10.0, 90.0);
  u.route = {Waypoint{200.0, 0.0, 100.0}, Waypoint{200.0, 200.0, 100.0},
             Waypoint{100.0, 200.0, 100.0}};
  t.uavs.push_back(u);
  const std::shared_ptr<const Policy> none =
      PolicyRegistry::Baselines().Make("none", SeparationParams{});
  const ResumePolicy resumed(none);
  int sent = 0;
  const EpisodeResult with = RunEpisode(t, [&](const ConflictGraph& g, const Traffic& now) {
    const Decision d = resumed.Decide(g, now);
    sent += CountResumes(d);
    return d;
  });
  EXPECT_GT(sent, 0);  // the turns were seen as off route: not vacuous
  EXPECT_EQ(with.stats.resumes, 0);
  EXPECT_EQ(with.stats.advised_uavs, 0);
  EXPECT_TRUE(with.final_traffic.uavs[0].route.empty());  // the route was flown to its end
}

TEST(ResumeTest, AdvisedUavsGoBackToTheirRouteAndSolvedRateDoesNotDrop) {
  const std::vector<Scenario> scenarios = EvalScenarios(4, 60, 5, 0);
  auto mvp = std::make_shared<MvpPolicy>();
  const ResumePolicy resumed(mvp);
  std::vector<EpisodeStats> with, without;
  for (const Scenario& s : scenarios) {
    with.push_back(RunEpisode(s.traffic, resumed).stats);
    without.push_back(RunEpisode(s.traffic, *mvp).stats);
  }
  const Summary a = Summarize(with), b = Summarize(without);
  ASSERT_GT(a.advised_uavs, 0);
  EXPECT_GT(a.resumes, 0);
  EXPECT_EQ(b.resumes, 0);
  // Measured 0.88: the rest meet new conflicts near the episode's end, or never find the
  // whole way back free (README "Routes and resumption").
  EXPECT_GT(a.back_on_route_rate, 0.8);
  EXPECT_LT(b.back_on_route_rate, 0.5);
  EXPECT_LT(a.final_abs_deviation_deg, b.final_abs_deviation_deg);
  EXPECT_LT(a.extra_path_fraction, b.extra_path_fraction);
  EXPECT_GE(a.solved, b.solved - 1);
  EXPECT_EQ(resumed.Name(), "mvp+resume");
}

}  // namespace
}  // namespace uavcr
