// DGN forward pass: Eigen (the serving path) against LibTorch (training/reference), one
// fully connected component of N agents, the default architecture over the relative feature
// set. LibTorch runs with torch::set_num_threads(1) and in inference mode, so both sides use
// one core and no autograd bookkeeping.
#include <benchmark/benchmark.h>

#include <chrono>

#include "model/torch/network.h"
#include "core/dgn_eigen.h"
#include "core/features.h"

namespace uavcr {
namespace {

constexpr uint64_t kSeed = 7;

DgnConfig BenchConfig() {
  DgnConfig config;
  config.obs_dim = FeatureDim(FeatureSet::kRelative);
  return config;
}

struct Inputs {
  FeatureMatrix obs;
  FeatureMatrix adjacency;
};

Inputs MakeInputs(int n, int obs_dim) {
  Inputs in;
  in.obs = FeatureMatrix::Random(n, obs_dim);
  in.adjacency = FeatureMatrix::Ones(n, n);
  return in;
}

std::unique_ptr<DgnEigen> MakeEigen(const DgnConfig& config) {
  std::string error;
  auto net = DgnEigen::Create(config, RandomDgnTensors(config, kSeed), &error);
  if (net == nullptr) throw std::runtime_error(error);
  return net;
}

model::DgnNet MakeTorch(const DgnConfig& config) {
  torch::set_num_threads(1);
  model::DgnNet net(config);
  std::string error;
  if (!model::ImportTensors(net, RandomDgnTensors(config, kSeed), &error)) {
    throw std::runtime_error(error);
  }
  net->eval();
  return net;
}

void BM_DgnEigen(benchmark::State& state) {
  const DgnConfig config = BenchConfig();
  const auto net = MakeEigen(config);
  const Inputs in = MakeInputs(static_cast<int>(state.range(0)), config.obs_dim);
  FeatureMatrix q;
  for (auto _ : state) {
    net->ForwardInto(in.obs, in.adjacency, &q);
    benchmark::DoNotOptimize(q.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_DgnEigen)->Arg(4)->Arg(16)->Arg(64);

void BM_DgnTorch(benchmark::State& state) {
  const DgnConfig config = BenchConfig();
  model::DgnNet net = MakeTorch(config);
  const int n = static_cast<int>(state.range(0));
  const Inputs in = MakeInputs(n, config.obs_dim);
  const torch::Tensor obs = model::ToTensor(in.obs).view({1, n, config.obs_dim});
  const torch::Tensor adjacency = model::ToTensor(in.adjacency).view({1, n, n});
  c10::InferenceMode inference;
  for (auto _ : state) {
    torch::Tensor q = net->forward(obs, adjacency);
    benchmark::DoNotOptimize(q.data_ptr<float>());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_DgnTorch)->Arg(4)->Arg(16)->Arg(64);

// Both in one run, alternating, so the ratio sees the same machine load:
// counters eigen_us, torch_us and torch_over_eigen.
void BM_DgnTorchOverEigen(benchmark::State& state) {
  const DgnConfig config = BenchConfig();
  const auto eigen = MakeEigen(config);
  model::DgnNet torch_net = MakeTorch(config);
  const int n = static_cast<int>(state.range(0));
  const Inputs in = MakeInputs(n, config.obs_dim);
  const torch::Tensor obs = model::ToTensor(in.obs).view({1, n, config.obs_dim});
  const torch::Tensor adjacency = model::ToTensor(in.adjacency).view({1, n, n});
  c10::InferenceMode inference;
  FeatureMatrix q;
  using Clock = std::chrono::steady_clock;
  Clock::duration eigen_time{}, torch_time{};
  for (auto _ : state) {
    const auto t0 = Clock::now();
    eigen->ForwardInto(in.obs, in.adjacency, &q);
    benchmark::DoNotOptimize(q.data());
    const auto t1 = Clock::now();
    torch::Tensor tq = torch_net->forward(obs, adjacency);
    benchmark::DoNotOptimize(tq.data_ptr<float>());
    const auto t2 = Clock::now();
    eigen_time += t1 - t0;
    torch_time += t2 - t1;
  }
  const double iterations = static_cast<double>(state.iterations());
  const double eigen_us = std::chrono::duration<double, std::micro>(eigen_time).count();
  const double torch_us = std::chrono::duration<double, std::micro>(torch_time).count();
  state.counters["eigen_us"] = eigen_us / iterations;
  state.counters["torch_us"] = torch_us / iterations;
  state.counters["torch_over_eigen"] = torch_us / eigen_us;
}
BENCHMARK(BM_DgnTorchOverEigen)->Arg(4)->Arg(16)->Arg(64);

}  // namespace
}  // namespace uavcr
