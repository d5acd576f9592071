#include "core/conflict_graph.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <set>
#include <stdexcept>
#include <utility>

#include "core/city.h"

namespace uavcr {
namespace {

// A conflict with just the window that compound grouping reads.
Conflict Edge(int a, int b, double t_in, double t_out) {
  Conflict c;
  c.a = a;
  c.b = b;
  c.geometry.t_in_s = t_in;
  c.geometry.t_out_s = t_out;
  c.geometry.conflict = true;
  return c;
}

TEST(ConflictGraphTest, DegreesNeighboursAndComponents) {
  // 0-1-2 chain, 3-5 pair, 4 and 6 isolated; edges given out of order.
  const ConflictGraph g(7, {Edge(1, 2, 0, 10), Edge(3, 5, 0, 10), Edge(0, 1, 0, 10)});
  EXPECT_EQ(g.num_nodes(), 7);
  EXPECT_EQ(g.edges().size(), 3u);
  EXPECT_EQ(g.edges()[0].a, 1);  // order kept
  EXPECT_EQ(g.Degree(1), 2);
  EXPECT_EQ(g.Degree(0), 1);
  EXPECT_EQ(g.Degree(4), 0);
  EXPECT_EQ(g.Neighbors(1), (std::vector<int>{0, 2}));
  EXPECT_EQ(g.Neighbors(5), (std::vector<int>{3}));
  EXPECT_TRUE(g.Neighbors(6).empty());
  EXPECT_EQ(g.EdgesOf(1), (std::vector<int>{0, 2}));
  EXPECT_EQ(g.ActiveNodes(), (std::vector<int>{0, 1, 2, 3, 5}));
  const std::vector<std::vector<int>> comps = g.Components();
  ASSERT_EQ(comps.size(), 2u);
  EXPECT_EQ(comps[0], (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(comps[1], (std::vector<int>{3, 5}));
}

TEST(ConflictGraphTest, ComponentsAreOrderedBySmallestNode) {
  // Component {2, 9} has a larger edge-order position than {1, 7, 8} but a larger min node
  // than {1, ...}; {0, 4} comes first.
  const ConflictGraph g(10,
                        {Edge(2, 9, 0, 1), Edge(7, 8, 0, 1), Edge(1, 8, 0, 1), Edge(0, 4, 0, 1)});
  const std::vector<std::vector<int>> comps = g.Components();
  ASSERT_EQ(comps.size(), 3u);
  EXPECT_EQ(comps[0], (std::vector<int>{0, 4}));
  EXPECT_EQ(comps[1], (std::vector<int>{1, 7, 8}));
  EXPECT_EQ(comps[2], (std::vector<int>{2, 9}));
}

TEST(ConflictGraphTest, EmptyGraph) {
  const ConflictGraph g(4, {});
  EXPECT_TRUE(g.ActiveNodes().empty());
  EXPECT_TRUE(g.Components().empty());
  EXPECT_TRUE(FindCompoundConflicts(g).empty());
  const ConflictGraph none;
  EXPECT_EQ(none.num_nodes(), 0);
  EXPECT_TRUE(FindCompoundConflicts(none).empty());
}

TEST(ConflictGraphTest, RejectsMalformedEdges) {
  EXPECT_THROW(ConflictGraph(3, {Edge(1, 1, 0, 1)}), std::invalid_argument);
  EXPECT_THROW(ConflictGraph(3, {Edge(2, 1, 0, 1)}), std::invalid_argument);
  EXPECT_THROW(ConflictGraph(3, {Edge(0, 3, 0, 1)}), std::invalid_argument);
  EXPECT_THROW(ConflictGraph(3, {Edge(-1, 2, 0, 1)}), std::invalid_argument);
}

TEST(ConflictGraphTest, BuildConflictGraphUsesTheDetectedConflicts) {
  CityParams cp;
  cp.uavs = 1500;
  cp.side_m = 6000;
  const Traffic t = GenerateCityTraffic(cp, 4);
  SeparationParams p;
  p.lookahead_s = 30;
  const ConflictGraph g = BuildConflictGraph(t, p);
  const std::vector<Conflict> want = DetectConflicts(t, p);
  ASSERT_EQ(g.edges().size(), want.size());
  ASSERT_GT(want.size(), 50u);
  int degree_sum = 0;
  for (int i = 0; i < g.num_nodes(); ++i) degree_sum += g.Degree(i);
  EXPECT_EQ(degree_sum, 2 * static_cast<int>(want.size()));
  for (size_t k = 0; k < want.size(); ++k) {
    EXPECT_EQ(g.edges()[k].a, want[k].a);
    EXPECT_EQ(g.edges()[k].b, want[k].b);
  }
}

// --- Compound conflicts: the 10% rule of the shorter window ---------------------------------

TEST(CompoundConflictTest, OverlapJustAboveTenPercentOfTheShorterJoins) {
  // Windows [0, 100] and [95, 105]: shorter = 10 s, overlap 5 s (50% of the shorter, 5% of
  // the longer): joined, because the rule uses the shorter window.
  const ConflictGraph g(3, {Edge(0, 1, 0, 100), Edge(1, 2, 95, 105)});
  const std::vector<CompoundConflict> cc = FindCompoundConflicts(g);
  ASSERT_EQ(cc.size(), 1u);
  EXPECT_EQ(cc[0].uavs, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(cc[0].edges, (std::vector<int>{0, 1}));
  EXPECT_DOUBLE_EQ(cc[0].t_start_s, 0.0);
  EXPECT_DOUBLE_EQ(cc[0].t_end_s, 105.0);
  // 1.05 s of a 10 s window: above 10%.
  EXPECT_EQ(FindCompoundConflicts(ConflictGraph(3, {Edge(0, 1, 0, 100), Edge(1, 2, 98.95, 108.95)}))
                .size(),
            1u);
}

TEST(CompoundConflictTest, OverlapJustBelowOrAtTenPercentStaysApart) {
  // 0.95 s of a 10 s window: below 10%.
  std::vector<CompoundConflict> cc =
      FindCompoundConflicts(ConflictGraph(3, {Edge(0, 1, 0, 100), Edge(1, 2, 99.05, 109.05)}));
  ASSERT_EQ(cc.size(), 2u);
  EXPECT_EQ(cc[0].uavs, (std::vector<int>{0, 1}));
  EXPECT_EQ(cc[1].uavs, (std::vector<int>{1, 2}));
  // Exactly 10% (1 s of 10 s) is not "more than".
  cc = FindCompoundConflicts(ConflictGraph(3, {Edge(0, 1, 0, 10), Edge(1, 2, 9, 20)}));
  EXPECT_EQ(cc.size(), 2u);
  // Touching windows do not overlap.
  cc = FindCompoundConflicts(ConflictGraph(3, {Edge(0, 1, 0, 10), Edge(1, 2, 10, 20)}));
  EXPECT_EQ(cc.size(), 2u);
}

TEST(CompoundConflictTest, FractionIsConfigurable) {
  const ConflictGraph g(3, {Edge(0, 1, 0, 10), Edge(1, 2, 7, 20)});  // 3 s of 10 s
  EXPECT_EQ(FindCompoundConflicts(g, 0.25).size(), 1u);
  EXPECT_EQ(FindCompoundConflicts(g, 0.35).size(), 2u);
}

TEST(CompoundConflictTest, WindowsAreClippedToStartNow) {
  // [-100, 4] counts as [0, 4] (length 4): 0.5 s overlap with [3.5, 50] is 12.5% of it.
  // Unclipped, the shorter window would be 46.5 s and the pair would stay apart.
  const ConflictGraph g(3, {Edge(0, 1, -100, 4), Edge(1, 2, 3.5, 50)});
  const std::vector<CompoundConflict> cc = FindCompoundConflicts(g);
  ASSERT_EQ(cc.size(), 1u);
  EXPECT_DOUBLE_EQ(cc[0].t_start_s, 0.0);
  EXPECT_DOUBLE_EQ(cc[0].t_end_s, 50.0);
}

TEST(CompoundConflictTest, NeedsASharedUav) {
  const ConflictGraph g(4, {Edge(0, 1, 0, 10), Edge(2, 3, 0, 10)});
  const std::vector<CompoundConflict> cc = FindCompoundConflicts(g);
  ASSERT_EQ(cc.size(), 2u);
  EXPECT_EQ(cc[0].uavs, (std::vector<int>{0, 1}));
  EXPECT_EQ(cc[1].uavs, (std::vector<int>{2, 3}));
}

TEST(CompoundConflictTest, TransitiveClosureAndSeparateTimesOfOneUav) {
  // 0-1 [0, 10], 1-2 [8, 20], 2-3 [18, 30]: a chain; 0-1 and 2-3 share no UAV and do not
  // overlap, yet belong together through 1-2. 0-4 [50, 60] shares UAV 0 but not the time.
  const ConflictGraph g(
      5, {Edge(0, 1, 0, 10), Edge(0, 4, 50, 60), Edge(1, 2, 8, 20), Edge(2, 3, 18, 30)});
  const std::vector<CompoundConflict> cc = FindCompoundConflicts(g);
  ASSERT_EQ(cc.size(), 2u);
  EXPECT_EQ(cc[0].uavs, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(cc[0].edges, (std::vector<int>{0, 2, 3}));
  EXPECT_DOUBLE_EQ(cc[0].t_start_s, 0.0);
  EXPECT_DOUBLE_EQ(cc[0].t_end_s, 30.0);
  EXPECT_EQ(cc[1].uavs, (std::vector<int>{0, 4}));
  EXPECT_EQ(cc[1].edges, (std::vector<int>{1}));
  EXPECT_DOUBLE_EQ(cc[1].t_start_s, 50.0);
}

TEST(CompoundConflictTest, StarWithNestedWindows) {
  // Hub 0 with windows [0, 100], [10, 11] (1 s inside: 100% of the shorter), [50, 200]
  // (50 s overlap with the first: 50% of the shorter, 100 s).
  const ConflictGraph g(4, {Edge(0, 1, 0, 100), Edge(0, 2, 10, 11), Edge(0, 3, 50, 200)});
  const std::vector<CompoundConflict> cc = FindCompoundConflicts(g);
  ASSERT_EQ(cc.size(), 1u);
  EXPECT_EQ(cc[0].uavs, (std::vector<int>{0, 1, 2, 3}));
}

// The set of compound conflicts, each as the set of its conflicting UAV pairs, in terms of
// the UAV ids (independent of the traffic order).
std::set<std::set<std::pair<int, int>>> CanonicalCompounds(const ConflictGraph& g,
                                                           const std::vector<int>& id_of) {
  std::set<std::set<std::pair<int, int>>> out;
  for (const CompoundConflict& c : FindCompoundConflicts(g)) {
    std::set<std::pair<int, int>> pairs;
    std::set<int> uavs;
    for (int e : c.edges) {
      const int x = id_of[g.edges()[e].a], y = id_of[g.edges()[e].b];
      pairs.insert({std::min(x, y), std::max(x, y)});
      uavs.insert(x);
      uavs.insert(y);
    }
    EXPECT_EQ(uavs.size(), c.uavs.size());
    out.insert(pairs);
  }
  return out;
}

TEST(CompoundConflictTest, PermutingTheTrafficPermutesTheResult) {
  CityParams cp;
  cp.uavs = 1200;
  cp.side_m = 4000;  // dense: many multi-UAV compounds
  const Traffic t = GenerateCityTraffic(cp, 8);
  SeparationParams p;
  p.lookahead_s = 30;
  std::vector<int> identity(t.size());
  std::iota(identity.begin(), identity.end(), 0);
  const ConflictGraph g = BuildConflictGraph(t, p);
  const auto want = CanonicalCompounds(g, identity);
  size_t largest = 0;
  for (const auto& c : want) largest = std::max(largest, c.size());
  EXPECT_GE(largest, 3u);  // the case exercises real compound conflicts

  std::mt19937_64 rng(1);
  for (int trial = 0; trial < 3; ++trial) {
    std::vector<int> perm = identity;  // new index k holds old UAV perm[k]
    std::shuffle(perm.begin(), perm.end(), rng);
    Traffic shuffled;
    for (int k : perm) shuffled.uavs.push_back(t.uavs[k]);
    const ConflictGraph gs = BuildConflictGraph(shuffled, p);
    EXPECT_EQ(CanonicalCompounds(gs, perm), want);
    // Components too.
    std::set<std::set<int>> comps, comps_s;
    for (const auto& c : g.Components()) comps.insert(std::set<int>(c.begin(), c.end()));
    for (const auto& c : gs.Components()) {
      std::set<int> s;
      for (int k : c) s.insert(perm[k]);
      comps_s.insert(s);
    }
    EXPECT_EQ(comps_s, comps);
  }
}

TEST(CompoundConflictTest, EveryCompoundIsWithinOneComponentAndCoversEveryEdgeOnce) {
  CityParams cp;
  cp.uavs = 2000;
  cp.side_m = 5000;
  SeparationParams p;
  p.lookahead_s = 60;
  const ConflictGraph g = BuildConflictGraph(GenerateCityTraffic(cp, 3), p);
  std::vector<int> component_of(g.num_nodes(), -1);
  const auto comps = g.Components();
  for (size_t c = 0; c < comps.size(); ++c) {
    for (int n : comps[c]) component_of[n] = static_cast<int>(c);
  }
  std::vector<int> seen(g.edges().size(), 0);
  const std::vector<CompoundConflict> cc = FindCompoundConflicts(g);
  for (size_t k = 0; k < cc.size(); ++k) {
    const CompoundConflict& c = cc[k];
    ASSERT_GE(c.uavs.size(), 2u);
    EXPECT_TRUE(std::is_sorted(c.uavs.begin(), c.uavs.end()));
    EXPECT_TRUE(std::is_sorted(c.edges.begin(), c.edges.end()));
    EXPECT_LE(c.t_start_s, c.t_end_s);
    EXPECT_GE(c.t_start_s, 0.0);
    for (int n : c.uavs) EXPECT_EQ(component_of[n], component_of[c.uavs[0]]);
    for (int e : c.edges) ++seen[e];
    if (k > 0) {
      EXPECT_LE(cc[k - 1].uavs[0], c.uavs[0]);
    }
  }
  for (int s : seen) EXPECT_EQ(s, 1);
}

}  // namespace
}  // namespace uavcr
