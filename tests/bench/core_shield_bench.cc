// The verifying shield (core/shield.h) on one compound conflict of N UAVs.
//   BM_Shield/N: N UAVs on a ring converging on its centre (one component), neighbours losing
//     separation 8 s ahead, the inner policy "none": the proposal loses separation, so every
//     call searches (exhaustive up to 3 UAVs with the default budget, bounded above).
//   BM_ShieldCheck/N: the same ring with the losses 20 s ahead, beyond the horizon: the
//     proposal is verified and kept (the cost on the usual path).
// The inner policy's own time is included; it is well under a microsecond for "none".
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <string>

#include "core/angles.h"
#include "core/conflict_graph.h"
#include "core/mvp.h"
#include "core/params.h"
#include "core/shield.h"

namespace uavcr {
namespace {

// N UAVs on a circle, all heading for its centre at 10 m/s (level, 100 m), neighbours
// 2 (r - v t) sin(pi / N) apart: they lose separation after `t_loss_s`.
Traffic Ring(int n, double t_loss_s) {
  constexpr double kSpeedMps = 10.0;
  const double radius_m = 0.5 * kSelfSeparationRadiusM / std::sin(kPi / n) + kSpeedMps * t_loss_s;
  Traffic t;
  for (int i = 0; i < n; ++i) {
    const double bearing_deg = 360.0 * i / n + 7.0;
    const Eigen::Vector2d p = VelocityFromTrack(bearing_deg, radius_m);
    UavState u;
    u.id = std::to_string(i);
    u.id.insert(0, 1, 'R');
    u.east_m = p.x();
    u.north_m = p.y();
    u.alt_m = 100.0;
    u.track_deg = WrapDeg360(bearing_deg + 180.0);
    u.intended_track_deg = u.track_deg;
    u.speed_mps = kSpeedMps;
    t.uavs.push_back(u);
  }
  return t;
}

SeparationParams LongLookahead() {
  SeparationParams s;
  s.lookahead_s = 60.0;
  return s;
}

void Run(benchmark::State& state, double t_loss_s) {
  const Traffic traffic = Ring(static_cast<int>(state.range(0)), t_loss_s);
  const ConflictGraph graph = BuildConflictGraph(traffic, LongLookahead());
  const ShieldPolicy shield(std::make_shared<NonePolicy>());
  int changed = 0, unresolvable = 0;
  for (auto _ : state) {
    const Decision d = shield.Decide(graph, traffic);
    changed = 0;
    for (const UavDecision& u : d.uavs) changed += u.shield_changed ? 1 : 0;
    unresolvable = d.unresolvable_components;
    benchmark::DoNotOptimize(d.uavs.data());
  }
  state.counters["components"] = static_cast<double>(graph.Components().size());
  state.counters["changed"] = changed;
  state.counters["unresolvable"] = unresolvable;
}

void BM_Shield(benchmark::State& state) { Run(state, 8.0); }
BENCHMARK(BM_Shield)->Arg(2)->Arg(3)->Arg(4)->Arg(6)->Arg(8)->Unit(benchmark::kMicrosecond);

void BM_ShieldCheck(benchmark::State& state) { Run(state, 20.0); }
BENCHMARK(BM_ShieldCheck)->Arg(2)->Arg(4)->Arg(8)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace uavcr
