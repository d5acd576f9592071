#include "trainer/dqn_learner.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <utility>

#include "absl/strings/str_cat.h"
#include "model/torch/network.h"

namespace uavcr::trainer {

struct DqnLearner::Impl {
  explicit Impl(const LearnerOptions& o)
      : online(o.config),
        target(o.config),
        optimizer(std::make_unique<torch::optim::Adam>(online->parameters(),
                                                       torch::optim::AdamOptions(o.lr))) {}

  void CopyOnlineToTarget() {
    torch::NoGradGuard no_grad;
    auto src = online->parameters();
    auto dst = target->parameters();
    for (size_t i = 0; i < src.size(); ++i) dst[i].copy_(src[i]);
  }

  model::DgnNet online;
  model::DgnNet target;
  std::unique_ptr<torch::optim::Adam> optimizer;
};

DqnLearner::DqnLearner(LearnerOptions options) : options_(std::move(options)) {}
DqnLearner::~DqnLearner() = default;

absl::StatusOr<std::unique_ptr<DqnLearner>> DqnLearner::Create(const LearnerOptions& options) {
  if (std::string err = ValidateDgnConfig(options.config); !err.empty()) {
    return absl::InvalidArgumentError(absl::StrCat("DGN config: ", err));
  }
  try {
    std::unique_ptr<DqnLearner> learner(new DqnLearner(options));
    learner->impl_ = std::make_unique<Impl>(options);
    // Same initial weights as the Eigen learner for the same seed.
    if (auto st = learner->Import(RandomDgnTensors(options.config, options.seed)); !st.ok()) {
      return st;
    }
    learner->impl_->target->eval();
    for (auto& p : learner->impl_->target->parameters()) p.set_requires_grad(false);
    return learner;
  } catch (const c10::Error& e) {
    return absl::InternalError(absl::StrCat("creating the DGN: ", e.what_without_backtrace()));
  }
}

namespace {

torch::Tensor Blob(const std::vector<float>& v, at::IntArrayRef shape) {
  // from_blob does not copy; the batch outlives the call and is never written through.
  return torch::from_blob(const_cast<float*>(v.data()), shape, torch::kFloat32);
}

}  // namespace

float DqnLearner::LossAndGradients(const Batch& batch, NamedTensors* gradients) {
  const int64_t b = batch.size;
  const int64_t n = batch.max_agents;
  const int64_t d = batch.obs_dim;
  auto obs = Blob(batch.obs, {b, n, d});
  auto next_obs = Blob(batch.next_obs, {b, n, d});
  auto adj = Blob(batch.adjacency, {b, n, n});
  auto actions =
      torch::from_blob(const_cast<int64_t*>(batch.actions.data()), {b, n, 1}, torch::kInt64);
  auto rewards = Blob(batch.rewards, {b, n});
  auto mask = Blob(batch.mask, {b, n});
  auto next_mask = Blob(batch.next_mask, {b, n});
  auto not_done = Blob(batch.not_done, {b, 1});

  torch::Tensor y;
  {
    torch::NoGradGuard no_grad;
    // SPEC §8: the next state's Q uses the adjacency of step t.
    torch::Tensor q_next_target = impl_->target->forward(next_obs, adj);
    torch::Tensor q_next;
    if (options_.double_dqn) {
      torch::Tensor a_star = impl_->online->forward(next_obs, adj).argmax(2, true);
      q_next = q_next_target.gather(2, a_star).squeeze(2);
    } else {
      q_next = std::get<0>(q_next_target.max(2));
    }
    torch::Tensor boot = not_done.expand({b, n});
    if (!options_.bootstrap_unadvised) boot = boot * next_mask;
    y = rewards + std::pow(options_.gamma, std::max(1, options_.n_step)) * boot * q_next;
  }
  torch::Tensor q_all = impl_->online->forward(obs, adj);
  torch::Tensor q = q_all.gather(2, actions).squeeze(2);
  torch::Tensor per;
  if (options_.huber) {
    per = torch::nn::functional::huber_loss(
        q, y, torch::nn::functional::HuberLossFuncOptions().reduction(torch::kNone));
  } else {
    per = (q - y) * (q - y);
  }
  if (options_.margin_weight > 0.0) {
    auto taught = Blob(batch.taught, {b, n});
    auto labels =
        torch::from_blob(const_cast<int64_t*>(batch.labels.data()), {b, n, 1}, torch::kInt64);
    torch::Tensor gap = torch::full_like(q_all, options_.margin_gap).scatter_(2, labels, 0.0);
    torch::Tensor top = std::get<0>((q_all + gap).max(2));
    per = per + options_.margin_weight * taught * (top - q_all.gather(2, labels).squeeze(2));
  }
  torch::Tensor loss = (per * mask).sum() / mask.sum().clamp_min(1.0);
  impl_->optimizer->zero_grad();
  loss.backward();
  if (gradients != nullptr) {
    gradients->clear();
    for (const auto& item : impl_->online->named_parameters()) {
      torch::Tensor g = item.value().grad().detach().contiguous();
      if (g.dim() == 1) g = g.unsqueeze(1);
      FeatureMatrix m(g.size(0), g.size(1));
      std::memcpy(m.data(), g.data_ptr<float>(), sizeof(float) * m.size());
      gradients->emplace(item.key(), std::move(m));
    }
  }
  return loss.item<float>();
}

float DqnLearner::Update(const Batch& batch) {
  const float loss = LossAndGradients(batch, nullptr);
  if (rank_group_ != nullptr) {
    // One collective for all parameters; a failure is left in rank_group_->status().
    std::vector<torch::Tensor> grads;
    for (const auto& p : impl_->online->parameters()) grads.push_back(p.grad().view(-1));
    torch::Tensor flat = torch::cat(grads).contiguous();
    (void)rank_group_->Average(flat.data_ptr<float>(), static_cast<size_t>(flat.numel()));
    int64_t offset = 0;
    for (auto& p : impl_->online->parameters()) {
      const int64_t n = p.grad().numel();
      p.mutable_grad().view(-1).copy_(flat.narrow(0, offset, n));
      offset += n;
    }
  }
  if (options_.grad_clip > 0) {
    torch::nn::utils::clip_grad_norm_(impl_->online->parameters(), options_.grad_clip);
  }
  impl_->optimizer->step();
  torch::NoGradGuard no_grad;
  auto src = impl_->online->parameters();
  auto dst = impl_->target->parameters();
  const double beta = options_.beta;
  for (size_t i = 0; i < src.size(); ++i) dst[i].mul_(1.0 - beta).add_(src[i], beta);
  return loss;
}

NamedTensors DqnLearner::Export() const { return model::ExportTensors(impl_->online); }

absl::Status DqnLearner::Import(const NamedTensors& tensors) {
  std::string error;
  if (!model::ImportTensors(impl_->online, tensors, &error)) {
    return absl::InvalidArgumentError(absl::StrCat("importing weights: ", error));
  }
  impl_->CopyOnlineToTarget();
  return absl::OkStatus();
}

absl::Status DqnLearner::SaveCheckpoint(const std::filesystem::path& dir) const {
  try {
    std::filesystem::create_directories(dir);
    torch::save(impl_->online, (dir / "online.pt").string());
    torch::save(impl_->target, (dir / "target.pt").string());
    torch::save(*impl_->optimizer, (dir / "optimizer.pt").string());
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrCat("checkpoint ", dir.string(), ": ", e.what()));
  }
  return absl::OkStatus();
}

absl::Status DqnLearner::LoadCheckpoint(const std::filesystem::path& dir) {
  try {
    torch::load(impl_->online, (dir / "online.pt").string());
    torch::load(impl_->target, (dir / "target.pt").string());
    torch::load(*impl_->optimizer, (dir / "optimizer.pt").string());
    for (auto& p : impl_->target->parameters()) p.set_requires_grad(false);
  } catch (const std::exception& e) {
    return absl::DataLossError(absl::StrCat("checkpoint ", dir.string(), ": ", e.what()));
  }
  return absl::OkStatus();
}

void SetTorchThreads(int threads) {
  torch::set_num_threads(threads);
  static bool inter_set = false;
  if (!inter_set) {
    torch::set_num_interop_threads(1);
    inter_set = true;
  }
}

}  // namespace uavcr::trainer
