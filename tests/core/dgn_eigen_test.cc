// DgnEigen against a plain double-precision transcription of the forward pass, and the
// properties SPEC §8 asks of the DGN: masking by the graph, permutation equivariance,
// padding that never changes real agents.
#include "core/dgn_eigen.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "core/angles.h"

namespace uavcr {
namespace {

using Matrix = Eigen::MatrixXd;

// Straight from the contract in core/dgn_eigen.h, no tricks, in double.
Matrix ReferenceForward(const DgnConfig& c, const NamedTensors& t, const FeatureMatrix& obs,
                        const FeatureMatrix& adj) {
  auto linear = [&t](const std::string& module, const Matrix& x, bool relu) {
    const Matrix w = t.at(module + ".weight").cast<double>();
    const Eigen::VectorXd b = t.at(module + ".bias").cast<double>().col(0);
    Matrix y = (x * w.transpose()).rowwise() + b.transpose();
    if (relu) y = y.cwiseMax(0.0);
    return y;
  };
  const int n = static_cast<int>(obs.rows());
  Matrix h = linear("encoder_0", obs.cast<double>(), true);
  if (c.encoder_hidden_dim > 0) h = linear("encoder_1", h, true);
  std::vector<Matrix> outs = {h};
  for (int k = 0; k < c.relation_layers; ++k) {
    const std::string p = "relation_" + std::to_string(k) + "_";
    const Matrix q = linear(p + "query", h, true);
    const Matrix key = linear(p + "key", h, true);
    const Matrix v = linear(p + "value", h, true);
    Matrix mixed = Matrix::Zero(n, c.heads * c.head_dim);
    for (int i = 0; i < n; ++i) {
      bool any = false;
      for (int j = 0; j < n; ++j) any |= adj(i, j) != 0.0f;
      for (int m = 0; m < c.heads; ++m) {
        std::vector<double> s(n, -1e300);
        double max_s = -1e300;
        for (int j = 0; j < n; ++j) {
          if (any && adj(i, j) == 0.0f) continue;
          s[j] = q.row(i)
                     .segment(m * c.head_dim, c.head_dim)
                     .dot(key.row(j).segment(m * c.head_dim, c.head_dim)) /
                 std::sqrt(static_cast<double>(c.head_dim));
          max_s = std::max(max_s, s[j]);
        }
        double sum = 0.0;
        for (int j = 0; j < n; ++j) {
          s[j] = (any && adj(i, j) == 0.0f) ? 0.0 : std::exp(s[j] - max_s);
          sum += s[j];
        }
        for (int j = 0; j < n; ++j) {
          mixed.row(i).segment(m * c.head_dim, c.head_dim) +=
              s[j] / sum * v.row(j).segment(m * c.head_dim, c.head_dim);
        }
      }
    }
    h = linear(p + "out", mixed, true);
    outs.push_back(h);
  }
  Matrix cat(n, (1 + c.relation_layers) * c.hidden_dim);
  for (size_t k = 0; k < outs.size(); ++k) cat.middleCols(k * c.hidden_dim, c.hidden_dim) = outs[k];
  return linear("q_head", cat, false);
}

std::unique_ptr<DgnEigen> MakeNet(const DgnConfig& config, uint64_t seed) {
  std::string error;
  auto net = DgnEigen::Create(config, RandomDgnTensors(config, seed), &error);
  EXPECT_NE(net, nullptr) << error;
  return net;
}

FeatureMatrix RandomObs(int n, int dim, std::mt19937* rng) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  FeatureMatrix obs(n, dim);
  for (int i = 0; i < obs.size(); ++i) obs.data()[i] = u(*rng);
  return obs;
}

FeatureMatrix RandomAdjacency(int n, double p, std::mt19937* rng) {
  std::bernoulli_distribution edge(p);
  FeatureMatrix adj = FeatureMatrix::Identity(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) adj(i, j) = adj(j, i) = edge(*rng) ? 1.0f : 0.0f;
  }
  return adj;
}

DgnConfig SmallConfig() {
  DgnConfig c;
  c.obs_dim = 11;
  c.encoder_hidden_dim = 24;
  c.hidden_dim = 20;
  c.heads = 3;
  c.head_dim = 5;
  c.relation_layers = 2;
  return c;
}

TEST(DgnTensorShapesTest, NamesAndShapesFollowTheConfig) {
  DgnConfig c = SmallConfig();
  const auto shapes = DgnTensorShapes(c);
  ASSERT_EQ(shapes.size(), 2u * (2 + 4 * 2 + 1));
  EXPECT_EQ(shapes[0].first, "encoder_0.weight");
  EXPECT_EQ(shapes[0].second, std::make_pair(24, 11));
  EXPECT_EQ(shapes[1].first, "encoder_0.bias");
  EXPECT_EQ(shapes[1].second, std::make_pair(24, 1));
  EXPECT_EQ(shapes[4].first, "relation_0_query.weight");
  EXPECT_EQ(shapes[4].second, std::make_pair(15, 20));
  EXPECT_EQ(shapes[10].first, "relation_0_out.weight");
  EXPECT_EQ(shapes[10].second, std::make_pair(20, 15));
  EXPECT_EQ(shapes.back().first, "q_head.bias");
  EXPECT_EQ(shapes[shapes.size() - 2].second, std::make_pair(3, 60));
  c.encoder_hidden_dim = 0;
  c.relation_layers = 1;
  const auto single = DgnTensorShapes(c);
  ASSERT_EQ(single.size(), 2u * (1 + 4 + 1));
  EXPECT_EQ(single[0].second, std::make_pair(20, 11));
  EXPECT_EQ(single.back().second, std::make_pair(3, 1));
}

TEST(DgnEigenCreateTest, RefusesMissingWrongShapedExtraAndNonFiniteTensors) {
  const DgnConfig c = SmallConfig();
  std::string error;
  NamedTensors missing = RandomDgnTensors(c, 1);
  missing.erase("relation_1_key.bias");
  EXPECT_EQ(DgnEigen::Create(c, missing, &error), nullptr);
  EXPECT_NE(error.find("relation_1_key.bias\" is missing"), std::string::npos) << error;

  NamedTensors wrong = RandomDgnTensors(c, 1);
  wrong["q_head.weight"] = FeatureMatrix::Zero(3, 59);
  EXPECT_EQ(DgnEigen::Create(c, wrong, &error), nullptr);
  EXPECT_NE(error.find("q_head.weight\" is 3x59, expected 3x60"), std::string::npos) << error;

  NamedTensors extra = RandomDgnTensors(c, 1);
  extra["bogus"] = FeatureMatrix::Zero(1, 1);
  EXPECT_EQ(DgnEigen::Create(c, extra, &error), nullptr);
  EXPECT_NE(error.find("bogus"), std::string::npos) << error;

  NamedTensors nan = RandomDgnTensors(c, 1);
  nan["encoder_1.bias"](2, 0) = std::nanf("");
  EXPECT_EQ(DgnEigen::Create(c, nan, &error), nullptr);
  EXPECT_NE(error.find("non-finite"), std::string::npos) << error;

  DgnConfig bad = c;
  bad.heads = 0;
  EXPECT_EQ(DgnEigen::Create(bad, RandomDgnTensors(c, 1), &error), nullptr);
  EXPECT_NE(error.find("heads=0"), std::string::npos) << error;
}

TEST(DgnEigenTest, RandomTensorsAreDeterministic) {
  const DgnConfig c = SmallConfig();
  const NamedTensors a = RandomDgnTensors(c, 5), b = RandomDgnTensors(c, 5),
                     d = RandomDgnTensors(c, 6);
  for (const auto& [name, m] : a) {
    EXPECT_EQ(m, b.at(name)) << name;
    EXPECT_NE(m, d.at(name)) << name;
    // Within torch's default bound 1/sqrt(fan_in).
    EXPECT_LE(m.cwiseAbs().maxCoeff(), 1.0f / std::sqrt(11.0f) + 1e-6f) << name;
  }
}

struct ConfigCase {
  int encoder_hidden_dim, hidden_dim, heads, head_dim, relation_layers;
};

class DgnEigenReferenceTest : public testing::TestWithParam<ConfigCase> {};

// Covers the kernels' edge cases: agent counts not a multiple of 4, widths not a multiple of
// the 16-float tile, no encoder hidden layer, zero to three relation layers.
TEST_P(DgnEigenReferenceTest, MatchesDoublePrecisionTranscription) {
  const ConfigCase& p = GetParam();
  DgnConfig c;
  c.obs_dim = 13;
  c.encoder_hidden_dim = p.encoder_hidden_dim;
  c.hidden_dim = p.hidden_dim;
  c.heads = p.heads;
  c.head_dim = p.head_dim;
  c.relation_layers = p.relation_layers;
  const auto net = MakeNet(c, 42);
  std::mt19937 rng(3);
  for (int n : {1, 2, 3, 4, 5, 7, 8, 9, 16, 17, 33}) {
    const FeatureMatrix obs = RandomObs(n, c.obs_dim, &rng);
    const FeatureMatrix adj = RandomAdjacency(n, 0.4, &rng);
    const FeatureMatrix q = net->Forward(obs, adj);
    ASSERT_EQ(q.rows(), n);
    ASSERT_EQ(q.cols(), kNumActions);
    const Matrix ref = ReferenceForward(c, net->tensors(), obs, adj);
    EXPECT_LT((q.cast<double>() - ref).cwiseAbs().maxCoeff(), 1e-5) << "n=" << n;
  }
}

INSTANTIATE_TEST_SUITE_P(Configs, DgnEigenReferenceTest,
                         testing::Values(ConfigCase{128, 128, 8, 16, 2},
                                         ConfigCase{24, 20, 3, 5, 2}, ConfigCase{0, 17, 1, 7, 1},
                                         ConfigCase{0, 32, 4, 8, 0}, ConfigCase{9, 33, 2, 3, 3}));

TEST(DgnEigenTest, EmptyInputGivesEmptyOutput) {
  const auto net = MakeNet(SmallConfig(), 1);
  const FeatureMatrix q = net->Forward(FeatureMatrix(0, 11), FeatureMatrix(0, 0));
  EXPECT_EQ(q.rows(), 0);
  EXPECT_EQ(q.cols(), kNumActions);
}

TEST(DgnEigenTest, ForwardIntoEqualsForwardAndReusesOutput) {
  const auto net = MakeNet(SmallConfig(), 1);
  std::mt19937 rng(8);
  FeatureMatrix q;
  for (int n : {6, 2, 6}) {
    const FeatureMatrix obs = RandomObs(n, 11, &rng);
    const FeatureMatrix adj = RandomAdjacency(n, 0.5, &rng);
    net->ForwardInto(obs, adj, &q);
    EXPECT_EQ(q, net->Forward(obs, adj));
  }
}

// Path 0-1-2-3-4 and a separate pair 5-6: with L relation layers a UAV sees exactly the
// UAVs within L hops.
TEST(DgnEigenMaskingTest, QDependsOnlyOnUavsWithinRelationLayersHops) {
  const DgnConfig c = SmallConfig();  // 2 layers
  const auto net = MakeNet(c, 9);
  std::mt19937 rng(11);
  const int n = 7;
  FeatureMatrix adj = FeatureMatrix::Identity(n, n);
  for (auto [a, b] : {std::pair{0, 1}, {1, 2}, {2, 3}, {3, 4}, {5, 6}}) adj(a, b) = adj(b, a) = 1;
  const FeatureMatrix obs = RandomObs(n, c.obs_dim, &rng);
  const FeatureMatrix q = net->Forward(obs, adj);

  auto changed = [&](int who) {
    FeatureMatrix other = obs;
    other.row(who) = RandomObs(1, c.obs_dim, &rng);
    return net->Forward(other, adj);
  };
  // UAV 3 is 3 hops from 0 and in no path to 5, 6: their Q values are bit-identical.
  const FeatureMatrix q3 = changed(3);
  EXPECT_EQ(q3.row(0), q.row(0));
  EXPECT_EQ(q3.row(5), q.row(5));
  EXPECT_EQ(q3.row(6), q.row(6));
  EXPECT_NE(q3.row(3), q.row(3));
  EXPECT_NE(q3.row(2), q.row(2));  // neighbour
  EXPECT_NE(q3.row(1), q.row(1));  // two hops
  // The other component does not see the path at all, and vice versa.
  const FeatureMatrix q6 = changed(6);
  for (int i = 0; i <= 4; ++i) EXPECT_EQ(q6.row(i), q.row(i)) << i;
  EXPECT_NE(q6.row(5), q.row(5));
}

TEST(DgnEigenMaskingTest, PermutingAgentsPermutesQValues) {
  const DgnConfig c = SmallConfig();
  const auto net = MakeNet(c, 4);
  std::mt19937 rng(21);
  for (int n : {2, 5, 12}) {
    const FeatureMatrix obs = RandomObs(n, c.obs_dim, &rng);
    const FeatureMatrix adj = RandomAdjacency(n, 0.5, &rng);
    std::vector<int> perm(n);
    std::iota(perm.begin(), perm.end(), 0);
    std::shuffle(perm.begin(), perm.end(), rng);
    FeatureMatrix pobs(n, c.obs_dim), padj(n, n);
    for (int i = 0; i < n; ++i) {
      pobs.row(i) = obs.row(perm[i]);
      for (int j = 0; j < n; ++j) padj(i, j) = adj(perm[i], perm[j]);
    }
    const FeatureMatrix q = net->Forward(obs, adj);
    const FeatureMatrix pq = net->Forward(pobs, padj);
    for (int i = 0; i < n; ++i) {
      EXPECT_LT((pq.row(i) - q.row(perm[i])).cwiseAbs().maxCoeff(), 1e-5f) << "n=" << n;
    }
  }
}

TEST(DgnEigenMaskingTest, PaddingAgentsDoNotChangeRealAgents) {
  const DgnConfig c = SmallConfig();
  const auto net = MakeNet(c, 4);
  std::mt19937 rng(5);
  const int n = 5, padded = 11;
  const FeatureMatrix obs = RandomObs(n, c.obs_dim, &rng);
  const FeatureMatrix adj = RandomAdjacency(n, 0.6, &rng);
  FeatureMatrix pobs = FeatureMatrix::Zero(padded, c.obs_dim);
  FeatureMatrix padj = FeatureMatrix::Identity(padded, padded);
  pobs.topRows(n) = obs;
  padj.topLeftCorner(n, n) = adj;
  const FeatureMatrix q = net->Forward(obs, adj);
  const FeatureMatrix pq = net->Forward(pobs, padj);
  EXPECT_EQ(pq.topRows(n), q);
  // Padding rows with no adjacency at all (not even the self loop) are harmless too.
  padj.bottomRightCorner(padded - n, padded - n).setZero();
  const FeatureMatrix pq0 = net->Forward(pobs, padj);
  EXPECT_EQ(pq0.topRows(n), q);
  EXPECT_TRUE(pq0.allFinite());
}

TEST(ArgmaxActionTest, TiesGoToTheLowestIndex) {
  const float tie[] = {1.0f, 1.0f, 1.0f};
  EXPECT_EQ(ArgmaxAction(tie, 3), 0);
  const float right[] = {0.0f, 0.5f, 0.7f};
  EXPECT_EQ(ArgmaxAction(right, 3), 2);
  const float none_right_tie[] = {-1.0f, 2.0f, 2.0f};
  EXPECT_EQ(ArgmaxAction(none_right_tie, 3), 1);
}

TEST(AdjacencyWithSelfLoopsTest, IndexesByPositionInNodes) {
  std::vector<Conflict> edges(3);
  edges[0].a = 0, edges[0].b = 3;
  edges[1].a = 1, edges[1].b = 2;
  edges[2].a = 3, edges[2].b = 5;
  const ConflictGraph graph(6, edges);
  const FeatureMatrix adj = AdjacencyWithSelfLoops(graph, {5, 3, 0});
  FeatureMatrix expected(3, 3);
  expected << 1, 1, 0,  //
      1, 1, 1,          //
      0, 1, 1;
  EXPECT_EQ(adj, expected);
}

// Two converging UAVs, a third far away, a non-cooperative intruder on the first.
Traffic ConflictTraffic() {
  Traffic t;
  auto uav = [](std::string id, double east, double north, double track, double speed) {
    UavState s;
    s.id = std::move(id);
    s.east_m = east;
    s.north_m = north;
    s.alt_m = 100.0;
    s.track_deg = track;
    s.intended_track_deg = track;
    s.speed_mps = speed;
    return s;
  };
  t.uavs.push_back(uav("A", 0, 0, 90, 10));
  t.uavs.push_back(uav("B", 150, 0, 270, 10));
  t.uavs.push_back(uav("C", 5000, 5000, 0, 10));
  t.uavs.push_back(uav("D", 0, 120, 180, 10));
  t.uavs.back().cooperative = false;
  return t;
}

TEST(DgnPolicyTest, AdvisesConflictedCooperativeUavsWithTheArgmaxOfTheirComponent) {
  DgnConfig c;
  c.obs_dim = FeatureDim(FeatureSet::kRelative);
  c.hidden_dim = 32;
  c.encoder_hidden_dim = 32;
  c.heads = 4;
  c.head_dim = 8;
  std::shared_ptr<const DgnEigen> net = MakeNet(c, 17);
  const SeparationParams sep;
  const DgnPolicy policy(net, FeatureSet::kRelative, sep);
  EXPECT_EQ(policy.Name(), "dgn");
  const Traffic traffic = ConflictTraffic();
  const ConflictGraph graph = BuildConflictGraph(traffic, sep);
  ASSERT_GE(graph.edges().size(), 1u);
  const Decision d = policy.Decide(graph, traffic);
  ASSERT_EQ(d.uavs.size(), traffic.uavs.size());
  const std::vector<bool> advised = AdvisedMask(graph, traffic);
  int advised_count = 0;
  for (const std::vector<int>& component : graph.Components()) {
    const FeatureMatrix q =
        net->Forward(ComputeFeatures(FeatureSet::kRelative, graph, traffic, component, sep),
                     AdjacencyWithSelfLoops(graph, component));
    for (size_t r = 0; r < component.size(); ++r) {
      const UavDecision& u = d.uavs[component[r]];
      ASSERT_EQ(u.advised, advised[component[r]]);
      if (!u.advised) continue;
      ++advised_count;
      const int best = ArgmaxAction(q.data() + r * kNumActions, kNumActions);
      EXPECT_EQ(static_cast<int>(u.action), best);
      EXPECT_DOUBLE_EQ(u.target_track_deg, WrapDeg360(traffic.uavs[component[r]].track_deg +
                                                      ActionDeltaDeg(static_cast<Action>(best))));
      for (int a = 0; a < kNumActions; ++a) EXPECT_EQ(u.scores[a], q(r, a));
    }
  }
  EXPECT_GE(advised_count, 1);
  // C has no conflict, D is non-cooperative: both hold with zero scores.
  for (int i : {2, 3}) {
    EXPECT_FALSE(d.uavs[i].advised) << i;
    EXPECT_EQ(d.uavs[i].action, Action::kNone);
    EXPECT_EQ(d.uavs[i].target_track_deg, traffic.uavs[i].track_deg);
    EXPECT_EQ(d.uavs[i].scores, (std::array<float, kNumActions>{}));
  }
}

TEST(DgnPolicyTest, RefusesANetworkOfTheWrongObservationSize) {
  DgnConfig c = SmallConfig();
  std::shared_ptr<const DgnEigen> net = MakeNet(c, 1);
  EXPECT_THROW(DgnPolicy(net, FeatureSet::kRelative, SeparationParams{}), std::invalid_argument);
  EXPECT_THROW(DgnPolicy(nullptr, FeatureSet::kRelative, SeparationParams{}),
               std::invalid_argument);
}

}  // namespace
}  // namespace uavcr
