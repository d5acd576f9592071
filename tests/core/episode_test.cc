#include "core/episode.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/angles.h"
#include "core/detection.h"
#include "core/mvp.h"

namespace uavcr {
namespace {

Scenario Generated(int n, uint64_t index) {
  ScenarioParams params;
  params.target = n;
  return GenerateScenario(params, ScenarioSeed(SeedDomain::kEval, 7, index));
}

TEST(EpisodeTest, UnmitigatedEpisodeFliesStraightForSixtySeconds) {
  const Scenario s = Generated(3, 0);
  const EpisodeResult r = RunEpisode(s.traffic, NonePolicy(), SimOptions{}, true);
  EXPECT_EQ(r.stats.decisions, 30);
  ASSERT_EQ(r.trace.size(), 30u);
  for (int k = 0; k < 30; ++k) EXPECT_NEAR(r.trace[k].time_s, 2.0 * k, 1e-9);
  ASSERT_EQ(r.final_traffic.size(), 3);
  for (int i = 0; i < 3; ++i) {
    const UavState& a = s.traffic.uavs[i];
    const UavState& b = r.final_traffic.uavs[i];
    EXPECT_NEAR(b.east_m, a.east_m + a.velocity().x() * 60.0, 1e-6);
    EXPECT_NEAR(b.north_m, a.north_m + a.velocity().y() * 60.0, 1e-6);
  }
  EXPECT_FALSE(r.stats.solved());  // every generated scenario has a conflict at 15 s
  EXPECT_EQ(r.stats.action_counts[static_cast<int>(Action::kLeft)], 0);
  EXPECT_EQ(r.stats.action_counts[static_cast<int>(Action::kRight)], 0);
  EXPECT_GT(r.stats.action_counts[static_cast<int>(Action::kNone)], 0);
  EXPECT_EQ(r.stats.mean_abs_deviation_deg, 0.0);
}

TEST(EpisodeTest, DecideSeesTheGraphOfTheSimulatorsSeparation) {
  const Scenario s = Generated(4, 1);
  SimOptions options;
  options.separation.lookahead_s = 25.0;
  int calls = 0;
  const DecideFn decide = [&](const ConflictGraph& graph, const Traffic& traffic) {
    ++calls;
    EXPECT_EQ(graph.num_nodes(), traffic.size());
    const std::vector<Conflict> expected = DetectAllPairs(traffic, options.separation);
    EXPECT_EQ(graph.edges().size(), expected.size());
    for (size_t e = 0; e < expected.size() && e < graph.edges().size(); ++e) {
      EXPECT_EQ(graph.edges()[e].a, expected[e].a);
      EXPECT_EQ(graph.edges()[e].b, expected[e].b);
    }
    return HoldAll(traffic);
  };
  const EpisodeResult r = RunEpisode(s.traffic, decide, options, true);
  EXPECT_EQ(calls, 30);
  // With a 25 s look-ahead the intended conflicts (t_in = 15 s) are seen at t = 0.
  EXPECT_GE(r.trace.front().conflicts.size(), 3u);
}

TEST(EpisodeTest, SeededRunsAreIdentical) {
  const MvpPolicy mvp;
  for (uint64_t index = 0; index < 20; ++index) {
    const EpisodeResult a = RunEpisode(Generated(4, index).traffic, mvp);
    const EpisodeResult b = RunEpisode(Generated(4, index).traffic, mvp);
    EXPECT_EQ(a.stats.los_events, b.stats.los_events);
    EXPECT_EQ(a.stats.los_steps, b.stats.los_steps);
    EXPECT_EQ(a.stats.nmac_events, b.stats.nmac_events);
    EXPECT_EQ(a.stats.min_separation_m, b.stats.min_separation_m);
    EXPECT_EQ(a.stats.action_counts, b.stats.action_counts);
    EXPECT_EQ(a.stats.deviation_sum_deg, b.stats.deviation_sum_deg);
    for (int i = 0; i < a.final_traffic.size(); ++i) {
      EXPECT_EQ(a.final_traffic.uavs[i].east_m, b.final_traffic.uavs[i].east_m);
      EXPECT_EQ(a.final_traffic.uavs[i].track_deg, b.final_traffic.uavs[i].track_deg);
    }
  }
}

TEST(EpisodeTest, SummarizeAggregatesThePapersFigures) {
  EpisodeStats a;
  a.los_events = 2;
  a.los_steps = 5;
  a.nmac_events = 1;
  a.min_separation_m = 3.0;
  a.action_counts = {3, 1, 0};
  a.deviation_sum_deg = 30.0;
  a.deviation_samples = 10;
  EpisodeStats b;
  b.min_separation_m = 250.0;
  b.action_counts = {1, 3, 2};
  b.deviation_sum_deg = 0.0;
  b.deviation_samples = 20;
  const Summary s = Summarize({a, b});
  EXPECT_EQ(s.episodes, 2);
  EXPECT_EQ(s.solved, 1);
  EXPECT_DOUBLE_EQ(s.solved_rate, 0.5);
  EXPECT_DOUBLE_EQ(s.los_per_episode, 1.0);
  EXPECT_DOUBLE_EQ(s.los_steps_per_episode, 2.5);
  EXPECT_EQ(s.nmac_episodes, 1);
  EXPECT_EQ(s.nmac_events, 1);
  EXPECT_DOUBLE_EQ(s.mean_abs_deviation_deg, 1.0);
  EXPECT_DOUBLE_EQ(s.min_separation_m, 3.0);
  EXPECT_EQ(s.total_actions, 10);
  EXPECT_DOUBLE_EQ(s.action_frequency[0], 0.4);
  EXPECT_DOUBLE_EQ(s.action_frequency[1], 0.4);
  EXPECT_DOUBLE_EQ(s.action_frequency[2], 0.2);
  EXPECT_EQ(Summarize({}).episodes, 0);
  EXPECT_EQ(Summarize({}).min_separation_m, std::numeric_limits<double>::infinity());
  EXPECT_EQ(Summarize({EpisodeStats{}}).min_separation_m, std::numeric_limits<double>::infinity());
}

TEST(EpisodeTest, MvpSolvesClearlyMoreEpisodesThanNone) {
  for (int n : {3, 4}) {
    std::vector<EpisodeStats> none, mvp;
    for (uint64_t index = 0; index < 200; ++index) {
      const Traffic traffic = Generated(n, index).traffic;
      none.push_back(RunEpisode(traffic, NonePolicy()).stats);
      mvp.push_back(RunEpisode(traffic, MvpPolicy()).stats);
    }
    const Summary s_none = Summarize(none);
    const Summary s_mvp = Summarize(mvp);
    EXPECT_EQ(s_none.solved, 0) << n;  // Algorithm 1 puts every scenario in conflict
    EXPECT_GE(s_mvp.solved_rate, s_none.solved_rate + 0.3) << n;
    EXPECT_LT(s_mvp.los_per_episode, s_none.los_per_episode) << n;
  }
}

}  // namespace
}  // namespace uavcr
