#include "model/torch/network.h"

#include <cmath>
#include <cstring>
#include <stdexcept>

namespace uavcr::model {

namespace {

std::string RelationName(int layer, const char* part) {
  return "relation_" + std::to_string(layer) + "_" + part;
}

}  // namespace

DgnNetImpl::DgnNetImpl(const DgnConfig& config) : config_(config) {
  if (std::string problem = ValidateDgnConfig(config); !problem.empty()) {
    throw std::invalid_argument("DgnNet: " + problem);
  }
  if (config.encoder_hidden_dim > 0) {
    encoder_.push_back(
        register_module("encoder_0", torch::nn::Linear(config.obs_dim, config.encoder_hidden_dim)));
    encoder_.push_back(register_module(
        "encoder_1", torch::nn::Linear(config.encoder_hidden_dim, config.hidden_dim)));
  } else {
    encoder_.push_back(
        register_module("encoder_0", torch::nn::Linear(config.obs_dim, config.hidden_dim)));
  }
  const int hd = config.heads * config.head_dim;
  for (int k = 0; k < config.relation_layers; ++k) {
    query_.push_back(
        register_module(RelationName(k, "query"), torch::nn::Linear(config.hidden_dim, hd)));
    key_.push_back(
        register_module(RelationName(k, "key"), torch::nn::Linear(config.hidden_dim, hd)));
    value_.push_back(
        register_module(RelationName(k, "value"), torch::nn::Linear(config.hidden_dim, hd)));
    out_.push_back(
        register_module(RelationName(k, "out"), torch::nn::Linear(hd, config.hidden_dim)));
  }
  q_head_ = register_module(
      "q_head",
      torch::nn::Linear((1 + config.relation_layers) * config.hidden_dim, config.num_actions));
}

torch::Tensor DgnNetImpl::forward(torch::Tensor obs, torch::Tensor adjacency) {
  const int64_t batch = obs.size(0);
  const int64_t n = obs.size(1);
  const int64_t heads = config_.heads;
  const int64_t head_dim = config_.head_dim;
  torch::Tensor h = torch::relu(encoder_[0](obs));
  if (encoder_.size() > 1) h = torch::relu(encoder_[1](h));
  std::vector<torch::Tensor> features = {h};
  features.reserve(1 + config_.relation_layers);
  // [B, 1, N, N], broadcast over heads. Masked scores get a large negative value rather than
  // -inf, so a row with no neighbour at all (never a real agent) stays finite: uniform.
  const torch::Tensor masked_out = (adjacency == 0).unsqueeze(1);
  const double scale = 1.0 / std::sqrt(static_cast<double>(head_dim));
  auto split_heads = [&](const torch::Tensor& x) {
    return x.view({batch, n, heads, head_dim}).transpose(1, 2);  // [B, H, N, D]
  };
  for (int k = 0; k < config_.relation_layers; ++k) {
    // Paper §3.3 / Jiang et al. 2018: ReLU projections as in PKU-RL/DGN and pytorch_DGN.
    const torch::Tensor q = split_heads(torch::relu(query_[k](h)));
    const torch::Tensor key = split_heads(torch::relu(key_[k](h)));
    const torch::Tensor v = split_heads(torch::relu(value_[k](h)));
    torch::Tensor scores = torch::matmul(q * scale, key.transpose(-2, -1));  // [B, H, N, N]
    scores = scores.masked_fill(masked_out, -1e9);
    const torch::Tensor attention = torch::softmax(scores, -1);
    const torch::Tensor mixed =
        torch::matmul(attention, v).transpose(1, 2).reshape({batch, n, heads * head_dim});
    h = torch::relu(out_[k](mixed));
    features.push_back(h);
  }
  return q_head_(torch::cat(features, -1));
}

torch::Tensor ToTensor(const FeatureMatrix& m) {
  return torch::from_blob(const_cast<float*>(m.data()), {m.rows(), m.cols()}, torch::kFloat32)
      .clone();
}

FeatureMatrix ToFeatureMatrix(const torch::Tensor& t) {
  if (t.dim() != 2) {
    throw std::invalid_argument("ToFeatureMatrix: tensor has " + std::to_string(t.dim()) +
                                " dimensions, expected 2");
  }
  const torch::Tensor c = t.detach().to(torch::kCPU, torch::kFloat32).contiguous();
  FeatureMatrix m(c.size(0), c.size(1));
  if (m.size() > 0) std::memcpy(m.data(), c.data_ptr<float>(), sizeof(float) * m.size());
  return m;
}

NamedTensors ExportTensors(DgnNet& net) {
  NamedTensors tensors;
  for (const auto& item : net->named_parameters()) {
    const torch::Tensor& p = item.value();
    tensors.emplace(item.key(), ToFeatureMatrix(p.dim() == 1 ? p.unsqueeze(1) : p));
  }
  return tensors;
}

bool ImportTensors(DgnNet& net, const NamedTensors& tensors, std::string* error) {
  auto fail = [error](std::string message) {
    if (error != nullptr) *error = std::move(message);
    return false;
  };
  try {
    auto params = net->named_parameters();
    for (const auto& [name, m] : tensors) {
      if (params.find(name) == nullptr) return fail("tensor \"" + name + "\" is not a parameter");
    }
    torch::NoGradGuard no_grad;
    for (auto& item : params) {
      auto it = tensors.find(item.key());
      if (it == tensors.end()) return fail("tensor \"" + item.key() + "\" is missing");
      torch::Tensor& p = item.value();
      const int64_t rows = p.size(0);
      const int64_t cols = p.dim() == 1 ? 1 : p.size(1);
      if (it->second.rows() != rows || it->second.cols() != cols) {
        return fail("tensor \"" + item.key() + "\" is " + std::to_string(it->second.rows()) + "x" +
                    std::to_string(it->second.cols()) + ", expected " + std::to_string(rows) + "x" +
                    std::to_string(cols));
      }
      p.copy_(ToTensor(it->second).view(p.sizes()));
    }
  } catch (const c10::Error& e) {
    return fail(std::string("torch: ") + e.what_without_backtrace());
  }
  return true;
}

PaddedBatch PadBatch(const std::vector<const FeatureMatrix*>& obs,
                     const std::vector<const FeatureMatrix*>& adjacency, int n_max) {
  if (obs.size() != adjacency.size() || obs.empty()) {
    throw std::invalid_argument("PadBatch: " + std::to_string(obs.size()) + " observations and " +
                                std::to_string(adjacency.size()) + " adjacency matrices");
  }
  const int64_t batch = static_cast<int64_t>(obs.size());
  const int64_t obs_dim = obs.front()->cols();
  int64_t n = n_max;
  for (size_t b = 0; b < obs.size(); ++b) {
    const int64_t nb = obs[b]->rows();
    if (obs[b]->cols() != obs_dim || adjacency[b]->rows() != nb || adjacency[b]->cols() != nb) {
      throw std::invalid_argument("PadBatch: sample " + std::to_string(b) + " has " +
                                  std::to_string(nb) + "x" + std::to_string(obs[b]->cols()) +
                                  " observations and a " + std::to_string(adjacency[b]->rows()) +
                                  "x" + std::to_string(adjacency[b]->cols()) + " adjacency");
    }
    if (n_max > 0 && nb > n_max) {
      throw std::invalid_argument("PadBatch: sample " + std::to_string(b) + " has " +
                                  std::to_string(nb) + " agents > n_max=" + std::to_string(n_max));
    }
    if (n_max == 0) n = std::max(n, nb);
  }
  PaddedBatch out;
  out.obs = torch::zeros({batch, n, obs_dim}, torch::kFloat32);
  // Padded agents keep their self loop only.
  out.adjacency = torch::eye(n, torch::kFloat32).repeat({batch, 1, 1});
  out.agent_mask = torch::zeros({batch, n}, torch::kFloat32);
  float* o = out.obs.data_ptr<float>();
  float* a = out.adjacency.data_ptr<float>();
  float* mask = out.agent_mask.data_ptr<float>();
  for (int64_t b = 0; b < batch; ++b) {
    const FeatureMatrix& ob = *obs[b];
    const FeatureMatrix& ab = *adjacency[b];
    const int64_t nb = ob.rows();
    if (nb > 0) std::memcpy(o + b * n * obs_dim, ob.data(), sizeof(float) * nb * obs_dim);
    for (int64_t i = 0; i < nb; ++i) {
      std::memcpy(a + (b * n + i) * n, ab.data() + i * nb, sizeof(float) * nb);
      mask[b * n + i] = 1.0f;
    }
  }
  return out;
}

}  // namespace uavcr::model
