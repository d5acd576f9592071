// The LibTorch network: same numbers as the Eigen serving path, batching with padding,
// tensor export/import, a model written from a torch network serves the same Q values, and
// the network learns (loss decreases on a fixed batch). The only test file with torch.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <random>

#include "model/model_store.h"
#include "model/model_writer.h"
#include "model/torch/network.h"
#include "core/dgn_eigen.h"

namespace uavcr::model {
namespace {

DgnConfig DefaultConfig() {
  DgnConfig c;  // 128 / 128, 8 heads of 16, 2 layers (SPEC §11)
  c.obs_dim = FeatureDim(FeatureSet::kRelative);
  return c;
}

FeatureMatrix RandomObs(int n, int dim, std::mt19937* rng) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  FeatureMatrix obs(n, dim);
  for (int i = 0; i < obs.size(); ++i) obs.data()[i] = u(*rng);
  return obs;
}

FeatureMatrix RandomAdjacency(int n, std::mt19937* rng) {
  // Density varies per graph: from nearly isolated agents to fully connected.
  const double p = std::uniform_real_distribution<double>(0.0, 1.0)(*rng);
  std::bernoulli_distribution edge(p);
  FeatureMatrix adj = FeatureMatrix::Identity(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) adj(i, j) = adj(j, i) = edge(*rng) ? 1.0f : 0.0f;
  }
  return adj;
}

std::unique_ptr<DgnEigen> EigenOf(DgnNet& net) {
  std::string error;
  auto eigen = DgnEigen::Create(net->config(), ExportTensors(net), &error);
  EXPECT_NE(eigen, nullptr) << error;
  return eigen;
}

FeatureMatrix TorchForward(DgnNet& net, const FeatureMatrix& obs, const FeatureMatrix& adj) {
  torch::NoGradGuard no_grad;
  const int64_t n = obs.rows();
  const torch::Tensor q =
      net->forward(ToTensor(obs).view({1, n, obs.cols()}), ToTensor(adj).view({1, n, n}));
  return ToFeatureMatrix(q[0]);
}

// Argmax agreement, except where the top two are within float noise of each other.
void ExpectSameGreedyActions(const FeatureMatrix& a, const FeatureMatrix& b, int* skipped) {
  for (int i = 0; i < a.rows(); ++i) {
    std::array<float, kNumActions> row;
    for (int k = 0; k < kNumActions; ++k) row[k] = b(i, k);
    std::sort(row.begin(), row.end());
    if (row[kNumActions - 1] - row[kNumActions - 2] < 1e-5f) {
      ++*skipped;
      continue;
    }
    EXPECT_EQ(ArgmaxAction(a.data() + i * kNumActions, kNumActions),
              ArgmaxAction(b.data() + i * kNumActions, kNumActions))
        << "agent " << i;
  }
}

TEST(DgnEquivalenceTest, EigenMatchesTorchOnRandomGraphsOf1To32Agents) {
  torch::manual_seed(1);
  DgnNet net(DefaultConfig());
  const auto eigen = EigenOf(net);
  std::mt19937 rng(2);
  int skipped = 0;
  for (int n = 1; n <= 32; ++n) {
    for (int repeat = 0; repeat < 3; ++repeat) {
      const FeatureMatrix obs = RandomObs(n, net->config().obs_dim, &rng);
      const FeatureMatrix adj = RandomAdjacency(n, &rng);
      const FeatureMatrix qt = TorchForward(net, obs, adj);
      const FeatureMatrix qe = eigen->Forward(obs, adj);
      ASSERT_EQ(qe.rows(), n);
      EXPECT_LT((qe - qt).cwiseAbs().maxCoeff(), 1e-5f) << "n=" << n;
      ExpectSameGreedyActions(qe, qt, &skipped);
    }
  }
  EXPECT_LT(skipped, 5);
}

TEST(DgnEquivalenceTest, EigenMatchesTorchWithoutEncoderHiddenLayerAndOddSizes) {
  torch::manual_seed(3);
  DgnConfig c;
  c.obs_dim = 7;
  c.encoder_hidden_dim = 0;
  c.hidden_dim = 21;
  c.heads = 3;
  c.head_dim = 5;
  c.relation_layers = 3;
  DgnNet net(c);
  const auto eigen = EigenOf(net);
  std::mt19937 rng(4);
  for (int n : {1, 2, 5, 13, 32}) {
    const FeatureMatrix obs = RandomObs(n, c.obs_dim, &rng);
    const FeatureMatrix adj = RandomAdjacency(n, &rng);
    EXPECT_LT((eigen->Forward(obs, adj) - TorchForward(net, obs, adj)).cwiseAbs().maxCoeff(), 1e-5f)
        << "n=" << n;
  }
}

TEST(DgnEquivalenceTest, PaddedBatchGivesEachGraphItsOwnQValues) {
  torch::manual_seed(5);
  DgnNet net(DefaultConfig());
  const auto eigen = EigenOf(net);
  std::mt19937 rng(6);
  std::vector<FeatureMatrix> obs, adj;
  for (int n : {3, 1, 7, 4}) {
    obs.push_back(RandomObs(n, net->config().obs_dim, &rng));
    adj.push_back(RandomAdjacency(n, &rng));
  }
  std::vector<const FeatureMatrix*> obs_ptr, adj_ptr;
  for (size_t b = 0; b < obs.size(); ++b) {
    obs_ptr.push_back(&obs[b]);
    adj_ptr.push_back(&adj[b]);
  }
  const PaddedBatch batch = PadBatch(obs_ptr, adj_ptr, /*n_max=*/9);
  ASSERT_EQ(batch.obs.sizes(), (std::vector<int64_t>{4, 9, net->config().obs_dim}));
  EXPECT_EQ(batch.agent_mask.sum().item<float>(), 15.0f);
  torch::NoGradGuard no_grad;
  const torch::Tensor q = net->forward(batch.obs, batch.adjacency);
  for (size_t b = 0; b < obs.size(); ++b) {
    const int64_t n = obs[b].rows();
    const FeatureMatrix qb = ToFeatureMatrix(q[b].slice(0, 0, n));
    EXPECT_LT((qb - eigen->Forward(obs[b], adj[b])).cwiseAbs().maxCoeff(), 1e-5f) << b;
  }
  EXPECT_THROW(PadBatch(obs_ptr, adj_ptr, 5), std::invalid_argument);
  EXPECT_THROW(PadBatch(obs_ptr, {adj_ptr[0]}), std::invalid_argument);
}

TEST(DgnNetTensorsTest, ExportImportRoundTripIsBitExact) {
  torch::manual_seed(7);
  DgnNet a(DefaultConfig());
  torch::manual_seed(8);
  DgnNet b(DefaultConfig());
  const NamedTensors exported = ExportTensors(a);
  const auto shapes = DgnTensorShapes(DefaultConfig());
  ASSERT_EQ(exported.size(), shapes.size());
  for (const auto& [name, shape] : shapes) {
    ASSERT_TRUE(exported.count(name)) << name;
    EXPECT_EQ(exported.at(name).rows(), shape.first) << name;
    EXPECT_EQ(exported.at(name).cols(), shape.second) << name;
  }
  std::string error;
  ASSERT_TRUE(ImportTensors(b, exported, &error)) << error;
  const NamedTensors back = ExportTensors(b);
  for (const auto& [name, m] : exported) {
    EXPECT_EQ(std::memcmp(back.at(name).data(), m.data(), sizeof(float) * m.size()), 0) << name;
  }
  // Imported weights are leaves that still train.
  for (const auto& p : b->parameters()) EXPECT_TRUE(p.requires_grad());
}

TEST(DgnNetTensorsTest, ImportRefusesMissingExtraAndWrongShapes) {
  DgnNet net(DefaultConfig());
  const NamedTensors good = ExportTensors(net);
  std::string error;
  NamedTensors missing = good;
  missing.erase("relation_1_value.weight");
  EXPECT_FALSE(ImportTensors(net, missing, &error));
  EXPECT_NE(error.find("relation_1_value.weight\" is missing"), std::string::npos) << error;
  NamedTensors extra = good;
  extra["nope"] = FeatureMatrix::Zero(1, 1);
  EXPECT_FALSE(ImportTensors(net, extra, &error));
  EXPECT_NE(error.find("nope"), std::string::npos) << error;
  NamedTensors wrong = good;
  wrong["q_head.bias"] = FeatureMatrix::Zero(4, 1);
  EXPECT_FALSE(ImportTensors(net, wrong, &error));
  EXPECT_NE(error.find("q_head.bias\" is 4x1, expected 3x1"), std::string::npos) << error;
}

TEST(DgnNetTest, LossDecreasesOnAFixedBatch) {
  torch::manual_seed(9);
  DgnConfig c = DefaultConfig();
  c.hidden_dim = 32;
  c.encoder_hidden_dim = 32;
  c.heads = 4;
  c.head_dim = 8;
  DgnNet net(c);
  const torch::Tensor obs = torch::rand({8, 4, c.obs_dim}) * 2 - 1;
  const torch::Tensor adj =
      ((torch::rand({8, 4, 4}) > 0.5).to(torch::kFloat32) + torch::eye(4)).clamp_max(1.0);
  const torch::Tensor target = torch::randn({8, 4, kNumActions});
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(1e-3));
  auto loss_now = [&] { return torch::mse_loss(net->forward(obs, adj), target); };
  const float initial = loss_now().item<float>();
  float last = initial;
  for (int step = 0; step < 50; ++step) {
    adam.zero_grad();
    torch::Tensor loss = loss_now();
    loss.backward();
    adam.step();
    last = loss.item<float>();
  }
  EXPECT_LT(loss_now().item<float>(), 0.7f * initial) << "initial " << initial << " last " << last;
}

TEST(DgnNetTest, AModelWrittenFromTorchServesTheSameQValues) {
  torch::manual_seed(10);
  DgnNet net(DefaultConfig());
  const auto root = std::filesystem::path(testing::TempDir()) /
                    ("uavcr_torch_models_" + std::to_string(::getpid()));
  std::filesystem::remove_all(root);
  uavcr::v1::ModelInfo info;
  info.set_name("dgn");
  info.set_version(NextFreeVersion(root, "dgn"));
  *info.mutable_architecture() = ArchitectureFromDgnConfig(net->config());
  info.set_feature_set("relative");
  info.set_radius_m(240.0);
  info.set_half_height_m(15.0);
  info.set_lookahead_s(8.0);
  const auto dir = WriteModelVersion(root, info, ExportTensors(net));
  ASSERT_TRUE(dir.ok()) << dir.status();
  const auto model = LoadModel(*dir);
  ASSERT_TRUE(model.ok()) << model.status();
  std::mt19937 rng(11);
  const FeatureMatrix obs = RandomObs(6, net->config().obs_dim, &rng);
  const FeatureMatrix adj = RandomAdjacency(6, &rng);
  EXPECT_LT((model->net->Forward(obs, adj) - TorchForward(net, obs, adj)).cwiseAbs().maxCoeff(),
            1e-5f);
  // And back into a fresh torch network (fine-tuning from a stored version).
  DgnNet again(DgnConfigFromArchitecture(model->info.architecture()));
  std::string error;
  ASSERT_TRUE(ImportTensors(again, model->net->tensors(), &error)) << error;
  EXPECT_EQ((TorchForward(again, obs, adj) - TorchForward(net, obs, adj)).cwiseAbs().maxCoeff(),
            0.0f);
  std::filesystem::remove_all(root);
}

}  // namespace
}  // namespace uavcr::model
