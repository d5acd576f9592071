// The Eigen learner: the DGN forward pass of core/dgn_eigen.h batched over a padded
// minibatch, its backward pass written out by hand (ReLU linears, masked softmax attention,
// concatenating Q head), Adam with torch's update rule and the soft target update. Same
// initial weights as DqnLearner for the same seed; gradients agree with LibTorch autograd
// (tests/trainer/eigen_learner_test.cc).
#ifndef UAVCR_TRAINER_EIGEN_LEARNER_H_
#define UAVCR_TRAINER_EIGEN_LEARNER_H_

#include <filesystem>
#include <memory>

#include "trainer/learner.h"

namespace uavcr::trainer {

class EigenLearner final : public Learner {
 public:
  static absl::StatusOr<std::unique_ptr<EigenLearner>> Create(const LearnerOptions& options);
  ~EigenLearner() override;

  float Update(const Batch& batch) override;
  NamedTensors Export() const override;
  absl::Status Import(const NamedTensors& tensors) override;
  absl::Status SaveCheckpoint(const std::filesystem::path& dir) const override;
  absl::Status LoadCheckpoint(const std::filesystem::path& dir) override;
  const LearnerOptions& options() const override { return options_; }

  // Loss and parameter gradients of `batch` without a step (tests compare backends).
  float LossAndGradients(const Batch& batch, NamedTensors* gradients);
  // Online Q values of a batch: B*N rows (agent n of sample b at row b*N + n), num_actions.
  FeatureMatrix Forward(const Batch& batch);

 private:
  struct Impl;
  explicit EigenLearner(LearnerOptions options);
  LearnerOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace uavcr::trainer

#endif  // UAVCR_TRAINER_EIGEN_LEARNER_H_
