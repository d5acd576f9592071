#include "core/shield.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "core/action_set.h"
#include "core/angles.h"
#include "core/city.h"
#include "core/conflict_graph.h"
#include "core/dgn_eigen.h"
#include "core/episode.h"
#include "core/features.h"
#include "core/flight_path.h"
#include "core/fork_join.h"
#include "core/mvp.h"
#include "core/policy_registry.h"
#include "core/scenario.h"
#include "core/simulator.h"
#include "tests/support/small_dgn.h"

namespace uavcr {
namespace {

uint64_t Bits(double x) { return std::bit_cast<uint64_t>(x); }

UavState Uav(const char* id, double east, double north, double track, double speed,
             bool cooperative = true) {
  UavState u;
  u.id = id;
  u.east_m = east;
  u.north_m = north;
  u.alt_m = 100.0;
  u.track_deg = track;
  u.intended_track_deg = track;
  u.speed_mps = speed;
  u.cooperative = cooperative;
  return u;
}

Traffic Make(std::vector<UavState> uavs) {
  Traffic t;
  t.uavs = std::move(uavs);
  return t;
}

// The tests detect conflicts further ahead than the paper's 8 s, so that the geometries below
// stay readable; the shield reads the standard from the graph.
SeparationParams Standard() {
  SeparationParams s;
  s.lookahead_s = 30.0;
  return s;
}

std::shared_ptr<const Policy> Shielded(std::string_view inner, ShieldOptions options = {}) {
  return std::make_shared<ShieldPolicy>(PolicyRegistry::Baselines().Make(inner, Standard()),
                                        options);
}

// An inner policy that proposes fixed target tracks for the UAVs in conflict.
class FixedPolicy final : public Policy {
 public:
  explicit FixedPolicy(std::map<std::string, double> target_deg) : target_(std::move(target_deg)) {}
  std::string Name() const override { return "fixed"; }
  bool continuous() const override { return true; }
  Decision Decide(const ConflictGraph& graph, const Traffic& traffic) const override {
    Decision d = HoldAll(traffic);
    const std::vector<bool> advised = AdvisedMask(graph, traffic);
    for (int i = 0; i < traffic.size(); ++i) {
      if (!advised[i]) continue;
      UavDecision& u = d.uavs[i];
      u.advised = true;
      const auto it = target_.find(traffic.uavs[i].id);
      if (it == target_.end()) continue;
      u.target_track_deg = it->second;
      const double change = AngleDiffDeg(it->second, traffic.uavs[i].track_deg);
      u.action = change < 0.0 ? Action::kLeft : change > 0.0 ? Action::kRight : Action::kNone;
      u.scores = {0.25f, -1.5f, 3.0f};
    }
    return d;
  }

 private:
  std::map<std::string, double> target_;
};

// Flies `initial` with `policy` for `seconds` and returns the smallest horizontal distance of
// any pair with a cooperative UAV, in continuous time: each decision interval is checked with
// PassPair on the commands the simulator flies; los_intervals counts (pair, interval)s in LoS.
struct Flight {
  double min_separation_m = std::numeric_limits<double>::infinity();
  int los_intervals = 0;
  std::vector<Traffic> traffic;  // before each decision
  std::vector<Decision> decisions;
};

Flight Fly(const Traffic& initial, const Policy& policy, double seconds) {
  SimOptions sim;
  sim.separation = Standard();
  sim.episode_length_s = seconds;
  Flight flight;
  const auto decide = [&](const ConflictGraph& graph, const Traffic& traffic) {
    Decision d = policy.Decide(graph, traffic);
    std::vector<FlightPath> paths;
    for (int i = 0; i < traffic.size(); ++i) {
      const UavState& u = traffic.uavs[i];
      const bool advised = d.uavs[i].advised && u.cooperative;
      paths.push_back(PlanFlight(u, advised ? d.uavs[i].target_track_deg : u.track_deg,
                                 sim.yaw_rate_deg_per_s, sim.decision_interval_s));
    }
    for (int a = 0; a < traffic.size(); ++a) {
      for (int b = a + 1; b < traffic.size(); ++b) {
        if (!traffic.uavs[a].cooperative && !traffic.uavs[b].cooperative) continue;
        const PairPassage p = PassPair(paths[a], paths[b], sim.separation);
        flight.min_separation_m = std::min(flight.min_separation_m, p.min_distance_m);
        if (p.los) ++flight.los_intervals;
      }
    }
    flight.traffic.push_back(traffic);
    flight.decisions.push_back(d);
    return d;
  };
  RunEpisode(initial, decide, sim);
  return flight;
}

// Whether the pair loses separation when `uav` commands `track_deg` once and then holds it
// (the other holding its track), over `seconds`.
bool LosesSeparationAfterOneCommand(const Traffic& t, int uav, double track_deg, double seconds) {
  const FlightPath a = PlanFlight(t.uavs[uav], track_deg, kMaxYawRateDegPerS, seconds);
  const FlightPath b =
      PlanFlight(t.uavs[1 - uav], t.uavs[1 - uav].track_deg, kMaxYawRateDegPerS, seconds);
  return PassPair(a, b, Standard()).los;
}

TEST(ShieldTest, NameAppendsShield) {
  EXPECT_EQ(Shielded("none")->Name(), "none+shield");
  EXPECT_EQ(Shielded("mvp")->Name(), "mvp+shield");
  EXPECT_EQ(Shielded("mvp_continuous")->Name(), "mvp_continuous+shield");
}

TEST(ShieldTest, RejectsUnusableOptions) {
  const std::shared_ptr<const Policy> none = std::make_shared<NonePolicy>();
  EXPECT_THROW(ShieldPolicy(nullptr), std::invalid_argument);
  ShieldOptions o;
  o.max_turns = 0;
  EXPECT_THROW(ShieldPolicy(none, o), std::invalid_argument);
  o = {};
  o.horizon_s = 5.0;  // 4 turns need more than 3 decisions of 2 s
  EXPECT_THROW(ShieldPolicy(none, o), std::invalid_argument);
  o = {};
  o.search_budget = 0;
  EXPECT_THROW(ShieldPolicy(none, o), std::invalid_argument);
  o = {};
  o.comfort_margin_m = -1.0;
  EXPECT_THROW(ShieldPolicy(none, o), std::invalid_argument);
}

TEST(ShieldTest, NoConflictPassesTheInnerDecisionThrough) {
  const Traffic t = Make({Uav("A", 0, 0, 0, 10), Uav("B", 5000, 0, 0, 10)});
  const ConflictGraph g = BuildConflictGraph(t, Standard());
  const Decision d = Shielded("mvp")->Decide(g, t);
  ASSERT_EQ(d.uavs.size(), 2u);
  for (const UavDecision& u : d.uavs) {
    EXPECT_FALSE(u.advised);
    EXPECT_FALSE(u.shield_changed);
    EXPECT_FALSE(u.predicted_min_separation_m.has_value());
  }
  EXPECT_EQ(d.unresolvable_components, 0);
}

// Converging with a 200 m CPA (a conflict); both turning right 15 deg and holding opens it
// beyond R, so that proposal goes out exactly as the inner policy made it.
TEST(ShieldTest, SafeProposalIsKeptBitForBit) {
  const Traffic t = Make({Uav("A", 0, 0, 90, 10), Uav("B", 400, 200, 270, 10)});
  const ConflictGraph g = BuildConflictGraph(t, Standard());
  ASSERT_EQ(g.edges().size(), 1u);
  // Continuous-style targets (not a multiple of 15 deg) must survive untouched too.
  const auto inner =
      std::make_shared<FixedPolicy>(std::map<std::string, double>{{"A", 105.0}, {"B", 291.5}});
  const ShieldPolicy shield(inner);
  const Decision want = inner->Decide(g, t);
  const Decision got = shield.Decide(g, t);
  ASSERT_EQ(got.uavs.size(), want.uavs.size());
  for (size_t i = 0; i < got.uavs.size(); ++i) {
    const UavDecision& x = got.uavs[i];
    const UavDecision& y = want.uavs[i];
    EXPECT_EQ(x.advised, y.advised);
    EXPECT_EQ(x.action, y.action);
    EXPECT_EQ(Bits(x.target_track_deg), Bits(y.target_track_deg));
    for (int a = 0; a < kNumActions; ++a) EXPECT_EQ(x.scores[a], y.scores[a]);
    EXPECT_FALSE(x.shield_changed);
    ASSERT_TRUE(x.predicted_min_separation_m.has_value());
    EXPECT_GE(*x.predicted_min_separation_m, kSelfSeparationRadiusM);
  }
  EXPECT_EQ(got.unresolvable_components, 0);
}

TEST(ShieldTest, HeadOnPairProposedNoneGetsAResolvingTurn) {
  // LoS in 13 s, inside the default 20 s horizon.
  const Traffic t = Make({Uav("A", 0, 0, 90, 10), Uav("B", 500, 0, 270, 10)});
  const ConflictGraph g = BuildConflictGraph(t, Standard());
  ASSERT_EQ(g.edges().size(), 1u);
  const auto shield = Shielded("none");
  const Decision d = shield->Decide(g, t);
  bool turned = false;
  for (const UavDecision& u : d.uavs) {
    ASSERT_TRUE(u.advised);
    ASSERT_TRUE(u.predicted_min_separation_m.has_value());
    EXPECT_GE(*u.predicted_min_separation_m, kSelfSeparationRadiusM);
    if (u.action != Action::kNone) {
      turned = true;
      EXPECT_TRUE(u.shield_changed);
    }
  }
  EXPECT_TRUE(turned);
  EXPECT_EQ(d.unresolvable_components, 0);
  // Re-planned every decision, the closed loop keeps the pair separated.
  const Flight unshielded = Fly(t, NonePolicy(), 60.0);
  EXPECT_GT(unshielded.los_intervals, 0);
  const Flight f = Fly(t, *shield, 60.0);
  EXPECT_EQ(f.los_intervals, 0);
  EXPECT_GE(f.min_separation_m, kSelfSeparationRadiusM);
}

// A slow non-cooperative intruder head-on: one 15 deg turn and holding is not enough on
// either side, but turning again at the next decisions is, so the shield must see beyond the
// first decision to pick it.
TEST(ShieldTest, MultiDecisionPlanSolvesWhatOneTurnCannot) {
  const double own_speed = 12.0;
  const double d = 500.0;
  const Traffic t =
      Make({Uav("A", 0, 0, 90, own_speed), Uav("B", d + 5.0 * d / own_speed, 0, 270, 5, false)});
  const auto shield = Shielded("none");
  const Flight f = Fly(t, *shield, 40.0);
  EXPECT_EQ(f.los_intervals, 0);
  EXPECT_GE(f.min_separation_m, kSelfSeparationRadiusM);
  // The first intervention turns where one turn and holding loses separation either way, and
  // a later decision turns the same way again.
  size_t first = 0;
  while (first < f.decisions.size() && !f.decisions[first].uavs[0].shield_changed) ++first;
  ASSERT_LT(first, f.decisions.size());
  const Traffic& then = f.traffic[first];
  const Action turn = f.decisions[first].uavs[0].action;
  ASSERT_NE(turn, Action::kNone);
  EXPECT_TRUE(LosesSeparationAfterOneCommand(then, 0, then.uavs[0].track_deg - 15.0, 40.0));
  EXPECT_TRUE(LosesSeparationAfterOneCommand(then, 0, then.uavs[0].track_deg + 15.0, 40.0));
  int same_way = 0;
  for (size_t k = first + 1; k < f.decisions.size(); ++k) {
    same_way += f.decisions[k].uavs[0].action == turn ? 1 : 0;
  }
  EXPECT_GE(same_way, 1);
  // The intruder is never advised.
  for (const Decision& dec : f.decisions) {
    EXPECT_FALSE(dec.uavs[1].shield_changed);
    EXPECT_FALSE(dec.uavs[1].predicted_min_separation_m.has_value());
  }
}

TEST(ShieldTest, NonCooperativeCrossingIntruderIsAvoided) {
  // The intruder crosses from the south, aimed at the ownship's position after 30 s.
  const Traffic t = Make({Uav("A", 0, 0, 90, 10), Uav("N", 300, -300, 0, 10, false)});
  const ConflictGraph g = BuildConflictGraph(t, Standard());
  ASSERT_EQ(g.edges().size(), 1u);
  const Flight unshielded = Fly(t, NonePolicy(), 60.0);
  EXPECT_GT(unshielded.los_intervals, 0);
  const Flight f = Fly(t, *Shielded("mvp"), 60.0);
  EXPECT_EQ(f.los_intervals, 0);
  for (const Decision& dec : f.decisions) {
    EXPECT_FALSE(dec.uavs[1].advised);
    EXPECT_EQ(Bits(dec.uavs[1].target_track_deg), Bits(t.uavs[1].track_deg));
  }
}

TEST(ShieldTest, UnresolvableConflictIsCounted) {
  // Head-on at 15 m/s each, 300 m apart: LoS in 2 s whatever anyone does.
  const Traffic t = Make({Uav("A", 0, 0, 90, 15), Uav("B", 300, 0, 270, 15)});
  const ConflictGraph g = BuildConflictGraph(t, Standard());
  const Decision d = Shielded("mvp")->Decide(g, t);
  EXPECT_EQ(d.unresolvable_components, 1);
  for (const UavDecision& u : d.uavs) {
    ASSERT_TRUE(u.predicted_min_separation_m.has_value());
    EXPECT_LT(*u.predicted_min_separation_m, kSelfSeparationRadiusM);
  }
  // A resolvable pair elsewhere is not counted.
  Traffic two = t;
  two.uavs.push_back(Uav("C", 0, 5000, 90, 10));
  two.uavs.push_back(Uav("D", 700, 5000, 270, 10));
  EXPECT_EQ(
      Shielded("mvp")->Decide(BuildConflictGraph(two, Standard()), two).unresolvable_components, 1);
}

TEST(ShieldTest, VerifyOfTheInnerProposalIsDecide) {
  // The two stages the service times apart give Decide's result bit for bit.
  const Traffic t = Make({Uav("A", 0, 0, 90, 10), Uav("B", 500, 0, 270, 10),
                          Uav("C", 250, -250, 0, 10), Uav("D", 3000, 0, 90, 10)});
  const ConflictGraph g = BuildConflictGraph(t, Standard());
  for (const char* inner : {"none", "mvp", "mvp_continuous"}) {
    const std::shared_ptr<const ShieldPolicy> shield =
        MakeShielded(PolicyRegistry::Baselines().Make(inner, Standard()));
    const Decision whole = shield->Decide(g, t);
    const Decision staged = shield->Verify(g, t, shield->inner().Decide(g, t));
    ASSERT_EQ(whole.uavs.size(), staged.uavs.size()) << inner;
    EXPECT_EQ(whole.unresolvable_components, staged.unresolvable_components) << inner;
    for (size_t i = 0; i < whole.uavs.size(); ++i) {
      EXPECT_EQ(whole.uavs[i].action, staged.uavs[i].action) << inner << " " << i;
      EXPECT_EQ(Bits(whole.uavs[i].target_track_deg), Bits(staged.uavs[i].target_track_deg));
      EXPECT_EQ(whole.uavs[i].shield_changed, staged.uavs[i].shield_changed);
      EXPECT_EQ(whole.uavs[i].predicted_min_separation_m,
                staged.uavs[i].predicted_min_separation_m);
    }
  }
  EXPECT_THROW(MakeShielded(PolicyRegistry::Baselines().Make("mvp", Standard()))
                   ->Verify(g, t, Decision{}),
               std::logic_error);
}

TEST(ShieldTest, EpisodesCountOverridesAndUnresolvableComponents) {
  // "none" proposes holding a head-on course: the shield overrides it; the simulator counts
  // the changed advisories, and the unresolvable head-on pair at 15 m/s 300 m apart.
  SimOptions sim;
  sim.separation = Standard();
  const Traffic resolvable = Make({Uav("A", 0, 0, 90, 10), Uav("B", 800, 0, 270, 10)});
  const EpisodeStats a = RunEpisode(resolvable, *Shielded("none"), sim).stats;
  EXPECT_GT(a.shield_overrides, 0);
  EXPECT_EQ(a.unresolvable_components, 0);
  EXPECT_EQ(RunEpisode(resolvable, *PolicyRegistry::Baselines().Make("none", Standard()), sim)
                .stats.shield_overrides,
            0);
  const Traffic hopeless = Make({Uav("A", 0, 0, 90, 15), Uav("B", 300, 0, 270, 15)});
  const EpisodeStats b = RunEpisode(hopeless, *Shielded("mvp"), sim).stats;
  EXPECT_GE(b.unresolvable_components, 1);
  const Summary s = Summarize({a, b});
  EXPECT_EQ(s.shield_overrides, a.shield_overrides + b.shield_overrides);
  EXPECT_EQ(s.unresolvable_components, a.unresolvable_components + b.unresolvable_components);
}

TEST(ShieldTest, RegisteredTwinsAreTheInnerPoliciesShielded) {
  PolicyRegistry registry = PolicyRegistry::Baselines();
  RegisterShielded(&registry);
  EXPECT_EQ(registry.Names(),
            (std::vector<std::string>{"none", "mvp", "mvp_continuous", "none+shield", "mvp+shield",
                                      "mvp_continuous+shield"}));
  const std::unique_ptr<Policy> p = registry.Make("mvp_continuous+shield", Standard());
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->Name(), "mvp_continuous+shield");
  EXPECT_TRUE(p->continuous());
  const auto* shield = dynamic_cast<const ShieldPolicy*>(p.get());
  ASSERT_NE(shield, nullptr);
  EXPECT_EQ(shield->inner().Name(), "mvp_continuous");
}

TEST(ShieldTest, ContinuousProposalIsReplacedByADiscreteTurn) {
  // The proposal (a 3 deg nudge held) does not resolve the head-on pair: what goes out is one
  // of the three discrete actions, with the action's target track.
  const Traffic t = Make({Uav("A", 0, 0, 90, 10), Uav("B", 500, 0, 270, 10)});
  const ConflictGraph g = BuildConflictGraph(t, Standard());
  const ShieldPolicy shield(
      std::make_shared<FixedPolicy>(std::map<std::string, double>{{"A", 93.0}, {"B", 273.0}}));
  const Decision d = shield.Decide(g, t);
  bool changed = false;
  for (int i = 0; i < 2; ++i) {
    const UavDecision& u = d.uavs[i];
    if (!u.shield_changed) continue;
    changed = true;
    EXPECT_EQ(Bits(u.target_track_deg),
              Bits(WrapDeg360(t.uavs[i].track_deg + ActionDeltaDeg(u.action))));
  }
  EXPECT_TRUE(changed);
  EXPECT_EQ(d.unresolvable_components, 0);
}

TEST(ShieldTest, SeparationStandardComesWithTheGraph) {
  // A 200 m CPA: a loss of separation under 240 m, none under 150 m.
  const Traffic t = Make({Uav("A", 0, 0, 90, 10), Uav("B", 400, 200, 270, 10)});
  SeparationParams narrow = Standard();
  narrow.radius_m = 150.0;
  std::vector<Conflict> edges = DetectConflicts(t, Standard());
  ASSERT_EQ(edges.size(), 1u);
  const auto shield = Shielded("none");
  // The graph says 150 m: holding is safe, nothing changes.
  const Decision with_graph = shield->Decide(ConflictGraph(2, edges, narrow), t);
  EXPECT_FALSE(with_graph.uavs[0].shield_changed);
  EXPECT_FALSE(with_graph.uavs[1].shield_changed);
  // No standard on the graph: the options' 240 m apply and the shield turns someone.
  const Decision from_options = shield->Decide(ConflictGraph(2, edges), t);
  EXPECT_TRUE(from_options.uavs[0].shield_changed || from_options.uavs[1].shield_changed);
  EXPECT_EQ(BuildConflictGraph(t, narrow).separation().radius_m, 150.0);
}

// A generated compound conflict: the same input gives the same output, and so does the same
// traffic in another order (ties break by UAV id).
TEST(ShieldTest, DeterministicAndIndependentOfTrafficOrder) {
  ScenarioParams p;
  p.target = 6;
  const Scenario s = GenerateScenario(p, 20240611);
  const Traffic& t = s.traffic;
  const ConflictGraph g = BuildConflictGraph(t, Standard());
  ASSERT_GE(g.edges().size(), 3u);
  const auto shield = Shielded("none");
  const Decision a = shield->Decide(g, t);
  const Decision b = shield->Decide(g, t);
  int changed = 0;
  for (size_t i = 0; i < a.uavs.size(); ++i) {
    EXPECT_EQ(a.uavs[i].action, b.uavs[i].action);
    EXPECT_EQ(Bits(a.uavs[i].target_track_deg), Bits(b.uavs[i].target_track_deg));
    EXPECT_EQ(a.uavs[i].shield_changed, b.uavs[i].shield_changed);
    EXPECT_EQ(a.uavs[i].predicted_min_separation_m, b.uavs[i].predicted_min_separation_m);
    changed += a.uavs[i].shield_changed ? 1 : 0;
  }
  EXPECT_GT(changed, 0);  // the case exercises the search

  Traffic reversed = t;
  std::reverse(reversed.uavs.begin(), reversed.uavs.end());
  const Decision r = shield->Decide(BuildConflictGraph(reversed, Standard()), reversed);
  const int n = t.size();
  for (int i = 0; i < n; ++i) {
    const UavDecision& x = a.uavs[i];
    const UavDecision& y = r.uavs[n - 1 - i];
    EXPECT_EQ(x.action, y.action) << t.uavs[i].id;
    EXPECT_EQ(Bits(x.target_track_deg), Bits(y.target_track_deg)) << t.uavs[i].id;
    EXPECT_EQ(x.shield_changed, y.shield_changed) << t.uavs[i].id;
    ASSERT_EQ(x.predicted_min_separation_m.has_value(), y.predicted_min_separation_m.has_value());
    if (x.predicted_min_separation_m && std::isfinite(*x.predicted_min_separation_m)) {
      EXPECT_NEAR(*x.predicted_min_separation_m, *y.predicted_min_separation_m, 1e-6);
    } else {
      EXPECT_EQ(x.predicted_min_separation_m, y.predicted_min_separation_m);
    }
  }
  EXPECT_EQ(a.unresolvable_components, r.unresolvable_components);
}

// Above the exhaustive size the bounded search still resolves what it can and stays
// deterministic.
TEST(ShieldTest, BoundedSearchForLargeComponents) {
  ScenarioParams p;
  p.target = 8;
  const Scenario s = GenerateScenario(p, 77);
  const ConflictGraph g = BuildConflictGraph(s.traffic, Standard());
  ShieldOptions tight;
  tight.search_budget = 50;
  const auto shield = Shielded("none", tight);
  const Decision a = shield->Decide(g, s.traffic);
  const Decision b = shield->Decide(g, s.traffic);
  int changed = 0;
  for (size_t i = 0; i < a.uavs.size(); ++i) {
    EXPECT_EQ(a.uavs[i].action, b.uavs[i].action);
    EXPECT_EQ(a.uavs[i].predicted_min_separation_m, b.uavs[i].predicted_min_separation_m);
    changed += a.uavs[i].shield_changed ? 1 : 0;
  }
  EXPECT_GT(changed, 0);
  // With the default budget the same components are searched exhaustively: never worse.
  const Decision full = Shielded("none")->Decide(g, s.traffic);
  EXPECT_LE(full.unresolvable_components, a.unresolvable_components);
}

// The budget counts every joint plan evaluated, the seeds included: with seven actions a UAV
// has 25 discrete plans, so the proposal and the 25 uniform seeds are 26 evaluations, and a
// budget of 26 leaves no room for a best-response sweep (its decision is the best seed's,
// as with a budget of 1), while a larger one sweeps and here finds a better joint plan.
TEST(ShieldTest, BoundedBudgetCountsTheSeeds) {
  const ActionSet& seven = *ActionSet::Builtin("turns15_45_speed");
  ASSERT_EQ(seven.size(), 7);
  const std::shared_ptr<const Policy> none =
      PolicyRegistry::BaselinesFor(seven).Make("none", Standard());
  const auto decide = [&](const ConflictGraph& g, const Traffic& t, int budget) {
    ShieldOptions o;
    o.search_budget = budget;
    return ShieldPolicy(none, o).Decide(g, t);
  };
  const auto same = [](const Decision& a, const Decision& b) {
    for (size_t i = 0; i < a.uavs.size(); ++i) {
      if (a.uavs[i].action != b.uavs[i].action ||
          Bits(a.uavs[i].target_track_deg) != Bits(b.uavs[i].target_track_deg) ||
          a.uavs[i].target_speed_mps != b.uavs[i].target_speed_mps) {
        return false;
      }
    }
    return true;
  };
  int swept = 0;
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    ScenarioParams p;
    p.target = 6;
    const Scenario s = GenerateScenario(p, seed);
    const ConflictGraph g = BuildConflictGraph(s.traffic, Standard());
    const Decision seeds_only = decide(g, s.traffic, 1);
    EXPECT_TRUE(same(decide(g, s.traffic, 26), seeds_only)) << "seed " << seed;
    if (!same(decide(g, s.traffic, 26 + 16), seeds_only)) ++swept;
  }
  // Sweeps of 16 evaluations change some of these decisions, so the check above would see
  // a budget that left the seeds uncounted.
  EXPECT_GT(swept, 0);
}

TEST(ShieldTest, ConcurrentCallsAgreeWithSequentialOnes) {
  std::vector<Traffic> snapshots;
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    ScenarioParams p;
    p.target = 3 + static_cast<int>(seed % 4);
    snapshots.push_back(GenerateScenario(p, seed).traffic);
  }
  const auto shield = Shielded("mvp");
  std::vector<Decision> want;
  for (const Traffic& t : snapshots)
    want.push_back(shield->Decide(BuildConflictGraph(t, Standard()), t));
  std::vector<int> mismatches(4, 0);
  std::vector<std::thread> threads;
  for (int k = 0; k < 4; ++k) {
    threads.emplace_back([&, k] {
      for (int rep = 0; rep < 5; ++rep) {
        for (size_t s = 0; s < snapshots.size(); ++s) {
          const size_t j = (s + k) % snapshots.size();
          const Traffic& t = snapshots[j];
          const Decision d = shield->Decide(BuildConflictGraph(t, Standard()), t);
          for (size_t i = 0; i < d.uavs.size(); ++i) {
            if (Bits(d.uavs[i].target_track_deg) != Bits(want[j].uavs[i].target_track_deg)) {
              ++mismatches[k];
            }
          }
        }
      }
    });
  }
  for (std::thread& th : threads) th.join();
  for (int m : mismatches) EXPECT_EQ(m, 0);
}

// Runs the bodies on `threads` threads (an atomic counter hands them out) and records how
// many it was given.
struct CountingRunner {
  int threads = 2;
  std::vector<int> counts;
  ParallelRunner AsRunner() {
    return [this](int count, const std::function<void(int)>& body) {
      counts.push_back(count);
      std::atomic<int> next{0};
      std::vector<std::thread> pool;
      for (int t = 0; t < threads; ++t) {
        pool.emplace_back([&] {
          for (int k = next++; k < count; k = next++) body(k);
        });
      }
      for (std::thread& th : pool) th.join();
    };
  }
};

void ExpectSameBits(const Decision& want, const Decision& got, const std::string& what) {
  ASSERT_EQ(want.uavs.size(), got.uavs.size()) << what;
  EXPECT_EQ(want.unresolvable_components, got.unresolvable_components) << what;
  int differing = 0;
  for (size_t i = 0; i < want.uavs.size(); ++i) {
    const UavDecision& a = want.uavs[i];
    const UavDecision& b = got.uavs[i];
    const bool same =
        a.advised == b.advised && a.action == b.action &&
        Bits(a.target_track_deg) == Bits(b.target_track_deg) &&
        a.target_speed_mps == b.target_speed_mps &&
        a.target_vertical_speed_mps == b.target_vertical_speed_mps &&
        a.shield_changed == b.shield_changed &&
        a.predicted_min_separation_m.has_value() == b.predicted_min_separation_m.has_value() &&
        (!a.predicted_min_separation_m ||
         Bits(*a.predicted_min_separation_m) == Bits(*b.predicted_min_separation_m));
    if (!same) ++differing;
  }
  EXPECT_EQ(differing, 0) << what;
}

// A 600-UAV city over 12 km x 12 km: dense enough that components sit within each other's
// reach and that the shield changes many proposals.
Traffic DenseCity(uint64_t seed) {
  CityParams city;
  city.uavs = 600;
  city.side_m = 12000.0;
  return GenerateCityTraffic(city, seed);
}

int ShieldChanges(const Decision& d) {
  int changed = 0;
  for (const UavDecision& u : d.uavs) changed += u.shield_changed ? 1 : 0;
  return changed;
}

// Clusters decided on several threads give the sequential verdict bit for bit: on city
// snapshots dense enough that components sit within each other's reach (so the clusters
// join some of them) and that the shield changes many proposals.
TEST(ShieldTest, ClustersOnSeveralThreadsGiveTheSequentialVerdict) {
  SeparationParams sep = Standard();
  sep.lookahead_s = 20.0;
  for (const char* set_name : {"paper", "turns15_45"}) {
    const ActionSet& set = *ActionSet::Builtin(set_name);
    for (const bool none : {true, false}) {
      std::shared_ptr<const Policy> inner =
          none ? std::shared_ptr<const Policy>(std::make_shared<NonePolicy>())
               : std::make_shared<MvpPolicy>(MvpOptions{.actions = set});
      const ShieldPolicy shield(inner);
      for (uint64_t seed : {1u, 2u}) {
        const Traffic t = DenseCity(seed);
        const ConflictGraph g = BuildConflictGraph(t, sep);
        const Decision proposal = inner->Decide(g, t);
        const Decision want = shield.Verify(g, t, proposal);
        const int changed = ShieldChanges(want);
        const std::string what = std::string(set_name) + (none ? " none" : " mvp") +
                                 " seed " + std::to_string(seed);
        ASSERT_GT(changed, 10) << what;
        for (int threads : {1, 2, 3}) {
          CountingRunner counting;
          counting.threads = threads;
          const ParallelRunner runner = counting.AsRunner();
          ExpectSameBits(want, shield.Verify(g, t, proposal, &runner, 0),
                         what + " threads " + std::to_string(threads));
          ASSERT_EQ(counting.counts.size(), 1u) << what;
          // Fewer clusters than components: some were joined; and more than one to spread.
          EXPECT_GT(counting.counts[0], 1) << what;
          EXPECT_LT(static_cast<size_t>(counting.counts[0]), g.Components().size()) << what;
        }
        // Below the threshold the runner is not asked.
        CountingRunner unused;
        const ParallelRunner runner = unused.AsRunner();
        ExpectSameBits(want, shield.Verify(g, t, proposal, &runner, 1 << 30), what);
        EXPECT_TRUE(unused.counts.empty()) << what;
      }
    }
  }
}

// A policy that decides by component, each component as `inner` does, then lets `edit`
// change the component's decisions (to break DecideOverlapped's assumptions) or throw.
class EditedByComponent final : public Policy {
 public:
  using Edit = std::function<void(const Traffic&, const std::vector<int>&, Decision*)>;
  EditedByComponent(std::shared_ptr<const Policy> inner, Edit edit)
      : inner_(std::move(inner)), edit_(std::move(edit)) {}
  std::string Name() const override { return "edited"; }
  bool continuous() const override { return false; }
  const ActionSet& actions() const override { return inner_->actions(); }
  bool DecidesByComponent() const override { return true; }
  Decision Decide(const ConflictGraph& g, const Traffic& t) const override {
    Decision d = HoldAll(t, actions().size());
    for (const std::vector<int>& c : g.Components()) DecideComponent(g, t, c, &d);
    return d;
  }
  void DecideComponent(const ConflictGraph& g, const Traffic& t, const std::vector<int>& c,
                       Decision* d) const override {
    inner_->DecideComponent(g, t, c, d);
    edit_(t, c, d);
  }

 private:
  std::shared_ptr<const Policy> inner_;
  Edit edit_;
};

std::shared_ptr<const Policy> SmallDgn(const ActionSet& set, const SeparationParams& sep) {
  std::string error;
  std::shared_ptr<const DgnEigen> net =
      test_support::SmallDgnNet(FeatureSet::kRelative, set.size(), 7, &error);
  EXPECT_NE(net, nullptr) << error;
  return std::make_shared<DgnPolicy>(net, FeatureSet::kRelative, sep, set);
}

// A policy slower than the clusters are formed: it decides the first components in the
// graph's order, the rest cluster after cluster, and the verdict is still Decide's.
TEST(ShieldTest, OverlapWithASlowPolicyDecidesTheRestClusterByCluster) {
  SeparationParams sep = Standard();
  sep.lookahead_s = 20.0;
  const auto mvp =
      std::make_shared<MvpPolicy>(MvpOptions{.actions = *ActionSet::Builtin("turns15_45")});
  const ShieldPolicy shield(std::make_shared<EditedByComponent>(
      mvp, [](const Traffic&, const std::vector<int>&, Decision*) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }));
  const Traffic t = DenseCity(3);
  const ConflictGraph g = BuildConflictGraph(t, sep);
  const Decision want = shield.Decide(g, t);
  ForkJoinPool pool(2);
  const ParallelRunner runner = pool.Runner();
  ShieldPolicy::OverlapTiming timing;
  ExpectSameBits(want, shield.DecideOverlapped(g, t, &runner, &timing), "slow mvp");
  EXPECT_TRUE(timing.overlapped);
  EXPECT_GT(timing.decided_before_clusters, 0);
  EXPECT_LT(static_cast<size_t>(timing.decided_before_clusters), g.Components().size());
}

// DecideOverlapped with a CountingRunner of `threads` threads; `counts` gets its calls' sizes.
Decision OverlappedOn(int threads, const ShieldPolicy& shield, const ConflictGraph& g,
                      const Traffic& t, ShieldPolicy::OverlapTiming* timing,
                      std::vector<int>* counts = nullptr) {
  CountingRunner counting;
  counting.threads = threads;
  const ParallelRunner runner = counting.AsRunner();
  Decision d = shield.DecideOverlapped(g, t, &runner, timing, 0);
  if (counts != nullptr) *counts = counting.counts;
  return d;
}

// The shield checking clusters while the policy decides the others gives Decide's verdict
// bit for bit, for the DGN and mvp over every built-in set, on one to three threads.
TEST(ShieldTest, OverlappingThePolicyGivesTheSequentialVerdict) {
  SeparationParams sep = Standard();
  sep.lookahead_s = 20.0;
  for (const std::string& set_name : ActionSet::BuiltinNames()) {
    const ActionSet& set = *ActionSet::Builtin(set_name);
    for (const bool dgn : {true, false}) {
      const std::shared_ptr<const Policy> inner =
          dgn ? SmallDgn(set, sep) : std::make_shared<MvpPolicy>(MvpOptions{.actions = set});
      ASSERT_TRUE(inner->DecidesByComponent());
      const ShieldPolicy shield(inner);
      const Traffic t = DenseCity(3);
      const ConflictGraph g = BuildConflictGraph(t, sep);
      const Decision want = shield.Decide(g, t);
      const std::string what = set_name + (dgn ? " dgn" : " mvp");
      ASSERT_GT(ShieldChanges(want), 10) << what;
      for (int threads : {1, 2, 3}) {
        ShieldPolicy::OverlapTiming timing;
        std::vector<int> counts;
        ExpectSameBits(want, OverlappedOn(threads, shield, g, t, &timing, &counts),
                       what + " threads " + std::to_string(threads));
        EXPECT_TRUE(timing.overlapped) << what;
        EXPECT_LE(timing.policy_s, timing.total_s) << what;
        // One body for the policy, one that forms the clusters and one per component (the
        // clusters are not known when the bodies are counted); fewer clusters than
        // components: some were joined.
        ASSERT_EQ(counts.size(), 1u) << what;
        EXPECT_EQ(counts[0], static_cast<int>(g.Components().size()) + 2) << what;
        EXPECT_GT(timing.clusters, 1) << what;
        EXPECT_LT(static_cast<size_t>(timing.clusters), g.Components().size()) << what;
        EXPECT_LE(timing.prepare_s, timing.total_s) << what;
      }
    }
  }
}

// A proposal that breaks what the overlap took for granted (an advised UAV of AdvisedMask
// left unadvised, a turn beyond the set's, a speed step beyond it) is verified afresh: the
// verdict is still Decide's. A policy that throws has its exception passed on, with no
// thread left waiting; one that does not decide by component is decided in turn.
TEST(ShieldTest, OverlapFallsBackWhenTheProposalBreaksItsAssumptions) {
  SeparationParams sep = Standard();
  sep.lookahead_s = 20.0;
  const Traffic t = DenseCity(4);
  const ConflictGraph g = BuildConflictGraph(t, sep);
  const auto mvp =
      std::make_shared<MvpPolicy>(MvpOptions{.actions = *ActionSet::Builtin("turns15_45")});
  // The edits touch one component in five (by its first UAV), late in the order as well.
  const auto some = [](const std::vector<int>& c) { return c.front() % 5 == 4; };
  const std::vector<std::pair<std::string, EditedByComponent::Edit>> edits = {
      {"unadvised", [&](const Traffic&, const std::vector<int>& c, Decision* d) {
         if (some(c)) d->uavs[c.front()].advised = false;
       }},
      {"wide turn", [&](const Traffic& tr, const std::vector<int>& c, Decision* d) {
         if (!some(c) || !d->uavs[c.front()].advised) return;
         d->uavs[c.front()].target_track_deg = WrapDeg360(tr.uavs[c.front()].track_deg + 90.0);
       }},
      {"speed step", [&](const Traffic& tr, const std::vector<int>& c, Decision* d) {
         if (!some(c) || !d->uavs[c.front()].advised) return;
         d->uavs[c.front()].target_speed_mps = tr.uavs[c.front()].speed_mps + 4.0;
       }},
  };
  for (const auto& [name, edit] : edits) {
    const ShieldPolicy shield(std::make_shared<EditedByComponent>(mvp, edit));
    const Decision want = shield.Decide(g, t);
    for (int threads : {1, 2}) {
      ShieldPolicy::OverlapTiming timing;
      ExpectSameBits(want, OverlappedOn(threads, shield, g, t, &timing),
                     name + " threads " + std::to_string(threads));
      EXPECT_FALSE(timing.overlapped) << name;
    }
  }
  int decided = 0;
  const ShieldPolicy throwing(std::make_shared<EditedByComponent>(
      mvp, [&decided](const Traffic&, const std::vector<int>&, Decision*) {
        if (++decided == 40) throw std::runtime_error("policy failed");
      }));
  CountingRunner two;
  const ParallelRunner runner = two.AsRunner();
  EXPECT_THROW(throwing.DecideOverlapped(g, t, &runner, nullptr, 0), std::runtime_error);
  EXPECT_GE(decided, 40);

  const ShieldPolicy whole(std::make_shared<NonePolicy>());
  ShieldPolicy::OverlapTiming timing;
  ExpectSameBits(whole.Decide(g, t), OverlappedOn(2, whole, g, t, &timing), "none");
  EXPECT_FALSE(timing.overlapped);
}

// For every built-in set, on city snapshots where the shield changes many proposals: the
// default shield and one with `other` options give the same verdicts, bit for bit, after
// `compare` (the identity, or a cap on the predicted minima).
void ExpectSameVerdictsAsDefault(const ShieldOptions& other,
                                 const std::function<Decision(Decision)>& compare) {
  SeparationParams sep = Standard();
  sep.lookahead_s = 20.0;
  for (const std::string& set_name : ActionSet::BuiltinNames()) {
    const auto inner =
        std::make_shared<MvpPolicy>(MvpOptions{.actions = *ActionSet::Builtin(set_name)});
    const ShieldPolicy shield(inner);
    const ShieldPolicy changed_options(inner, other);
    int changed = 0;
    for (uint64_t seed : {1u, 2u}) {
      const Traffic t = DenseCity(seed);
      const ConflictGraph g = BuildConflictGraph(t, sep);
      const Decision want = shield.Decide(g, t);
      changed += ShieldChanges(want);
      ExpectSameBits(compare(want), compare(changed_options.Decide(g, t)),
                     set_name + " seed " + std::to_string(seed));
    }
    EXPECT_GT(changed, 20) << set_name;
  }
}

// The broad phase's reach (each advised UAV's drift bound) must take in every UAV that can
// matter: looking 600 m further around every advised UAV changes no verdict. Predicted minima
// are compared below the cap only (beyond it a value at least the cap is all they promise).
TEST(ShieldTest, AWiderReachChangesNoVerdict) {
  ShieldOptions wide;
  wide.extra_reach_m = 600.0;
  const double cap = Standard().radius_m + ShieldOptions{}.comfort_margin_m;
  ExpectSameVerdictsAsDefault(wide, [cap](Decision d) {
    for (UavDecision& u : d.uavs) {
      if (u.predicted_min_separation_m) {
        u.predicted_min_separation_m = std::min(*u.predicted_min_separation_m, cap);
      }
    }
    return d;
  });
  ShieldOptions bad;
  bad.extra_reach_m = -1.0;
  EXPECT_THROW(ShieldPolicy(std::make_shared<NonePolicy>(), bad), std::invalid_argument);
}

// Passing a decision interval once for every pair of plans that flies it alike changes
// nothing: the same decisions and predicted minima, bit for bit.
TEST(ShieldTest, SharedIntervalsChangeNoVerdict) {
  ShieldOptions unshared;
  unshared.share_intervals = false;
  ExpectSameVerdictsAsDefault(unshared, [](Decision d) { return d; });
}

// A snapshot with a non-cooperative UAV is predicted over non_cooperative_horizon_s, one
// without over horizon_s: the same verdicts, bit for bit, as a shield whose horizon_s is the
// one that applies, and not those of the other horizon.
TEST(ShieldTest, NonCooperativeTrafficIsPredictedOverItsOwnHorizon) {
  SeparationParams sep = Standard();
  sep.lookahead_s = 20.0;
  const auto inner = std::make_shared<MvpPolicy>();
  ShieldOptions at15, at20;
  at15.non_cooperative_horizon_s = 15.0;
  at20.horizon_s = 20.0;
  at20.non_cooperative_horizon_s = 20.0;
  const ShieldPolicy mixed(inner);  // the defaults: 15 s, 20 s with non-cooperative traffic
  const ShieldPolicy short_only(inner, at15), long_only(inner, at20);
  int differs = 0;
  for (uint64_t seed : {1u, 2u}) {
    Traffic t = DenseCity(seed);
    const ConflictGraph g = BuildConflictGraph(t, sep);
    const std::string what = "seed " + std::to_string(seed);
    ExpectSameBits(mixed.Decide(g, t), short_only.Decide(g, t), what + " cooperative");
    for (int i = 0; i < t.size(); i += 10) t.uavs[i].cooperative = false;
    const ConflictGraph gn = BuildConflictGraph(t, sep);
    const Decision got = mixed.Decide(gn, t);
    ExpectSameBits(got, long_only.Decide(gn, t), what + " non-cooperative");
    const Decision other = short_only.Decide(gn, t);
    for (int i = 0; i < t.size(); ++i) {
      differs += got.uavs[i].target_track_deg != other.uavs[i].target_track_deg;
    }
  }
  EXPECT_GT(differs, 0) << "the horizons gave the same advisories: the test shows nothing";
  ShieldOptions bad;
  bad.non_cooperative_horizon_s = 6.0;  // not beyond 3 decisions of 2 s
  EXPECT_THROW(ShieldPolicy(std::make_shared<NonePolicy>(), bad), std::invalid_argument);
}

// The shortcuts that spare the check its passages (straight closest approach less drift,
// boxes, sample bounds, exact_below_m) must never drop a close pair. With the inner policy
// "none" every UAV holds its track, so a kept UAV far from every changed one is predicted
// against straight flights only: its predicted minimum must be the brute-force minimum of
// PassPair against every other UAV of the snapshot, bit for bit below the cap, and at least
// the cap otherwise.
TEST(ShieldTest, KeptProposalsPredictTheBruteForceMinimum) {
  SeparationParams sep = Standard();
  sep.lookahead_s = 20.0;
  const ShieldOptions options;
  const double cap = sep.radius_m + options.comfort_margin_m;
  const ShieldPolicy shield(std::make_shared<NonePolicy>(), options);
  int checked = 0, below_cap = 0;
  for (uint64_t seed : {1u, 2u, 3u}) {
    CityParams city;
    city.uavs = 600;
    city.side_m = 20000.0;
    const Traffic t = GenerateCityTraffic(city, seed);
    const ConflictGraph g = BuildConflictGraph(t, sep);
    const Decision d = shield.Decide(g, t);
    std::vector<FlightPath> straight;
    for (const UavState& u : t.uavs) {
      straight.push_back(PlanFlight(u, FlightCommand{u.track_deg, u.speed_mps, std::nullopt},
                                    FlightLimits{}, options.horizon_s));
    }
    for (int i = 0; i < t.size(); ++i) {
      if (!d.uavs[i].advised || d.uavs[i].shield_changed) continue;
      // Beyond the reach of every changed UAV (the paper set's plans: under 1 km).
      bool far = true;
      for (int j = 0; j < t.size() && far; ++j) {
        far = !d.uavs[j].shield_changed ||
              std::hypot(t.uavs[j].east_m - t.uavs[i].east_m,
                         t.uavs[j].north_m - t.uavs[i].north_m) > 1500.0;
      }
      if (!far) continue;
      double brute = std::numeric_limits<double>::infinity();
      for (int j = 0; j < t.size(); ++j) {
        if (j != i) brute = std::min(brute, PassPair(straight[i], straight[j], sep).min_distance_m);
      }
      ASSERT_TRUE(d.uavs[i].predicted_min_separation_m.has_value()) << i;
      const double predicted = *d.uavs[i].predicted_min_separation_m;
      ++checked;
      if (brute < cap) {
        ++below_cap;
        EXPECT_EQ(predicted, brute) << "seed " << seed << " uav " << i;
      } else {
        EXPECT_GE(predicted, cap) << "seed " << seed << " uav " << i;
      }
    }
  }
  // Both sides of the cap were looked at.
  EXPECT_GT(checked, 100);
  EXPECT_GT(below_cap, 20);
  EXPECT_LT(below_cap, checked);
}

}  // namespace
}  // namespace uavcr
