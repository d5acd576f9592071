// The shield as the service runs it on the bundled default model (the highest version under
// deploy/models/dgn), on the `load --city --uavs N` snapshots (seeds 1..8, one per iteration
// in turn), with a ForkJoinPool of one thread per core.
//   BM_ShieldServed/N: per iteration, the three ways of deciding a snapshot, measured in the
//     same run: policy_ms (the DGN alone: the unshielded request's decision), in_turn_ms (the
//     DGN, then the shield's clusters spread over the pool: ShieldPolicy::Verify) and
//     overlapped_ms (the pool forming the clusters while the DGN starts, then checking them
//     while it decides the others: ShieldPolicy::DecideOverlapped, what the service runs),
//     with prepare_ms the time until the clusters are formed (the shield's broad phase, on a
//     second thread beside the DGN). Ratios:
//     in_turn_over_policy, overlapped_over_policy and overlapped_over_in_turn (medians of the
//     per-iteration times).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "core/city.h"
#include "core/conflict_graph.h"
#include "core/dgn_eigen.h"
#include "core/fork_join.h"
#include "core/shield.h"
#include "model/model_store.h"

namespace uavcr {
namespace {

namespace fs = std::filesystem;

// The highest version under deploy/models/dgn that loads, or null.
std::shared_ptr<const DgnPolicy> ServedModel(std::string* version) {
  const fs::path root = fs::path(UAVCR_SOURCE_DIR) / "deploy" / "models" / "dgn";
  int best = -1;
  std::shared_ptr<const DgnPolicy> policy;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(root, ec)) {
    const std::string name = e.path().filename().string();
    const auto digit = [](unsigned char ch) { return std::isdigit(ch) != 0; };
    if (name.empty() || !std::all_of(name.begin(), name.end(), digit)) continue;
    const int v = std::atoi(name.c_str());
    if (v <= best) continue;
    absl::StatusOr<model::LoadedModel> m = model::LoadModel(e.path());
    if (!m.ok()) continue;
    best = v;
    *version = name;
    policy = std::make_shared<DgnPolicy>(m->net, m->feature_set, m->separation, m->actions);
  }
  return policy;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

void BM_ShieldServed(benchmark::State& state) {
  std::string version;
  const std::shared_ptr<const DgnPolicy> dgn = ServedModel(&version);
  if (dgn == nullptr) {
    state.SkipWithError("no loadable model under deploy/models/dgn");
    return;
  }
  const ShieldPolicy shield(dgn);
  const int n = static_cast<int>(state.range(0));
  std::vector<Traffic> snapshots;
  std::vector<ConflictGraph> graphs;
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    CityParams city;
    city.side_m *= std::sqrt(n / static_cast<double>(city.uavs));
    city.uavs = n;
    snapshots.push_back(GenerateCityTraffic(city, seed));
    graphs.push_back(BuildConflictGraph(snapshots.back(), dgn->separation()));
  }
  ForkJoinPool pool(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  const ParallelRunner runner = pool.Runner();
  using Clock = std::chrono::steady_clock;
  const auto ms = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  };
  std::vector<double> policy, in_turn, overlapped, prepare;
  size_t k = 0;
  for (auto _ : state) {
    const Traffic& t = snapshots[k % snapshots.size()];
    const ConflictGraph& g = graphs[k % graphs.size()];
    ++k;
    const Clock::time_point t0 = Clock::now();
    const Decision plain = dgn->Decide(g, t);
    const Clock::time_point t1 = Clock::now();
    const Decision turn = shield.Verify(g, t, dgn->Decide(g, t), &runner);
    const Clock::time_point t2 = Clock::now();
    ShieldPolicy::OverlapTiming timing;
    const Decision over = shield.DecideOverlapped(g, t, &runner, &timing);
    const Clock::time_point t3 = Clock::now();
    benchmark::DoNotOptimize(plain.uavs.data());
    benchmark::DoNotOptimize(turn.uavs.data());
    benchmark::DoNotOptimize(over.uavs.data());
    policy.push_back(ms(t0, t1));
    in_turn.push_back(ms(t1, t2));
    overlapped.push_back(ms(t2, t3));
    prepare.push_back(1e3 * timing.prepare_s);
  }
  const double p = Median(policy), s = Median(in_turn), o = Median(overlapped);
  state.SetLabel("dgn version " + version);
  state.counters["policy_ms"] = p;
  state.counters["in_turn_ms"] = s;
  state.counters["overlapped_ms"] = o;
  state.counters["prepare_ms"] = Median(prepare);
  state.counters["in_turn_over_policy"] = p > 0.0 ? s / p : 0.0;
  state.counters["overlapped_over_policy"] = p > 0.0 ? o / p : 0.0;
  state.counters["overlapped_over_in_turn"] = s > 0.0 ? o / s : 0.0;
  state.counters["threads"] = pool.threads();
}
BENCHMARK(BM_ShieldServed)->Arg(1000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace uavcr
