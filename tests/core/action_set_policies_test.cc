// The baselines, the shield and resumption with every built-in action set (issue 13): each
// decision is an action of the policy's set, commanded as the set says, and the shield keeps
// the pairs it can separated with whatever actions the set has.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "core/action_set.h"
#include "core/angles.h"
#include "core/conflict_graph.h"
#include "core/episode.h"
#include "core/mvp.h"
#include "core/policy_registry.h"
#include "core/resume.h"
#include "core/scenario.h"
#include "core/shield.h"
#include "core/simulator.h"
#include "tests/support/uav_builder.h"

namespace uavcr {
namespace {

using test_support::LevelUav;

class ActionSetPolicies : public testing::TestWithParam<std::string> {
 protected:
  const ActionSet& set() const { return *ActionSet::Builtin(GetParam()); }
};

// Every advised decision names an action of the set and commands what the set says.
void ExpectDecisionsOfTheSet(const ActionSet& set, const Traffic& t, const Decision& d,
                             bool continuous, const std::string& where) {
  ASSERT_EQ(d.uavs.size(), t.uavs.size()) << where;
  for (size_t i = 0; i < d.uavs.size(); ++i) {
    const UavDecision& u = d.uavs[i];
    EXPECT_EQ(u.scores.size(), set.size()) << where << " uav " << i;
    if (!u.advised || u.resume) continue;
    // The unmitigated policy holds everything as it is, vertical speed included.
    const bool holds = u.action == Action::kNone && !u.target_speed_mps &&
                       !u.target_vertical_speed_mps && u.target_track_deg == t.uavs[i].track_deg;
    if (holds) continue;
    const int a = ActionIndex(u.action);
    ASSERT_GE(a, 0) << where;
    ASSERT_LT(a, set.size()) << where;
    if (continuous && !u.shield_changed) continue;
    const ActionCommand c = set.Command(t.uavs[i], a);
    EXPECT_EQ(u.target_track_deg, c.track_deg) << where << " uav " << i;
    EXPECT_EQ(u.target_vertical_speed_mps, c.vertical_speed_mps) << where << " uav " << i;
    if (set[a].speed_change_mps != 0.0) {
      EXPECT_EQ(u.target_speed_mps, c.speed_mps) << where << " uav " << i;
    } else {
      EXPECT_FALSE(u.target_speed_mps.has_value()) << where << " uav " << i;
    }
  }
}

TEST_P(ActionSetPolicies, MvpPicksTheActionNearestTheResolverAmongTheSets) {
  const PolicyRegistry baselines = PolicyRegistry::BaselinesFor(set());
  SeparationParams sep;
  sep.lookahead_s = 20.0;
  for (const std::string& name : baselines.Names()) {
    const std::unique_ptr<Policy> policy = baselines.Make(name, sep);
    ASSERT_EQ(policy->actions(), set()) << name;
    int advised = 0;
    for (const Scenario& s : EvalScenarios(4, 30, 77, 1)) {
      const ConflictGraph g = BuildConflictGraph(s.traffic, sep);
      const Decision d = policy->Decide(g, s.traffic);
      ExpectDecisionsOfTheSet(set(), s.traffic, d, policy->continuous(), name);
      for (const UavDecision& u : d.uavs) {
        if (!u.advised || name == kNonePolicyName) continue;
        ++advised;
        // The chosen action has the best score (ties: NONE, then the lowest index).
        for (int a = 0; a < set().size(); ++a) {
          EXPECT_LE(u.scores[a], u.scores[ActionIndex(u.action)]) << name;
        }
      }
    }
    if (name != kNonePolicyName) {
      EXPECT_GT(advised, 0) << name;
    }
  }
}

TEST_P(ActionSetPolicies, EpisodesFlyEveryPolicyWithTheSet) {
  const PolicyRegistry baselines = PolicyRegistry::BaselinesFor(set());
  SimOptions sim;
  sim.separation.lookahead_s = 20.0;
  for (const std::string& name : {std::string("mvp"), std::string("none")}) {
    const std::shared_ptr<const Policy> inner(baselines.Make(name, sim.separation));
    const ShieldPolicy shielded(inner);
    const ResumePolicy resumed(std::make_shared<ShieldPolicy>(inner));
    EXPECT_EQ(shielded.actions(), set());
    EXPECT_EQ(resumed.actions(), set());
    std::vector<EpisodeStats> stats;
    for (const Scenario& s : EvalScenarios(3, 10, 11, 0)) {
      const auto decide = [&](const ConflictGraph& g, const Traffic& t) {
        const Decision d = resumed.Decide(g, t);
        ExpectDecisionsOfTheSet(set(), t, d, false, name + "+shield+resume");
        return d;
      };
      stats.push_back(RunEpisode(s.traffic, decide, sim).stats);
      // Counts only where the set has actions.
      for (int a = set().size(); a < kMaxActions; ++a) {
        EXPECT_EQ(stats.back().action_counts[static_cast<size_t>(a)], 0);
      }
    }
    const Summary summary = Summarize(stats, set());
    ASSERT_EQ(summary.action_names.size(), static_cast<size_t>(set().size()));
    // By names alone (what a client knows from the advisories), the same figures.
    const Summary by_name = Summarize(stats, summary.action_names);
    EXPECT_EQ(by_name.action_frequency, summary.action_frequency);
    EXPECT_EQ(by_name.total_actions, summary.total_actions);
    double share = 0.0;
    for (int a = 0; a < set().size(); ++a) share += summary.action_frequency[a];
    if (summary.total_actions > 0) {
      EXPECT_NEAR(share, 1.0, 1e-9);
    }
  }
}

TEST_P(ActionSetPolicies, ShieldResolvesAHeadOnPairWithTheSetsActions) {
  // LoS in 13 s unless someone acts; the shield acts for `none` with the set's actions.
  Traffic t;
  t.uavs = {LevelUav("A", 0, 0, 90, 10), LevelUav("B", 500, 0, 270, 10)};
  SimOptions sim;
  sim.separation.lookahead_s = 30.0;
  const std::shared_ptr<const Policy> none = std::make_shared<NonePolicy>(set());
  EXPECT_GT(RunEpisode(t, *none, sim).stats.los_events, 0);
  const ShieldPolicy shield(none);
  const Decision d = shield.Decide(BuildConflictGraph(t, sim.separation), t);
  ExpectDecisionsOfTheSet(set(), t, d, false, "first decision");
  bool changed = false;
  for (const UavDecision& u : d.uavs) changed = changed || u.shield_changed;
  EXPECT_TRUE(changed);
  const EpisodeStats stats = RunEpisode(t, shield, sim).stats;
  EXPECT_EQ(stats.los_events, 0);
  EXPECT_EQ(stats.nmac_events, 0);
  // Deterministic.
  const Decision again = shield.Decide(BuildConflictGraph(t, sim.separation), t);
  for (size_t i = 0; i < d.uavs.size(); ++i) {
    EXPECT_EQ(d.uavs[i].action, again.uavs[i].action);
    EXPECT_EQ(d.uavs[i].target_track_deg, again.uavs[i].target_track_deg);
    EXPECT_EQ(d.uavs[i].predicted_min_separation_m, again.uavs[i].predicted_min_separation_m);
  }
}

INSTANTIATE_TEST_SUITE_P(Builtins, ActionSetPolicies,
                         testing::Values("paper", "turns15_45", "paper_speed", "paper_climb",
                                         "turns15_45_speed"));

// A climb gives vertical separation where no turn could in time: a head-on pair at 5 m/s,
// 310 m apart (LoS in 7 s), cannot turn 240 m apart, but one climbing and the other
// descending at 2.5 m/s have the 30 m half-height between them after 6 s.
TEST(ActionSetShield, VerticalActionsResolveWhatTurnsCannot) {
  Traffic t;
  t.uavs = {LevelUav("A", 0, 0, 90, 5), LevelUav("B", 310, 0, 270, 5)};
  SeparationParams sep;
  sep.lookahead_s = 30.0;
  const ConflictGraph g = BuildConflictGraph(t, sep);
  const ShieldPolicy paper(std::make_shared<NonePolicy>(ActionSet::Paper()));
  const ShieldPolicy climb(std::make_shared<NonePolicy>(*ActionSet::Builtin("paper_climb")));
  const Decision dp = paper.Decide(g, t);
  const Decision dc = climb.Decide(g, t);
  EXPECT_EQ(dp.unresolvable_components, 1);
  EXPECT_EQ(dc.unresolvable_components, 0);
  bool vertical = false;
  for (const UavDecision& u : dc.uavs) {
    vertical = vertical || (u.target_vertical_speed_mps && *u.target_vertical_speed_mps != 0.0);
  }
  EXPECT_TRUE(vertical);
}

}  // namespace
}  // namespace uavcr
