#include "core/dgn_eigen.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <utility>

#include "core/random.h"

namespace uavcr {

namespace {

// Packed weights are padded to whole 16-float blocks (the kernel's output tile).
constexpr int kTile = 16;

int PadToTile(int n) { return (n + kTile - 1) / kTile * kTile; }

std::string LinearName(const std::string& module, const char* part) { return module + "." + part; }

std::vector<std::string> EncoderModules(const DgnConfig& config) {
  if (config.encoder_hidden_dim > 0) return {"encoder_0", "encoder_1"};
  return {"encoder_0"};
}

std::string RelationModule(int layer, const char* part) {
  return "relation_" + std::to_string(layer) + "_" + part;
}

// SplitMix64 (core/random.h): random weights are the same on every platform.
float UniformSymmetric(uint64_t* state, float bound) {
  return (2.0f * UnitFloat(SplitMix64(state)) - 1.0f) * bound;
}

// ---------------------------------------------------------------------------------------
// Kernels. Compiled twice (x86-64-v3 = AVX2 + FMA, and the baseline) and picked at load
// time, so the binary runs anywhere and uses FMA where it exists. The code uses GCC/Clang
// vector extensions instead of Eigen products: at N = 4 agents a generic GEMM spends more
// time packing a 384 x 128 weight matrix than multiplying.
// Not under sanitizers: the clones' ifunc resolver runs during relocation, before a
// sanitizer runtime is up (clang 14 instruments it and TSan crashes there). Clang 14 defines
// no __SANITIZE_*__ macros, hence __has_feature.
#if defined(__has_feature)
#define UAVCR_DGN_HAS_FEATURE(x) __has_feature(x)
#else
#define UAVCR_DGN_HAS_FEATURE(x) 0
#endif
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__SANITIZE_ADDRESS__) && \
    !defined(__SANITIZE_THREAD__) && !UAVCR_DGN_HAS_FEATURE(address_sanitizer) && \
    !UAVCR_DGN_HAS_FEATURE(thread_sanitizer)
#define UAVCR_DGN_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define UAVCR_DGN_CLONES
#endif
// ISO C++ mode turns off multiply-add contraction; allow it here (GCC only).
#if defined(__GNUC__) && !defined(__clang__)
#define UAVCR_DGN_CONTRACT __attribute__((optimize("fp-contract=fast")))
#else
#define UAVCR_DGN_CONTRACT
#endif

typedef float V8 __attribute__((vector_size(32)));

// y[r, 0:out) = act(x[r, 0:in) W^T + b) for r < rows. wt is W transposed, in x out_pad,
// zero-padded; bias is out_pad long. Rows are taken four at a time against 16 outputs so
// that the accumulators stay in registers and each weight is loaded once per four agents.
UAVCR_DGN_CLONES UAVCR_DGN_CONTRACT void LinearKernel(const float* x, int ldx, int rows, int in,
                                                      const float* wt, int out_pad,
                                                      const float* bias, int out, float* y, int ldy,
                                                      bool relu) {
  for (int r0 = 0; r0 < rows; r0 += 4) {
    const int valid_rows = std::min(4, rows - r0);
    const float* xr[4];
    for (int r = 0; r < 4; ++r)
      xr[r] = x + static_cast<ptrdiff_t>(r0 + std::min(r, valid_rows - 1)) * ldx;
    for (int o0 = 0; o0 < out_pad; o0 += kTile) {
      V8 b0, b1;
      std::memcpy(&b0, bias + o0, sizeof(V8));
      std::memcpy(&b1, bias + o0 + 8, sizeof(V8));
      V8 a00 = b0, a01 = b1, a10 = b0, a11 = b1, a20 = b0, a21 = b1, a30 = b0, a31 = b1;
      const float* w = wt + o0;
      for (int i = 0; i < in; ++i, w += out_pad) {
        V8 w0, w1;
        std::memcpy(&w0, w, sizeof(V8));
        std::memcpy(&w1, w + 8, sizeof(V8));
        const float x0 = xr[0][i], x1 = xr[1][i], x2 = xr[2][i], x3 = xr[3][i];
        a00 += x0 * w0;
        a01 += x0 * w1;
        a10 += x1 * w0;
        a11 += x1 * w1;
        a20 += x2 * w0;
        a21 += x2 * w1;
        a30 += x3 * w0;
        a31 += x3 * w1;
      }
      V8 acc[4][2] = {{a00, a01}, {a10, a11}, {a20, a21}, {a30, a31}};
      if (relu) {
        const V8 zero = {};
        for (auto& row : acc) {
          for (V8& v : row) v = v > zero ? v : zero;
        }
      }
      const int lanes = std::min(kTile, out - o0);
      for (int r = 0; r < valid_rows; ++r) {
        float* dst = y + static_cast<ptrdiff_t>(r0 + r) * ldy + o0;
        if (lanes == kTile) {
          std::memcpy(dst, &acc[r][0], sizeof(V8));
          std::memcpy(dst + 8, &acc[r][1], sizeof(V8));
        } else {
          for (int l = 0; l < lanes; ++l) dst[l] = acc[r][l / 8][l % 8];
        }
      }
    }
  }
}

typedef int32_t V8i __attribute__((vector_size(32)));

// s[j] = keep[j] * exp(min(s[j] - max_score, 0)) for j < n_pad (a multiple of 8), 8 at a
// time. Cephes' expf (within 2 ulp down to -87, clamped below): at N = 64 scalar std::exp
// calls were a third of the forward pass. Every element goes through the same vector code,
// so a value does not depend on its position in the row; keep = 0 gives exactly 0.
__attribute__((always_inline)) inline void MaskedExpRow(float* s, const float* keep,
                                                        float max_score, int n_pad) {
  for (int j = 0; j < n_pad; j += 8) {
    V8 x, k;
    std::memcpy(&x, s + j, sizeof(V8));
    std::memcpy(&k, keep + j, sizeof(V8));
    x -= max_score;
    const V8 lo = x - x - 87.0f;  // splat without a constructor
    const V8 zero = x - x;
    x = x < lo ? lo : x;
    x = x > zero ? zero : x;
    // Round x / ln 2 to the nearest integer with the 1.5 * 2^23 trick (no floor).
    const V8 t = x * 1.44269504088896341f;
    const V8 n = (t + 12582912.0f) - 12582912.0f;
    // Cody-Waite: r = x - n ln 2 in two parts.
    const V8 r = (x - n * 0.693359375f) + n * 2.12194440e-4f;
    V8 p = r * 1.9875691500e-4f + 1.3981999507e-3f;
    p = p * r + 8.3334519073e-3f;
    p = p * r + 4.1665795894e-2f;
    p = p * r + 1.6666665459e-1f;
    p = p * r + 5.0000001201e-1f;
    const V8 y = p * r * r + r + 1.0f;
    const V8i bits = (__builtin_convertvector(n, V8i) + 127) << 23;
    V8 scale;
    std::memcpy(&scale, &bits, sizeof(V8));
    const V8 e = y * scale * k;
    std::memcpy(s + j, &e, sizeof(V8));
  }
}

// Masked multi-head dot-product attention (SPEC §8). qkv: n x 3hd rows [q | k | v] (ld
// ldq); kt: scratch hd x n; scores, keep: scratch of n rounded up to 8 each; out: n x hd. Masked
// scores are left out of the softmax, which equals the torch forward's large negative fill (their
// exp is exactly 0).
UAVCR_DGN_CLONES UAVCR_DGN_CONTRACT void AttentionKernel(
    const float* __restrict qkv, int ldq, int n, const float* __restrict adjacency, int heads,
    int head_dim, float* __restrict kt, float* __restrict scores, float* __restrict keep,
    float* __restrict out) {
  const int hd = heads * head_dim;
  const int n_pad = (n + 7) / 8 * 8;
  const float scale = 1.0f / std::sqrt(static_cast<float>(head_dim));
  for (int j = 0; j < n; ++j) {
    const float* k = qkv + static_cast<ptrdiff_t>(j) * ldq + hd;
    for (int c = 0; c < hd; ++c) kt[static_cast<ptrdiff_t>(c) * n + j] = k[c];
  }
  for (int i = 0; i < n; ++i) {
    const float* adj = adjacency + static_cast<ptrdiff_t>(i) * n;
    bool any = false;
    for (int j = 0; j < n; ++j) any |= adj[j] != 0.0f;
    // keep[j] = 1 where j is in B+i (everyone for a row without neighbours).
    for (int j = 0; j < n; ++j) keep[j] = (adj[j] != 0.0f || !any) ? 1.0f : 0.0f;
    for (int j = n; j < n_pad; ++j) keep[j] = 0.0f;
    const float* q = qkv + static_cast<ptrdiff_t>(i) * ldq;
    float* o = out + static_cast<ptrdiff_t>(i) * hd;
    for (int m = 0; m < heads; ++m) {
      for (int j = 0; j < n_pad; ++j) scores[j] = 0.0f;
      for (int d = 0; d < head_dim; ++d) {
        const float qd = q[m * head_dim + d] * scale;
        const float* kr = kt + static_cast<ptrdiff_t>(m * head_dim + d) * n;
        for (int j = 0; j < n; ++j) scores[j] += qd * kr[j];
      }
      float max_score = -std::numeric_limits<float>::infinity();
      for (int j = 0; j < n; ++j) {
        if (keep[j] != 0.0f) max_score = std::max(max_score, scores[j]);
      }
      MaskedExpRow(scores, keep, max_score, n_pad);
      float sum = 0.0f;
      for (int j = 0; j < n; ++j) sum += scores[j];
      const float inv = 1.0f / sum;
      float* om = o + m * head_dim;
      const float* vm = qkv + 2 * hd + m * head_dim;
      int d0 = 0;
      // Blocks of 16 with the sums in registers (the default head_dim is 16).
      for (; d0 + 16 <= head_dim; d0 += 16) {
        V8 acc0 = {}, acc1 = {};
        for (int j = 0; j < n; ++j) {
          const float a = scores[j] * inv;
          V8 v0, v1;
          std::memcpy(&v0, vm + static_cast<ptrdiff_t>(j) * ldq + d0, sizeof(V8));
          std::memcpy(&v1, vm + static_cast<ptrdiff_t>(j) * ldq + d0 + 8, sizeof(V8));
          acc0 += a * v0;
          acc1 += a * v1;
        }
        std::memcpy(om + d0, &acc0, sizeof(V8));
        std::memcpy(om + d0 + 8, &acc1, sizeof(V8));
      }
      for (int d = d0; d < head_dim; ++d) om[d] = 0.0f;
      if (d0 < head_dim) {
        for (int j = 0; j < n; ++j) {
          const float a = scores[j] * inv;
          const float* v = vm + static_cast<ptrdiff_t>(j) * ldq;
          for (int d = d0; d < head_dim; ++d) om[d] += a * v[d];
        }
      }
    }
  }
}

// Per-thread scratch space: Forward is const and shared between threads; this keeps the
// steady state free of allocations.
std::vector<float>& ThreadScratch() {
  thread_local std::vector<float> scratch;
  return scratch;
}

}  // namespace

struct DgnEigen::Linear {
  int in = 0;
  int out = 0;
  int out_pad = 0;
  std::vector<float> wt;    // in x out_pad
  std::vector<float> bias;  // out_pad

  // Packs several Linear layers with the same input side by side (their outputs
  // concatenated in order).
  static Linear Pack(
      const std::vector<std::pair<const FeatureMatrix*, const FeatureMatrix*>>& weight_bias) {
    Linear l;
    l.in = static_cast<int>(weight_bias.front().first->cols());
    for (const auto& [w, b] : weight_bias) l.out += static_cast<int>(w->rows());
    l.out_pad = PadToTile(l.out);
    l.wt.assign(static_cast<size_t>(l.in) * l.out_pad, 0.0f);
    l.bias.assign(l.out_pad, 0.0f);
    int offset = 0;
    for (const auto& [w, b] : weight_bias) {
      for (int o = 0; o < w->rows(); ++o) {
        for (int i = 0; i < l.in; ++i) {
          l.wt[static_cast<size_t>(i) * l.out_pad + offset + o] = (*w)(o, i);
        }
        l.bias[offset + o] = (*b)(o, 0);
      }
      offset += static_cast<int>(w->rows());
    }
    return l;
  }

  void Apply(const float* x, int ldx, int rows, float* y, int ldy, bool relu) const {
    LinearKernel(x, ldx, rows, in, wt.data(), out_pad, bias.data(), out, y, ldy, relu);
  }
};

struct DgnEigen::Layers {
  std::vector<Linear> encoder;
  std::vector<Linear> qkv;  // per relation layer: [query | key | value]
  std::vector<Linear> out;  // per relation layer
  Linear head;
};

std::vector<std::pair<std::string, std::pair<int, int>>> DgnTensorShapes(const DgnConfig& config) {
  std::vector<std::pair<std::string, std::pair<int, int>>> shapes;
  auto add = [&shapes](const std::string& module, int out, int in) {
    shapes.push_back({LinearName(module, "weight"), {out, in}});
    shapes.push_back({LinearName(module, "bias"), {out, 1}});
  };
  if (config.encoder_hidden_dim > 0) {
    add("encoder_0", config.encoder_hidden_dim, config.obs_dim);
    add("encoder_1", config.hidden_dim, config.encoder_hidden_dim);
  } else {
    add("encoder_0", config.hidden_dim, config.obs_dim);
  }
  const int hd = config.heads * config.head_dim;
  for (int k = 0; k < config.relation_layers; ++k) {
    add(RelationModule(k, "query"), hd, config.hidden_dim);
    add(RelationModule(k, "key"), hd, config.hidden_dim);
    add(RelationModule(k, "value"), hd, config.hidden_dim);
    add(RelationModule(k, "out"), config.hidden_dim, hd);
  }
  add("q_head", config.num_actions, (1 + config.relation_layers) * config.hidden_dim);
  return shapes;
}

std::string ValidateDgnConfig(const DgnConfig& config) {
  // Bounds keep every tensor far below 2^31 elements and a model file small.
  constexpr int kMaxWidth = 4096;
  const std::pair<const char*, int> positive[] = {{"obs_dim", config.obs_dim},
                                                  {"hidden_dim", config.hidden_dim},
                                                  {"heads", config.heads},
                                                  {"head_dim", config.head_dim},
                                                  {"num_actions", config.num_actions}};
  for (const auto& [name, value] : positive) {
    if (value <= 0) return std::string(name) + "=" + std::to_string(value) + " must be positive";
    if (value > kMaxWidth) {
      return std::string(name) + "=" + std::to_string(value) + " exceeds " +
             std::to_string(kMaxWidth);
    }
  }
  if (config.encoder_hidden_dim < 0 || config.encoder_hidden_dim > kMaxWidth) {
    return "encoder_hidden_dim=" + std::to_string(config.encoder_hidden_dim) + " must be in [0, " +
           std::to_string(kMaxWidth) + "]";
  }
  if (config.relation_layers < 0 || config.relation_layers > 16) {
    return "relation_layers=" + std::to_string(config.relation_layers) + " must be in [0, 16]";
  }
  if (config.heads * config.head_dim > kMaxWidth) {
    return "heads*head_dim=" + std::to_string(config.heads * config.head_dim) + " exceeds " +
           std::to_string(kMaxWidth);
  }
  return "";
}

NamedTensors RandomDgnTensors(const DgnConfig& config, uint64_t seed) {
  NamedTensors tensors;
  uint64_t state = seed;
  const auto shapes = DgnTensorShapes(config);
  // Weight and bias of one Linear share the weight's fan-in (torch's default init).
  int fan_in = 1;
  for (const auto& [name, shape] : shapes) {
    FeatureMatrix m(shape.first, shape.second);
    if (shape.second != 1 || name.ends_with(".weight")) fan_in = shape.second;
    const float bound = 1.0f / std::sqrt(static_cast<float>(fan_in));
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = UniformSymmetric(&state, bound);
    tensors.emplace(name, std::move(m));
  }
  return tensors;
}

FeatureMatrix AdjacencyWithSelfLoops(const ConflictGraph& graph, const std::vector<int>& nodes) {
  const int n = static_cast<int>(nodes.size());
  FeatureMatrix adjacency = FeatureMatrix::Identity(n, n);
  std::vector<int> row(graph.num_nodes(), -1);
  for (int r = 0; r < n; ++r) row[nodes[r]] = r;
  for (const Conflict& edge : graph.edges()) {
    const int ra = row[edge.a];
    const int rb = row[edge.b];
    if (ra >= 0 && rb >= 0) {
      adjacency(ra, rb) = 1.0f;
      adjacency(rb, ra) = 1.0f;
    }
  }
  return adjacency;
}

int ArgmaxAction(const float* q, int n) {
  int best = 0;
  for (int a = 1; a < n; ++a) {
    if (q[a] > q[best]) best = a;
  }
  return best;
}

std::unique_ptr<DgnEigen> DgnEigen::Create(const DgnConfig& config, NamedTensors tensors,
                                           std::string* error) {
  auto fail = [error](std::string message) {
    if (error != nullptr) *error = std::move(message);
    return nullptr;
  };
  if (std::string problem = ValidateDgnConfig(config); !problem.empty()) return fail(problem);
  const auto shapes = DgnTensorShapes(config);
  for (const auto& [name, shape] : shapes) {
    auto it = tensors.find(name);
    if (it == tensors.end()) return fail("tensor \"" + name + "\" is missing");
    if (it->second.rows() != shape.first || it->second.cols() != shape.second) {
      return fail("tensor \"" + name + "\" is " + std::to_string(it->second.rows()) + "x" +
                  std::to_string(it->second.cols()) + ", expected " + std::to_string(shape.first) +
                  "x" + std::to_string(shape.second));
    }
    for (Eigen::Index i = 0; i < it->second.size(); ++i) {
      if (!std::isfinite(it->second.data()[i])) {
        return fail("tensor \"" + name + "\" has a non-finite value at index " + std::to_string(i));
      }
    }
  }
  if (tensors.size() != shapes.size()) {
    for (const auto& [name, m] : tensors) {
      if (std::none_of(shapes.begin(), shapes.end(),
                       [&n = name](const auto& s) { return s.first == n; })) {
        return fail("tensor \"" + name + "\" is not part of the architecture");
      }
    }
  }

  auto layers = std::make_shared<Layers>();
  auto wb = [&tensors](const std::string& module) {
    return std::make_pair(&tensors.at(LinearName(module, "weight")),
                          &tensors.at(LinearName(module, "bias")));
  };
  for (const std::string& module : EncoderModules(config)) {
    layers->encoder.push_back(Linear::Pack({wb(module)}));
  }
  for (int k = 0; k < config.relation_layers; ++k) {
    layers->qkv.push_back(
        Linear::Pack({wb(RelationModule(k, "query")), wb(RelationModule(k, "key")),
                      wb(RelationModule(k, "value"))}));
    layers->out.push_back(Linear::Pack({wb(RelationModule(k, "out"))}));
  }
  layers->head = Linear::Pack({wb("q_head")});

  std::unique_ptr<DgnEigen> net(new DgnEigen());
  net->config_ = config;
  net->tensors_ = std::move(tensors);
  net->layers_ = std::move(layers);
  return net;
}

FeatureMatrix DgnEigen::Forward(const FeatureMatrix& obs, const FeatureMatrix& adjacency) const {
  FeatureMatrix q;
  ForwardInto(obs, adjacency, &q);
  return q;
}

void DgnEigen::ForwardInto(const FeatureMatrix& obs, const FeatureMatrix& adjacency,
                           FeatureMatrix* q) const {
  const int n = static_cast<int>(obs.rows());
  eigen_assert(obs.cols() == config_.obs_dim);
  eigen_assert(adjacency.rows() == n && adjacency.cols() == n);
  q->resize(n, config_.num_actions);
  if (n == 0) return;

  const int hidden = config_.hidden_dim;
  const int hd = config_.heads * config_.head_dim;
  const int concat = (1 + config_.relation_layers) * hidden;
  const int enc_hidden = config_.encoder_hidden_dim;
  const size_t nn = static_cast<size_t>(n);
  // Scratch layout: [encoder hidden | concat(h0..hL) | qkv | k^T | attention | scores | keep].
  const size_t enc_size = nn * enc_hidden;
  const size_t concat_size = nn * concat;
  const size_t qkv_size = nn * 3 * hd;
  const size_t kt_size = nn * hd;
  const size_t att_size = nn * hd;
  const size_t row_pad = (nn + 7) / 8 * 8;
  const size_t total = enc_size + concat_size + qkv_size + kt_size + att_size + 2 * row_pad;
  std::vector<float>& scratch = ThreadScratch();
  if (scratch.size() < total) scratch.resize(total);
  float* enc = scratch.data();
  float* cat = enc + enc_size;
  float* qkv = cat + concat_size;
  float* kt = qkv + qkv_size;
  float* att = kt + kt_size;
  float* scores = att + att_size;
  float* keep = scores + row_pad;

  const Layers& layers = *layers_;
  if (enc_hidden > 0) {
    layers.encoder[0].Apply(obs.data(), config_.obs_dim, n, enc, enc_hidden, /*relu=*/true);
    layers.encoder[1].Apply(enc, enc_hidden, n, cat, concat, /*relu=*/true);
  } else {
    layers.encoder[0].Apply(obs.data(), config_.obs_dim, n, cat, concat, /*relu=*/true);
  }
  for (int k = 0; k < config_.relation_layers; ++k) {
    const float* h = cat + static_cast<ptrdiff_t>(k) * hidden;
    layers.qkv[k].Apply(h, concat, n, qkv, 3 * hd, /*relu=*/true);
    AttentionKernel(qkv, 3 * hd, n, adjacency.data(), config_.heads, config_.head_dim, kt, scores,
                    keep, att);
    layers.out[k].Apply(att, hd, n, cat + static_cast<ptrdiff_t>(k + 1) * hidden, concat,
                        /*relu=*/true);
  }
  layers.head.Apply(cat, concat, n, q->data(), config_.num_actions, /*relu=*/false);
}

DgnPolicy::DgnPolicy(std::shared_ptr<const DgnEigen> net, FeatureSet features,
                     SeparationParams separation, ActionSet actions)
    : net_(std::move(net)),
      features_(features),
      separation_(separation),
      actions_(std::move(actions)) {
  if (net_ == nullptr) throw std::invalid_argument("DgnPolicy: null network");
  if (net_->config().obs_dim != FeatureDim(features_)) {
    throw std::invalid_argument("DgnPolicy: obs_dim=" + std::to_string(net_->config().obs_dim) +
                                " but feature set \"" + std::string(FeatureSetName(features_)) +
                                "\" has " + std::to_string(FeatureDim(features_)) + " features");
  }
  if (net_->config().num_actions != actions_.size()) {
    throw std::invalid_argument(
        "DgnPolicy: num_actions=" + std::to_string(net_->config().num_actions) + ", expected " +
        std::to_string(actions_.size()) + " (the action set's)");
  }
}

Decision DgnPolicy::Decide(const ConflictGraph& graph, const Traffic& traffic) const {
  Decision decision = HoldAll(traffic, actions_.size());
  for (const std::vector<int>& component : graph.Components()) {
    DecideComponent(graph, traffic, component, &decision);
  }
  return decision;
}

void DgnPolicy::DecideComponent(const ConflictGraph& graph, const Traffic& traffic,
                                const std::vector<int>& component, Decision* d) const {
  const int num_actions = actions_.size();
  const FeatureMatrix obs = ComputeFeatures(features_, graph, traffic, component, separation_);
  const FeatureMatrix adjacency = AdjacencyWithSelfLoops(graph, component);
  FeatureMatrix q;
  net_->ForwardInto(obs, adjacency, &q);
  for (size_t r = 0; r < component.size(); ++r) {
    const int node = component[r];
    // AdvisedMask's rule, for this component's UAVs.
    if (!traffic.uavs[node].cooperative || graph.Degree(node) == 0) continue;
    const float* row = q.data() + r * num_actions;
    UavDecision& uav = d->uavs[node];
    uav.advised = true;
    SetAction(actions_, traffic.uavs[node], ArgmaxAction(row, num_actions), &uav);
    std::copy(row, row + num_actions, uav.scores.begin());
  }
}

}  // namespace uavcr
