// Conflict detection at city density: 10,000 UAVs per 20 km x 20 km (the side scales with
// sqrt(N / 10,000)), speeds 5-15 m/s, altitudes 60-120 m, look-ahead 30 s (issue 2).
#include <benchmark/benchmark.h>

#include <cmath>

#include "core/city.h"
#include "core/conflict_graph.h"
#include "core/detection.h"

namespace uavcr {
namespace {

Traffic CityOf(int n) {
  CityParams p;
  p.uavs = n;
  p.side_m = 20000.0 * std::sqrt(n / 10000.0);
  return GenerateCityTraffic(p, 20240601);
}

SeparationParams CityParamsSep() {
  SeparationParams s;
  s.lookahead_s = 30.0;
  return s;
}

void BM_DetectGrid(benchmark::State& state) {
  const Traffic traffic = CityOf(static_cast<int>(state.range(0)));
  const SeparationParams sep = CityParamsSep();
  size_t pairs = 0;
  for (auto _ : state) {
    const std::vector<Conflict> c = DetectConflicts(traffic, sep);
    pairs = c.size();
    benchmark::DoNotOptimize(c.data());
  }
  state.counters["pairs"] = static_cast<double>(pairs);
}
BENCHMARK(BM_DetectGrid)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);

void BM_DetectAllPairs(benchmark::State& state) {
  const Traffic traffic = CityOf(static_cast<int>(state.range(0)));
  const SeparationParams sep = CityParamsSep();
  size_t pairs = 0;
  for (auto _ : state) {
    const std::vector<Conflict> c = DetectAllPairs(traffic, sep);
    pairs = c.size();
    benchmark::DoNotOptimize(c.data());
  }
  state.counters["pairs"] = static_cast<double>(pairs);
}
BENCHMARK(BM_DetectAllPairs)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);

void BM_DetectLos(benchmark::State& state) {
  const Traffic traffic = CityOf(static_cast<int>(state.range(0)));
  const SeparationParams sep = CityParamsSep();
  size_t pairs = 0;
  for (auto _ : state) {
    const std::vector<Conflict> c = DetectLos(traffic, sep);
    pairs = c.size();
    benchmark::DoNotOptimize(c.data());
  }
  state.counters["pairs"] = static_cast<double>(pairs);
}
BENCHMARK(BM_DetectLos)->Arg(10000)->Unit(benchmark::kMillisecond);

void BM_BuildGraphAndCompound(benchmark::State& state) {
  const Traffic traffic = CityOf(static_cast<int>(state.range(0)));
  const SeparationParams sep = CityParamsSep();
  size_t edges = 0, compounds = 0;
  for (auto _ : state) {
    const ConflictGraph graph = BuildConflictGraph(traffic, sep);
    const std::vector<CompoundConflict> cc = FindCompoundConflicts(graph);
    edges = graph.edges().size();
    compounds = cc.size();
    benchmark::DoNotOptimize(cc.data());
  }
  state.counters["edges"] = static_cast<double>(edges);
  state.counters["compounds"] = static_cast<double>(compounds);
}
BENCHMARK(BM_BuildGraphAndCompound)->Arg(10000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace uavcr
