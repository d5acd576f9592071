// Resumption (core/resume.h) over a whole snapshot.
//   BM_Resume/N: N UAVs on a square grid 400 m apart, every one 30 degrees off its intended
//     track (so every one is a candidate) and flying a track of its own: each candidate's way
//     back is predicted against its neighbours within reach of the horizon. The decision it
//     adds to is "hold" for all; counters say how many were resumed.
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>

#include "core/angles.h"
#include "core/conflict_graph.h"
#include "core/params.h"
#include "core/policy.h"
#include "core/resume.h"

namespace uavcr {
namespace {

Traffic Grid(int n) {
  constexpr double kSpacingM = 400.0;
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  Traffic t;
  for (int i = 0; i < n; ++i) {
    UavState u;
    u.id = std::to_string(i);
    u.id.insert(0, 1, 'G');  // not "G" + ...: GCC 12 warns falsely (-Wrestrict) on that
    u.east_m = kSpacingM * (i % side);
    u.north_m = kSpacingM * (i / side);
    u.alt_m = 100.0;
    // A spread of tracks that is the same for every run (golden-angle steps).
    u.track_deg = WrapDeg360(137.508 * i);
    u.intended_track_deg = WrapDeg360(u.track_deg + 30.0);
    u.speed_mps = 10.0 + (i % 5);
    t.uavs.push_back(u);
  }
  return t;
}

void BM_Resume(benchmark::State& state) {
  const Traffic traffic = Grid(static_cast<int>(state.range(0)));
  const ConflictGraph graph = BuildConflictGraph(traffic, SeparationParams{});
  const Decision hold = HoldAll(traffic);
  int resumes = 0;
  for (auto _ : state) {
    const Decision d = ApplyResumption(graph, traffic, hold);
    resumes = CountResumes(d);
    benchmark::DoNotOptimize(d.uavs.data());
  }
  state.counters["uavs"] = static_cast<double>(traffic.size());
  state.counters["conflicts"] = static_cast<double>(graph.edges().size());
  state.counters["resumes"] = resumes;
  state.SetItemsProcessed(state.iterations() * traffic.size());
}
BENCHMARK(BM_Resume)->Arg(4)->Arg(16)->Arg(64)->Arg(256)->Arg(1024)->Unit(
    benchmark::kMicrosecond);

}  // namespace
}  // namespace uavcr
