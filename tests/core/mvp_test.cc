#include "core/mvp.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/angles.h"
#include "core/cpa.h"
#include "core/episode.h"

namespace uavcr {
namespace {

UavState Uav(double east, double north, double track, double speed) {
  UavState u;
  u.east_m = east;
  u.north_m = north;
  u.alt_m = 100.0;
  u.track_deg = track;
  u.intended_track_deg = track;
  u.speed_mps = speed;
  return u;
}

Traffic Make(std::vector<UavState> uavs) {
  Traffic t;
  t.uavs = std::move(uavs);
  return t;
}

TEST(PolicyTest, ActionsAndNames) {
  EXPECT_EQ(ActionDeltaDeg(Action::kLeft), -15.0);
  EXPECT_EQ(ActionDeltaDeg(Action::kNone), 0.0);
  EXPECT_EQ(ActionDeltaDeg(Action::kRight), 15.0);
  EXPECT_EQ(ActionName(Action::kLeft), "LEFT");
  EXPECT_EQ(ActionName(Action::kNone), "NONE");
  EXPECT_EQ(ActionName(Action::kRight), "RIGHT");
}

TEST(PolicyTest, HoldAllAndAdvisedMask) {
  UavState nc = Uav(0.0, 300.0, 180.0, 10.0);
  nc.cooperative = false;
  // 0 and 1 head-on (conflict), 2 far away, 3 non-cooperative in conflict with 0.
  const Traffic traffic = Make(
      {Uav(0.0, 0.0, 0.0, 10.0), Uav(0.0, 350.0, 180.0, 10.0), Uav(9000.0, 0.0, 90.0, 10.0), nc});
  const ConflictGraph graph = BuildConflictGraph(traffic, SeparationParams{});
  ASSERT_GT(graph.Degree(3), 0);
  EXPECT_EQ(AdvisedMask(graph, traffic), (std::vector<bool>{true, true, false, false}));
  const Decision hold = HoldAll(traffic);
  ASSERT_EQ(hold.uavs.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_FALSE(hold.uavs[i].advised);
    EXPECT_EQ(hold.uavs[i].action, Action::kNone);
    EXPECT_EQ(hold.uavs[i].target_track_deg, traffic.uavs[i].track_deg);
  }
  const Decision none = NonePolicy().Decide(graph, traffic);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(none.uavs[i].advised, i < 2);
    EXPECT_EQ(none.uavs[i].action, Action::kNone);
    EXPECT_EQ(none.uavs[i].target_track_deg, traffic.uavs[i].track_deg);
  }
  const Decision mvp = MvpPolicy().Decide(graph, traffic);
  EXPECT_FALSE(mvp.uavs[2].advised);
  EXPECT_FALSE(mvp.uavs[3].advised);
  EXPECT_EQ(mvp.uavs[3].target_track_deg, 180.0);
}

TEST(MvpTest, HeadOnPairBothTurnLeft) {
  // BlueSky's head-on exception pushes each UAV to its own left.
  const Traffic traffic = Make({Uav(0.0, 0.0, 0.0, 10.0), Uav(0.0, 380.0, 180.0, 10.0)});
  const ConflictGraph graph = BuildConflictGraph(traffic, SeparationParams{});
  ASSERT_EQ(graph.edges().size(), 1u);
  const MvpPolicy mvp;
  EXPECT_LT(AngleDiffDeg(mvp.ResolutionTrackDeg(graph, traffic, 0), 0.0), -15.0);
  EXPECT_LT(AngleDiffDeg(mvp.ResolutionTrackDeg(graph, traffic, 1), 180.0), -15.0);
  const Decision d = mvp.Decide(graph, traffic);
  EXPECT_EQ(d.uavs[0].action, Action::kLeft);
  EXPECT_EQ(d.uavs[1].action, Action::kLeft);
  EXPECT_NEAR(d.uavs[0].target_track_deg, 345.0, 1e-9);
  EXPECT_NEAR(d.uavs[1].target_track_deg, 165.0, 1e-9);
}

TEST(MvpTest, PushesAwayFromTheCpaAndScoresByAngle) {
  // The intruder crosses from the right, ahead of the ownship: at CPA (t = 16.5 s) it is
  // 21 m north-west of the ownship. The ownship is pushed south-east (turns right, to pass
  // behind it); the intruder is pushed north-west (turns right too, away from the ownship).
  const UavState own = Uav(0.0, 0.0, 0.0, 10.0);
  const UavState intruder = Uav(150.0, 180.0, 270.0, 10.0);
  const Traffic traffic = Make({own, intruder});
  SeparationParams sep;
  sep.lookahead_s = 20.0;
  const ConflictGraph graph = BuildConflictGraph(traffic, sep);
  ASSERT_EQ(graph.edges().size(), 1u);
  const MvpPolicy mvp;
  const double own_track = mvp.ResolutionTrackDeg(graph, traffic, 0);
  const double intruder_track = mvp.ResolutionTrackDeg(graph, traffic, 1);
  EXPECT_GT(AngleDiffDeg(own_track, 0.0), 15.0);
  EXPECT_GT(AngleDiffDeg(intruder_track, 270.0), 15.0);
  EXPECT_EQ(mvp.Decide(graph, traffic).uavs[0].action, Action::kRight);
  const Decision d = mvp.Decide(graph, traffic);
  for (int i = 0; i < 2; ++i) {
    const double mvp_track = i == 0 ? own_track : intruder_track;
    double best = -1e9;
    for (int a = 0; a < kNumActions; ++a) {
      const double expected = -std::abs(AngleDiffDeg(
          mvp_track, traffic.uavs[i].track_deg + ActionDeltaDeg(static_cast<Action>(a))));
      EXPECT_NEAR(d.uavs[i].scores[a], expected, 1e-4);
      best = std::max(best, expected);
    }
    EXPECT_NEAR(d.uavs[i].scores[static_cast<int>(d.uavs[i].action)], best, 1e-4);
  }
}

TEST(MvpTest, PushesAwayFromTheCpaOfARouteTurn) {
  // The ownship flies north toward a waypoint 150 m ahead and turns there east, onto a leg
  // that rises 30 m over 5 km; the intruder flies west along y = 150. Straight, they pass
  // 318 m apart (no conflict); along the route the ownship meets the intruder almost head-on
  // at t = 24 s, the intruder about 27 m north of it. Each is pushed away from the other's
  // position at that CPA: the ownship south, the intruder north (not along the straight
  // motion's relative position at that time, 319 m to the south-east).
  UavState own = Uav(0.0, 0.0, 0.0, 15.0);
  own.route = {Waypoint{0.0, 150.0, 100.0}, Waypoint{5000.0, 180.0, 100.0}};
  const UavState intruder = Uav(600.0, 150.0, 270.0, 15.0);
  const Traffic traffic = Make({own, intruder});
  SeparationParams sep;
  sep.lookahead_s = 30.0;
  ASSERT_FALSE(ComputePair(own, intruder, sep).conflict);
  const ConflictGraph graph = BuildConflictGraph(traffic, sep);
  ASSERT_EQ(graph.edges().size(), 1u);
  EXPECT_NEAR(graph.edges()[0].geometry.t_cpa_s, 24.0, 0.5);
  const MvpPolicy mvp;
  const auto angle_deg = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * kRadToDeg;
  };
  const Eigen::Vector2d own_push = mvp.ResolutionVelocity(graph, traffic, 0) - own.velocity();
  const Eigen::Vector2d intruder_push =
      mvp.ResolutionVelocity(graph, traffic, 1) - intruder.velocity();
  EXPECT_GT(own_push.norm(), 1.0);
  EXPECT_GT(intruder_push.norm(), 1.0);
  EXPECT_LT(angle_deg(own_push, Eigen::Vector2d(0.0, -1.0)), 3.0);
  EXPECT_LT(angle_deg(intruder_push, Eigen::Vector2d(0.0, 1.0)), 3.0);
}

TEST(MvpTest, ContinuousMvpClearsAHoveringObstacle) {
  // A slow approach to a hovering non-cooperative UAV, from several lateral offsets: flying
  // the MVP track keeps the ownship out of the zone.
  for (double offset : {0.0, 30.0, -60.0, 120.0, -200.0}) {
    UavState obstacle = Uav(0.0, 0.0, 0.0, 0.0);
    obstacle.cooperative = false;
    const Traffic traffic = Make({Uav(offset, -600.0, 0.0, 5.0), obstacle});
    SimOptions options;
    options.separation.lookahead_s = 60.0;
    options.episode_length_s = 240.0;
    const MvpPolicy continuous({.continuous = true, .zone_factor = 1.05});
    const EpisodeResult r = RunEpisode(traffic, continuous, options);
    EXPECT_EQ(r.stats.los_events, 0) << offset;
    EXPECT_GE(r.stats.min_separation_m, 240.0) << offset;
  }
}

TEST(MvpTest, ContinuousFliesTheMvpTrackClamped) {
  const Traffic traffic = Make({Uav(0.0, 0.0, 0.0, 10.0), Uav(0.0, 380.0, 180.0, 10.0)});
  const ConflictGraph graph = BuildConflictGraph(traffic, SeparationParams{});
  MvpOptions options;
  options.continuous = true;
  const MvpPolicy policy(options);
  EXPECT_EQ(policy.Name(), "mvp_continuous");
  const Decision d = policy.Decide(graph, traffic);
  const double mvp_track = policy.ResolutionTrackDeg(graph, traffic, 0);
  const double change = AngleDiffDeg(mvp_track, 0.0);
  EXPECT_NEAR(AngleDiffDeg(d.uavs[0].target_track_deg, 0.0), std::clamp(change, -90.0, 90.0), 1e-9);
  EXPECT_TRUE(d.uavs[0].advised);
}

TEST(MvpTest, ResolvesAHeadOnPairThatNoneDoesNot) {
  const Traffic traffic = Make({Uav(0.0, 0.0, 0.0, 10.0), Uav(3.0, 700.0, 180.0, 10.0)});
  const EpisodeResult none = RunEpisode(traffic, NonePolicy());
  const EpisodeResult mvp = RunEpisode(traffic, MvpPolicy());
  const EpisodeResult cont = RunEpisode(traffic, MvpPolicy({.continuous = true}));
  EXPECT_EQ(none.stats.los_events, 1);
  EXPECT_EQ(none.stats.nmac_events, 1);
  EXPECT_EQ(mvp.stats.los_events, 0);
  EXPECT_GE(mvp.stats.min_separation_m, 240.0);
  EXPECT_GT(mvp.stats.action_counts[static_cast<int>(Action::kLeft)], 0);
  EXPECT_EQ(cont.stats.los_events, 0);
}

TEST(MvpTest, ResolvesForTheStandardOfTheConflictGraph) {
  // A crossing pair seen with R = 240 and with R = 500: the push grows with the zone, so the
  // same resolver object gives a larger turn for the larger standard.
  const Traffic traffic = Make({Uav(0.0, 0.0, 0.0, 10.0), Uav(-300.0, 300.0, 90.0, 10.0)});
  SeparationParams wide;
  wide.radius_m = 500.0;
  wide.lookahead_s = 60.0;
  SeparationParams standard;
  standard.lookahead_s = 60.0;
  const ConflictGraph g240 = BuildConflictGraph(traffic, standard);
  const ConflictGraph g500 = BuildConflictGraph(traffic, wide);
  ASSERT_EQ(g240.edges().size(), 1u);
  ASSERT_EQ(g500.edges().size(), 1u);
  EXPECT_EQ(g500.separation().radius_m, 500.0);
  const MvpPolicy mvp;
  const double turn240 = std::abs(AngleDiffDeg(mvp.ResolutionTrackDeg(g240, traffic, 0), 0.0));
  const double turn500 = std::abs(AngleDiffDeg(mvp.ResolutionTrackDeg(g500, traffic, 0), 0.0));
  EXPECT_GT(turn240, 0.0);
  EXPECT_GT(turn500, turn240);
}

TEST(MvpTest, ActionOfScoresBreaksTiesToNoneThenLeft) {
  EXPECT_EQ(MvpActionOfScores({-5.0f, -5.0f, -5.0f}), Action::kNone);
  EXPECT_EQ(MvpActionOfScores({-1.0f, -5.0f, -1.0f}), Action::kLeft);
  EXPECT_EQ(MvpActionOfScores({-9.0f, -5.0f, -1.0f}), Action::kRight);
  EXPECT_EQ(MvpActionOfScores({-9.0f, -5.0f, -5.0f}), Action::kNone);
}

TEST(MvpTest, ContinuousIsSaidByThePolicy) {
  EXPECT_FALSE(NonePolicy().continuous());
  EXPECT_FALSE(MvpPolicy().continuous());
  EXPECT_TRUE(MvpPolicy({.continuous = true}).continuous());
}

}  // namespace
}  // namespace uavcr
