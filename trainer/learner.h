// The DQN learner interface of the trainer (SPEC §8, paper §3.3): online and target DGN,
// Adam, the minibatch loss 1/|mask| sum (y_i - Q(O_i, C, a_i))^2 over the advised agents,
// with y_i = r_i + gamma^n * (1 - done) * max_a Q'(O'_i, C)_a (the adjacency C of step t for
// both terms; n = 1 but with n-step returns, trainer/n_step.h, where r_i is the n-step
// return and O' the observation n steps on), and the soft target update
// theta' = beta * theta + (1 - beta) * theta'.
//
// Two implementations compute the same thing: DqnLearner (LibTorch autograd, the reference)
// and EigenLearner (hand-written backward pass in Eigen; its gradients are tested against
// LibTorch's). The Eigen one is the default because this machine's LibTorch multiplies
// matrices with the reference BLAS: an Eigen update is about seven times cheaper here.
// Not thread-safe.
#ifndef UAVCR_TRAINER_LEARNER_H_
#define UAVCR_TRAINER_LEARNER_H_

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/dgn_eigen.h"
#include "trainer/rank_group.h"
#include "trainer/replay_buffer.h"

namespace uavcr::trainer {

struct LearnerOptions {
  DgnConfig config;
  double lr = 1e-4;
  double gamma = 0.96;
  // Steps of reward in each stored transition (trainer/n_step.h): the bootstrap is
  // discounted by gamma^n_step.
  int n_step = 1;
  double beta = 0.01;  // soft target rate
  // Double DQN: the online net picks a' and the target net values it.
  bool double_dqn = false;
  // Bootstrap from O' for every agent (the paper), or only for agents advised at t + 1
  // (an agent whose conflicts are over ends its sub-episode there; its future is 0).
  bool bootstrap_unadvised = false;
  bool huber = false;
  double grad_clip = 10.0;  // global L2 norm; <= 0 disables
  // Large-margin loss on the taught rows of a batch (Batch::taught): margin_weight times
  // max_a [Q(s, a) + margin_gap (a != a_T)] - Q(s, a_T), a_T the teacher's action, so that
  // the teacher's action ends up at least margin_gap above every other (Hester et al.,
  // "Deep Q-learning from Demonstrations"). 0: the TD loss alone.
  double margin_weight = 0.0;
  double margin_gap = 0.8;
  uint64_t seed = 1;  // initial weights
};

class Learner {
 public:
  virtual ~Learner() = default;
  // One gradient step on `batch`; returns the loss before the step.
  virtual float Update(const Batch& batch) = 0;
  // Online weights in the weights-file / Eigen form.
  virtual NamedTensors Export() const = 0;
  // Sets the online and the target network.
  virtual absl::Status Import(const NamedTensors& tensors) = 0;
  // Online, target and optimizer state under `dir` (created).
  virtual absl::Status SaveCheckpoint(const std::filesystem::path& dir) const = 0;
  virtual absl::Status LoadCheckpoint(const std::filesystem::path& dir) = 0;
  virtual const LearnerOptions& options() const = 0;

  // An Eigen net from Export(): what the trainer acts with.
  std::shared_ptr<const DgnEigen> ActingNet() const;

  // Data-parallel training: from now on every Update averages its gradients over `group`
  // (before the clip and the step), so ranks that start equal stay equal. Null: alone. The
  // group outlives the updates; a failed average leaves its error in group->status().
  void set_rank_group(RankGroup* group) { rank_group_ = group; }

 protected:
  RankGroup* rank_group_ = nullptr;
};

// backend: "eigen" or "torch".
absl::StatusOr<std::unique_ptr<Learner>> CreateLearner(const std::string& backend,
                                                       const LearnerOptions& options);

}  // namespace uavcr::trainer

#endif  // UAVCR_TRAINER_LEARNER_H_
