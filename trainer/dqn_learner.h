// The LibTorch learner (autograd on model/torch/network.h's DgnNet): the reference
// implementation of trainer/learner.h. This header has no LibTorch include (pimpl): only
// dqn_learner.cc compiles torch headers.
#ifndef UAVCR_TRAINER_DQN_LEARNER_H_
#define UAVCR_TRAINER_DQN_LEARNER_H_

#include <filesystem>
#include <memory>

#include "trainer/learner.h"

namespace uavcr::trainer {

class DqnLearner final : public Learner {
 public:
  static absl::StatusOr<std::unique_ptr<DqnLearner>> Create(const LearnerOptions& options);
  ~DqnLearner() override;

  float Update(const Batch& batch) override;
  NamedTensors Export() const override;
  absl::Status Import(const NamedTensors& tensors) override;
  absl::Status SaveCheckpoint(const std::filesystem::path& dir) const override;
  absl::Status LoadCheckpoint(const std::filesystem::path& dir) override;
  const LearnerOptions& options() const override { return options_; }

  // Loss and parameter gradients of `batch` without a step (tests compare backends).
  float LossAndGradients(const Batch& batch, NamedTensors* gradients);

 private:
  struct Impl;
  explicit DqnLearner(LearnerOptions options);
  LearnerOptions options_;
  std::unique_ptr<Impl> impl_;
};

// Sets LibTorch's intra- and inter-op thread counts (call once, early).
void SetTorchThreads(int threads);

}  // namespace uavcr::trainer

#endif  // UAVCR_TRAINER_DQN_LEARNER_H_
