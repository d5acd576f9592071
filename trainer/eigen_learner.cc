#include "trainer/eigen_learner.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "model/weights_file.h"

namespace uavcr::trainer {
namespace {

using Mat = Eigen::MatrixXf;  // column-major: rows are agents (b * N + n)
using Vec = Eigen::VectorXf;

// One Linear layer [out, in] with its gradient, Adam moments and target copy.
struct Lin {
  std::string name;
  Mat w, gw, mw, vw, tw;
  Vec b, gb, mb, vb, tb;
};

// Activations of one forward pass, kept for the backward pass.
struct Cache {
  int batch = 0;
  int n = 0;
  const float* adjacency = nullptr;  // B x N x N row-major
  Mat x;
  std::vector<Mat> enc;  // encoder layer outputs (post-ReLU); back() is h[0]
  std::vector<Mat> h;    // h[0] encoder output, h[k + 1] relation layer k's output
  std::vector<Mat> q, k, v, mixed;
  std::vector<Mat> attention;  // per layer: (B * heads * N) x N, block (b, m) at (b*H + m)*N
  Mat hcat;
  Mat out;  // R x num_actions
};

void LinearForward(const Mat& x, const Mat& w, const Vec& b, bool relu, Mat* y) {
  y->noalias() = x * w.transpose();
  y->rowwise() += b.transpose();
  if (relu) *y = y->cwiseMax(0.0f);
}

// One collective for all layers: their gradients copied into `flat`, averaged, copied back.
void AverageOverRanks(const std::vector<Lin*>& all, RankGroup* group, std::vector<float>* flat) {
  flat->clear();
  for (const Lin* l : all) {
    flat->insert(flat->end(), l->gw.data(), l->gw.data() + l->gw.size());
    flat->insert(flat->end(), l->gb.data(), l->gb.data() + l->gb.size());
  }
  // On failure the caller finds the error in group->status() and stops the run.
  (void)group->Average(flat->data(), flat->size());
  const float* p = flat->data();
  for (Lin* l : all) {
    std::copy(p, p + l->gw.size(), l->gw.data());
    p += l->gw.size();
    std::copy(p, p + l->gb.size(), l->gb.data());
    p += l->gb.size();
  }
}

}  // namespace

struct EigenLearner::Impl {
  DgnConfig config;
  std::vector<Lin> encoder;
  std::vector<Lin> query, key, value, out;
  Lin head;
  long long step = 0;
  std::vector<float> flat;  // the gradients in one buffer, for the rank group
  Cache cache, target_cache, next_cache;
  Mat dout;

  std::vector<Lin*> All() {
    std::vector<Lin*> all;
    for (auto& l : encoder) all.push_back(&l);
    for (size_t k = 0; k < query.size(); ++k) {
      all.push_back(&query[k]);
      all.push_back(&key[k]);
      all.push_back(&value[k]);
      all.push_back(&out[k]);
    }
    all.push_back(&head);
    return all;
  }

  // use_target: the target network's weights.
  void Forward(const float* obs, const float* adjacency, int batch, int n, bool use_target,
               Cache* c) {
    const int d = config.obs_dim;
    const int rows = batch * n;
    c->batch = batch;
    c->n = n;
    c->adjacency = adjacency;
    c->x = Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        obs, rows, d);
    c->enc.resize(encoder.size());
    const Mat* in = &c->x;
    for (size_t i = 0; i < encoder.size(); ++i) {
      const Lin& l = encoder[i];
      LinearForward(*in, use_target ? l.tw : l.w, use_target ? l.tb : l.b, true, &c->enc[i]);
      in = &c->enc[i];
    }
    const int layers = config.relation_layers;
    const int heads = config.heads;
    const int hd = config.head_dim;
    const float scale = 1.0f / std::sqrt(static_cast<float>(hd));
    c->h.resize(layers + 1);
    c->h[0] = c->enc.back();
    c->q.resize(layers);
    c->k.resize(layers);
    c->v.resize(layers);
    c->mixed.resize(layers);
    c->attention.resize(layers);
    Mat s(n, n);
    for (int k = 0; k < layers; ++k) {
      const Mat& h = c->h[k];
      auto W = [&](const Lin& l) -> const Mat& { return use_target ? l.tw : l.w; };
      auto B = [&](const Lin& l) -> const Vec& { return use_target ? l.tb : l.b; };
      LinearForward(h, W(query[k]), B(query[k]), true, &c->q[k]);
      LinearForward(h, W(key[k]), B(key[k]), true, &c->k[k]);
      LinearForward(h, W(value[k]), B(value[k]), true, &c->v[k]);
      c->mixed[k].resize(rows, heads * hd);
      c->attention[k].resize(static_cast<Eigen::Index>(batch) * heads * n, n);
      for (int b = 0; b < batch; ++b) {
        const float* adj = adjacency + static_cast<size_t>(b) * n * n;
        for (int m = 0; m < heads; ++m) {
          auto qb = c->q[k].block(b * n, m * hd, n, hd);
          auto kb = c->k[k].block(b * n, m * hd, n, hd);
          auto vb = c->v[k].block(b * n, m * hd, n, hd);
          s.noalias() = (qb * kb.transpose()) * scale;
          auto a = c->attention[k].block((static_cast<Eigen::Index>(b) * heads + m) * n, 0, n, n);
          // Softmax over the neighbours j in B+i (adjacency != 0); a row with none attends
          // uniformly, as the torch forward's -1e9 fill gives.
          for (int i = 0; i < n; ++i) {
            float mx = -std::numeric_limits<float>::infinity();
            for (int j = 0; j < n; ++j) {
              if (adj[i * n + j] != 0.0f) mx = std::max(mx, s(i, j));
            }
            if (mx == -std::numeric_limits<float>::infinity()) {
              for (int j = 0; j < n; ++j) a(i, j) = 1.0f / n;
              continue;
            }
            float sum = 0.0f;
            for (int j = 0; j < n; ++j) {
              const float e = adj[i * n + j] != 0.0f ? std::exp(s(i, j) - mx) : 0.0f;
              a(i, j) = e;
              sum += e;
            }
            for (int j = 0; j < n; ++j) a(i, j) /= sum;
          }
          c->mixed[k].block(b * n, m * hd, n, hd).noalias() = a * vb;
        }
      }
      LinearForward(c->mixed[k], W(out[k]), B(out[k]), true, &c->h[k + 1]);
    }
    const int dim = config.hidden_dim;
    c->hcat.resize(rows, (layers + 1) * dim);
    for (int k = 0; k <= layers; ++k) c->hcat.middleCols(k * dim, dim) = c->h[k];
    LinearForward(c->hcat, use_target ? head.tw : head.w, use_target ? head.tb : head.b, false,
                  &c->out);
  }

  static void LinearBackward(const Mat& dy, const Mat& x, Lin* l, Mat* dx) {
    l->gw.noalias() += dy.transpose() * x;
    l->gb += dy.colwise().sum().transpose();
    if (dx != nullptr) dx->noalias() = dy * l->w;
  }

  // Accumulates parameter gradients of d(loss)/d(out) = dout into the Lin::g* fields.
  void Backward(const Cache& c, const Mat& dout) {
    const int layers = config.relation_layers;
    const int heads = config.heads;
    const int hd = config.head_dim;
    const int dim = config.hidden_dim;
    const int n = c.n;
    const float scale = 1.0f / std::sqrt(static_cast<float>(hd));
    Mat dhcat;
    LinearBackward(dout, c.hcat, &head, &dhcat);
    std::vector<Mat> dh(layers + 1);
    for (int k = 0; k <= layers; ++k) dh[k] = dhcat.middleCols(k * dim, dim);
    Mat dpre, dmixed, dq, dk, dv, dx, da(n, n), ds(n, n);
    for (int k = layers - 1; k >= 0; --k) {
      // out_k = ReLU(mixed W_o^T + b_o)
      dpre = (c.h[k + 1].array() > 0.0f).select(dh[k + 1], 0.0f);
      LinearBackward(dpre, c.mixed[k], &out[k], &dmixed);
      dq.setZero(c.q[k].rows(), c.q[k].cols());
      dk.setZero(c.k[k].rows(), c.k[k].cols());
      dv.setZero(c.v[k].rows(), c.v[k].cols());
      for (int b = 0; b < c.batch; ++b) {
        for (int m = 0; m < heads; ++m) {
          auto a = c.attention[k].block((static_cast<Eigen::Index>(b) * heads + m) * n, 0, n, n);
          auto qb = c.q[k].block(b * n, m * hd, n, hd);
          auto kb = c.k[k].block(b * n, m * hd, n, hd);
          auto vb = c.v[k].block(b * n, m * hd, n, hd);
          auto dm = dmixed.block(b * n, m * hd, n, hd);
          da.noalias() = dm * vb.transpose();
          dv.block(b * n, m * hd, n, hd).noalias() += a.transpose() * dm;
          // Softmax backward: dS = A .* (dA - rowsum(dA .* A)); masked entries have A = 0.
          const Vec rowdot = (da.array() * a.array()).rowwise().sum();
          ds = a.array() * (da.colwise() - rowdot).array();
          ds *= scale;
          dq.block(b * n, m * hd, n, hd).noalias() += ds * kb;
          dk.block(b * n, m * hd, n, hd).noalias() += ds.transpose() * qb;
        }
      }
      Mat dhk = dh[k];
      dpre = (c.q[k].array() > 0.0f).select(dq, 0.0f);
      LinearBackward(dpre, c.h[k], &query[k], &dx);
      dhk += dx;
      dpre = (c.k[k].array() > 0.0f).select(dk, 0.0f);
      LinearBackward(dpre, c.h[k], &key[k], &dx);
      dhk += dx;
      dpre = (c.v[k].array() > 0.0f).select(dv, 0.0f);
      LinearBackward(dpre, c.h[k], &value[k], &dx);
      dhk += dx;
      dh[k] = std::move(dhk);
    }
    Mat dcur = dh[0];
    for (int i = static_cast<int>(encoder.size()) - 1; i >= 0; --i) {
      dpre = (c.enc[i].array() > 0.0f).select(dcur, 0.0f);
      const Mat& input = i == 0 ? c.x : c.enc[i - 1];
      LinearBackward(dpre, input, &encoder[i], i == 0 ? nullptr : &dx);
      if (i > 0) dcur = dx;
    }
  }
};

EigenLearner::EigenLearner(LearnerOptions options) : options_(std::move(options)) {}
EigenLearner::~EigenLearner() = default;

absl::StatusOr<std::unique_ptr<EigenLearner>> EigenLearner::Create(const LearnerOptions& options) {
  if (std::string err = ValidateDgnConfig(options.config); !err.empty()) {
    return absl::InvalidArgumentError(absl::StrCat("DGN config: ", err));
  }
  std::unique_ptr<EigenLearner> learner(new EigenLearner(options));
  learner->impl_ = std::make_unique<Impl>();
  Impl& im = *learner->impl_;
  im.config = options.config;
  const int layers = options.config.relation_layers;
  im.encoder.resize(options.config.encoder_hidden_dim > 0 ? 2 : 1);
  for (size_t i = 0; i < im.encoder.size(); ++i) im.encoder[i].name = absl::StrCat("encoder_", i);
  im.query.resize(layers);
  im.key.resize(layers);
  im.value.resize(layers);
  im.out.resize(layers);
  for (int k = 0; k < layers; ++k) {
    im.query[k].name = absl::StrCat("relation_", k, "_query");
    im.key[k].name = absl::StrCat("relation_", k, "_key");
    im.value[k].name = absl::StrCat("relation_", k, "_value");
    im.out[k].name = absl::StrCat("relation_", k, "_out");
  }
  im.head.name = "q_head";
  if (auto st = learner->Import(RandomDgnTensors(options.config, options.seed)); !st.ok()) {
    return st;
  }
  return learner;
}

float EigenLearner::LossAndGradients(const Batch& batch, NamedTensors* gradients) {
  Impl& im = *impl_;
  const int b = batch.size;
  const int n = batch.max_agents;
  const int rows = b * n;
  const int na = im.config.num_actions;
  // Targets: the adjacency of step t for O' as for O (SPEC §8).
  im.Forward(batch.next_obs.data(), batch.adjacency.data(), b, n, true, &im.target_cache);
  const Mat& qt = im.target_cache.out;
  if (options_.double_dqn) {
    im.Forward(batch.next_obs.data(), batch.adjacency.data(), b, n, false, &im.next_cache);
  }
  Vec y(rows);
  const float bootstrap_discount =
      static_cast<float>(std::pow(options_.gamma, std::max(1, options_.n_step)));
  for (int r = 0; r < rows; ++r) {
    int best = 0;
    const Mat& pick = options_.double_dqn ? im.next_cache.out : qt;
    for (int a = 1; a < na; ++a) {
      if (pick(r, a) > pick(r, best)) best = a;
    }
    float boot = batch.not_done[r / n];
    if (!options_.bootstrap_unadvised) boot *= batch.next_mask[r];
    y[r] = batch.rewards[r] + bootstrap_discount * boot * qt(r, best);
  }
  im.Forward(batch.obs.data(), batch.adjacency.data(), b, n, false, &im.cache);
  float count = 0.0f;
  for (int r = 0; r < rows; ++r) count += batch.mask[r];
  count = std::max(count, 1.0f);
  im.dout.setZero(rows, na);
  double loss = 0.0;
  for (int r = 0; r < rows; ++r) {
    if (batch.mask[r] == 0.0f) continue;
    const int a = static_cast<int>(batch.actions[r]);
    const float e = im.cache.out(r, a) - y[r];
    if (options_.huber) {
      const float ae = std::abs(e);
      loss += ae < 1.0f ? 0.5 * e * e : ae - 0.5;
      im.dout(r, a) = batch.mask[r] * std::clamp(e, -1.0f, 1.0f) / count;
    } else {
      loss += static_cast<double>(e) * e;
      im.dout(r, a) = batch.mask[r] * 2.0f * e / count;
    }
    if (options_.margin_weight > 0.0 && batch.taught[r] != 0.0f) {
      // Toward the teacher's action: the flown one, or its label when the network flew.
      const int label = static_cast<int>(batch.labels[r]);
      // The first maximum, where torch's max(dim) passes its gradient.
      const auto gap = static_cast<float>(options_.margin_gap);
      int top = 0;
      float top_q = im.cache.out(r, 0) + (label == 0 ? 0.0f : gap);
      for (int c = 1; c < na; ++c) {
        const float v = im.cache.out(r, c) + (label == c ? 0.0f : gap);
        if (v > top_q) {
          top = c;
          top_q = v;
        }
      }
      const auto w = static_cast<float>(options_.margin_weight);
      loss += static_cast<double>(w) * (top_q - im.cache.out(r, label));
      im.dout(r, top) += w / count;
      im.dout(r, label) -= w / count;
    }
  }
  for (Lin* l : im.All()) {
    l->gw.setZero(l->w.rows(), l->w.cols());
    l->gb.setZero(l->b.size());
  }
  im.Backward(im.cache, im.dout);
  if (gradients != nullptr) {
    gradients->clear();
    for (Lin* l : im.All()) {
      gradients->emplace(l->name + ".weight", l->gw);
      gradients->emplace(l->name + ".bias", FeatureMatrix(l->gb));
    }
  }
  return static_cast<float>(loss / count);
}

FeatureMatrix EigenLearner::Forward(const Batch& batch) {
  impl_->Forward(batch.obs.data(), batch.adjacency.data(), batch.size, batch.max_agents, false,
                 &impl_->cache);
  return impl_->cache.out;
}

float EigenLearner::Update(const Batch& batch) {
  const float loss = LossAndGradients(batch, nullptr);
  Impl& im = *impl_;
  std::vector<Lin*> all = im.All();
  if (rank_group_ != nullptr) AverageOverRanks(all, rank_group_, &im.flat);
  float scale = 1.0f;
  if (options_.grad_clip > 0) {
    double sq = 0.0;
    for (Lin* l : all) sq += l->gw.squaredNorm() + l->gb.squaredNorm();
    const double norm = std::sqrt(sq);
    if (norm > options_.grad_clip) scale = static_cast<float>(options_.grad_clip / (norm + 1e-6));
  }
  // Adam with torch's defaults (betas 0.9, 0.999, eps 1e-8) and update rule.
  ++im.step;
  const float b1 = 0.9f, b2 = 0.999f, eps = 1e-8f;
  const float bc1 = 1.0f - std::pow(b1, static_cast<float>(im.step));
  const float bc2 = 1.0f - std::pow(b2, static_cast<float>(im.step));
  const float step = static_cast<float>(options_.lr) / bc1;
  const float sbc2 = std::sqrt(bc2);
  const float beta = static_cast<float>(options_.beta);
  auto adam = [&](auto& p, auto& g, auto& m, auto& v, auto& t) {
    g *= scale;
    m = b1 * m + (1.0f - b1) * g;
    v = b2 * v + (1.0f - b2) * g.cwiseProduct(g);
    p.array() -= step * m.array() / (v.array().sqrt() / sbc2 + eps);
    t = beta * p + (1.0f - beta) * t;
  };
  for (Lin* l : all) {
    adam(l->w, l->gw, l->mw, l->vw, l->tw);
    adam(l->b, l->gb, l->mb, l->vb, l->tb);
  }
  return loss;
}

NamedTensors EigenLearner::Export() const {
  NamedTensors t;
  for (Lin* l : impl_->All()) {
    t.emplace(l->name + ".weight", l->w);
    t.emplace(l->name + ".bias", FeatureMatrix(l->b));
  }
  return t;
}

absl::Status EigenLearner::Import(const NamedTensors& tensors) {
  std::string error;
  if (DgnEigen::Create(impl_->config, tensors, &error) == nullptr) {
    return absl::InvalidArgumentError(absl::StrCat("importing weights: ", error));
  }
  for (Lin* l : impl_->All()) {
    l->w = tensors.at(l->name + ".weight");
    l->b = tensors.at(l->name + ".bias");
    l->tw = l->w;
    l->tb = l->b;
    l->mw.setZero(l->w.rows(), l->w.cols());
    l->vw.setZero(l->w.rows(), l->w.cols());
    l->mb.setZero(l->b.size());
    l->vb.setZero(l->b.size());
  }
  impl_->step = 0;
  return absl::OkStatus();
}

absl::Status EigenLearner::SaveCheckpoint(const std::filesystem::path& dir) const {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return absl::InternalError(absl::StrCat("checkpoint ", dir.string(), ": ", ec.message()));
  NamedTensors all;
  for (Lin* l : impl_->All()) {
    all.emplace("online/" + l->name + ".weight", l->w);
    all.emplace("online/" + l->name + ".bias", FeatureMatrix(l->b));
    all.emplace("target/" + l->name + ".weight", l->tw);
    all.emplace("target/" + l->name + ".bias", FeatureMatrix(l->tb));
    all.emplace("adam_m/" + l->name + ".weight", l->mw);
    all.emplace("adam_m/" + l->name + ".bias", FeatureMatrix(l->mb));
    all.emplace("adam_v/" + l->name + ".weight", l->vw);
    all.emplace("adam_v/" + l->name + ".bias", FeatureMatrix(l->vb));
  }
  FeatureMatrix step(1, 1);
  // Exact in float up to 2^24 steps; the checkpoint stores it twice split for more.
  step(0, 0) = static_cast<float>(impl_->step % (1 << 20));
  all.emplace("adam_step_lo", step);
  step(0, 0) = static_cast<float>(impl_->step >> 20);
  all.emplace("adam_step_hi", step);
  return model::WriteWeightsFile(dir / "learner.bin", all);
}

absl::Status EigenLearner::LoadCheckpoint(const std::filesystem::path& dir) {
  auto all = model::ReadWeightsFile(dir / "learner.bin");
  if (!all.ok()) return all.status();
  auto get = [&](const std::string& name, auto* out) -> absl::Status {
    auto it = all->find(name);
    if (it == all->end()) {
      return absl::DataLossError(
          absl::StrCat((dir / "learner.bin").string(), ": tensor \"", name, "\" is missing"));
    }
    *out = it->second;
    return absl::OkStatus();
  };
  for (Lin* l : impl_->All()) {
    for (auto [prefix, w, b] :
         {std::tuple{"online/", &l->w, &l->b}, std::tuple{"target/", &l->tw, &l->tb},
          std::tuple{"adam_m/", &l->mw, &l->mb}, std::tuple{"adam_v/", &l->vw, &l->vb}}) {
      if (auto st = get(absl::StrCat(prefix, l->name, ".weight"), w); !st.ok()) return st;
      if (auto st = get(absl::StrCat(prefix, l->name, ".bias"), b); !st.ok()) return st;
    }
    if (l->w.rows() != l->tw.rows() || l->w.cols() != l->tw.cols()) {
      return absl::DataLossError(absl::StrCat(dir.string(), ": shapes of ", l->name, " differ"));
    }
  }
  Mat lo, hi;
  if (auto st = get("adam_step_lo", &lo); !st.ok()) return st;
  if (auto st = get("adam_step_hi", &hi); !st.ok()) return st;
  impl_->step = (static_cast<long long>(hi(0, 0)) << 20) + static_cast<long long>(lo(0, 0));
  std::string error;
  if (DgnEigen::Create(impl_->config, Export(), &error) == nullptr) {
    return absl::DataLossError(
        absl::StrCat((dir / "learner.bin").string(), " does not fit the network: ", error));
  }
  return absl::OkStatus();
}

}  // namespace uavcr::trainer
