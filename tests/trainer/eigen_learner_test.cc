// The hand-written backward pass of EigenLearner against LibTorch autograd (DqnLearner) on
// the same weights and batches, and its checkpoint round trip.
#include "trainer/eigen_learner.h"

#include <filesystem>
#include <random>

#include "core/random.h"
#include "gtest/gtest.h"
#include "trainer/dqn_learner.h"

namespace uavcr::trainer {
namespace {

LearnerOptions SmallOptions() {
  LearnerOptions o;
  o.config.obs_dim = 5;
  o.config.encoder_hidden_dim = 12;
  o.config.hidden_dim = 8;
  o.config.heads = 2;
  o.config.head_dim = 4;
  o.config.relation_layers = 2;
  o.lr = 1e-3;
  o.gamma = 0.9;
  o.beta = 0.1;
  o.seed = 11;
  return o;
}

// A batch of 6 samples of 1 to 4 agents padded to 4, random graphs, some done.
Batch RandomBatch(uint64_t seed, int obs_dim) {
  std::mt19937_64 rng(seed);
  std::mt19937_64 taught_rng(seed + 1000);  // apart, so that the other draws stay as they were
  std::mt19937_64 label_rng(seed + 2000);
  ReplayBuffer replay(16, obs_dim);
  for (int s = 0; s < 6; ++s) {
    const int n = 1 + s % 4;
    Transition t;
    t.num_agents = n;
    for (int k = 0; k < n * obs_dim; ++k) {
      t.obs.push_back(static_cast<float>(UniformReal(rng, -1, 1)));
      t.next_obs.push_back(static_cast<float>(UniformReal(rng, -1, 1)));
    }
    t.adjacency.assign(n * n, 0);
    for (int i = 0; i < n; ++i) {
      t.adjacency[i * n + i] = 1;
      for (int j = i + 1; j < n; ++j) {
        if (UniformReal(rng, 0, 1) < 0.6) t.adjacency[i * n + j] = t.adjacency[j * n + i] = 1;
      }
      t.actions.push_back(static_cast<uint8_t>(UniformIndex(rng, 3)));
      t.rewards.push_back(static_cast<float>(UniformReal(rng, -2, 0)));
      t.mask.push_back(UniformReal(rng, 0, 1) < 0.8);
      t.next_mask.push_back(UniformReal(rng, 0, 1) < 0.5);
      t.taught.push_back(UniformReal(taught_rng, 0, 1) < 0.5);
    }
    // Half the transitions labelled by a teacher that did not fly (TrainOptions::
    // student_flies): the margin loss then pulls toward the label, not the flown action.
    if (s % 2 == 1) {
      for (int i = 0; i < n; ++i)
        t.labels.push_back(static_cast<uint8_t>(UniformIndex(label_rng, 3)));
    }
    t.done = s == 2;
    replay.Add(std::move(t));
  }
  Batch batch;
  replay.Sample(12, rng, &batch);
  return batch;
}

void ExpectNear(const NamedTensors& a, const NamedTensors& b, float tol) {
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, m] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    const FeatureMatrix& n = b.at(name);
    ASSERT_EQ(m.rows(), n.rows()) << name;
    ASSERT_EQ(m.cols(), n.cols()) << name;
    const float scale = std::max(1.0f, n.cwiseAbs().maxCoeff());
    EXPECT_LE((m - n).cwiseAbs().maxCoeff(), tol * scale) << name;
  }
}

class EigenVsTorch : public ::testing::TestWithParam<int> {};

TEST_P(EigenVsTorch, LossAndGradientsAgreeWithAutograd) {
  LearnerOptions o = SmallOptions();
  o.double_dqn = GetParam() & 1;
  o.bootstrap_unadvised = GetParam() & 2;
  o.huber = GetParam() & 4;
  o.margin_weight = (GetParam() & 8) ? 0.7 : 0.0;
  auto eigen = EigenLearner::Create(o);
  auto torch = DqnLearner::Create(o);
  ASSERT_TRUE(eigen.ok()) << eigen.status();
  ASSERT_TRUE(torch.ok()) << torch.status();
  ExpectNear((*eigen)->Export(), (*torch)->Export(), 0.0f);  // same initial weights
  const Batch batch = RandomBatch(5 + GetParam(), o.config.obs_dim);
  NamedTensors ge, gt;
  const float le = (*eigen)->LossAndGradients(batch, &ge);
  const float lt = (*torch)->LossAndGradients(batch, &gt);
  EXPECT_NEAR(le, lt, 1e-5f * std::max(1.0f, std::abs(lt)));
  ExpectNear(ge, gt, 1e-4f);
}

TEST_P(EigenVsTorch, UpdatesFollowTheSameTrajectory) {
  LearnerOptions o = SmallOptions();
  o.double_dqn = GetParam() & 1;
  o.margin_weight = (GetParam() & 8) ? 0.7 : 0.0;
  auto eigen = EigenLearner::Create(o);
  auto torch = DqnLearner::Create(o);
  ASSERT_TRUE(eigen.ok() && torch.ok());
  for (int step = 0; step < 20; ++step) {
    const Batch batch = RandomBatch(100 + step, o.config.obs_dim);
    const float le = (*eigen)->Update(batch);
    const float lt = (*torch)->Update(batch);
    EXPECT_NEAR(le, lt, 1e-4f * std::max(1.0f, std::abs(lt))) << "step " << step;
  }
  ExpectNear((*eigen)->Export(), (*torch)->Export(), 1e-4f);
}

INSTANTIATE_TEST_SUITE_P(Variants, EigenVsTorch, ::testing::Range(0, 16));

TEST(EigenLearner, LossDecreasesOnAFixedBatch) {
  LearnerOptions o = SmallOptions();
  o.beta = 0.0;  // fixed targets
  auto learner = EigenLearner::Create(o);
  ASSERT_TRUE(learner.ok());
  const Batch batch = RandomBatch(3, o.config.obs_dim);
  const float first = (*learner)->Update(batch);
  float last = first;
  for (int i = 0; i < 200; ++i) last = (*learner)->Update(batch);
  EXPECT_LT(last, 0.2f * first);
}

// Rows of `batch` that are advised and taught, and how many of them have the taught action
// (the flown one, or the teacher's label where the network flew) as the network's argmax.
std::pair<int, int> TaughtArgmax(EigenLearner& learner, const Batch& batch) {
  const FeatureMatrix q = learner.Forward(batch);
  int rows = 0, argmax = 0;
  for (int r = 0; r < q.rows(); ++r) {
    if (batch.mask[r] == 0.0f || batch.taught[r] == 0.0f) continue;
    ++rows;
    int best = 0;
    for (int a = 1; a < q.cols(); ++a) {
      if (q(r, a) > q(r, best)) best = a;
    }
    argmax += best == batch.labels[r];
  }
  return {rows, argmax};
}

// The TD loss alone moves only the taken action's Q toward its (negative) target, so other
// actions keep their higher initial values; the margin loss puts the taught one on top.
TEST(EigenLearner, MarginPutsTheTaughtActionOnTop) {
  for (const double weight : {0.0, 1.0}) {
    LearnerOptions o = SmallOptions();
    o.gamma = 0.0;
    o.margin_weight = weight;
    auto learner = EigenLearner::Create(o);
    ASSERT_TRUE(learner.ok());
    Batch batch = RandomBatch(4, o.config.obs_dim);
    for (float& r : batch.rewards) r -= 3.0f;
    for (float& t : batch.taught) t = 1.0f;
    for (int i = 0; i < 4000; ++i) (*learner)->Update(batch);
    const auto [rows, argmax] = TaughtArgmax(**learner, batch);
    ASSERT_GT(rows, 5);
    if (weight == 0.0) {
      EXPECT_LT(argmax, rows) << "the TD loss alone already ranks every taught action first";
    } else {
      EXPECT_EQ(argmax, rows);
    }
  }
}

TEST(EigenLearner, ForwardMatchesTheServingNetwork) {
  LearnerOptions o = SmallOptions();
  auto learner = EigenLearner::Create(o);
  ASSERT_TRUE(learner.ok());
  const Batch batch = RandomBatch(8, o.config.obs_dim);
  const FeatureMatrix q = (*learner)->Forward(batch);
  auto net = (*learner)->ActingNet();
  ASSERT_NE(net, nullptr);
  const int n = batch.max_agents;
  const int d = batch.obs_dim;
  for (int b = 0; b < batch.size; ++b) {
    FeatureMatrix obs(n, d), adj(n, n);
    for (int i = 0; i < n; ++i) {
      for (int k = 0; k < d; ++k) obs(i, k) = batch.obs[(b * n + i) * d + k];
      for (int j = 0; j < n; ++j) adj(i, j) = batch.adjacency[(b * n + i) * n + j];
    }
    const FeatureMatrix qs = net->Forward(obs, adj);
    EXPECT_LE((qs - q.middleRows(b * n, n)).cwiseAbs().maxCoeff(), 1e-5f) << "sample " << b;
  }
}

TEST(EigenLearner, CheckpointRoundTripContinuesIdentically) {
  LearnerOptions o = SmallOptions();
  auto a = EigenLearner::Create(o);
  ASSERT_TRUE(a.ok());
  for (int i = 0; i < 5; ++i) (*a)->Update(RandomBatch(i, o.config.obs_dim));
  const auto dir = std::filesystem::temp_directory_path() / "uavcr_eigen_learner_ckpt";
  std::filesystem::remove_all(dir);
  ASSERT_TRUE((*a)->SaveCheckpoint(dir).ok());
  LearnerOptions other = o;
  other.seed = 99;
  auto b = EigenLearner::Create(other);
  ASSERT_TRUE(b.ok());
  ASSERT_TRUE((*b)->LoadCheckpoint(dir).ok());
  const Batch next = RandomBatch(50, o.config.obs_dim);
  EXPECT_EQ((*a)->Update(next), (*b)->Update(next));
  ExpectNear((*a)->Export(), (*b)->Export(), 0.0f);
  // A checkpoint of another shape is refused.
  LearnerOptions wide = o;
  wide.config.hidden_dim = 16;
  auto c = EigenLearner::Create(wide);
  ASSERT_TRUE(c.ok());
  EXPECT_FALSE((*c)->LoadCheckpoint(dir).ok());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace uavcr::trainer
