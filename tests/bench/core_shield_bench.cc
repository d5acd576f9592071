// The verifying shield (core/shield.h) on one compound conflict of N UAVs.
//   BM_Shield/N: N UAVs on a ring converging on its centre (one component), neighbours losing
//     separation 8 s ahead, the inner policy "none": the proposal loses separation, so every
//     call searches (exhaustive up to 3 UAVs with the default budget, bounded above).
//   BM_ShieldCheck/N: the same ring with the losses 20 s ahead, beyond the horizon: the
//     proposal is verified and kept (the cost on the usual path).
// The inner policy's own time is included; it is well under a microsecond for "none".
//   BM_ShieldCity/N: a city snapshot of N UAVs at the city mix's 2.5 per km^2 (the
//     `load --city` snapshot), 20 s look-ahead, the inner policy mvp with the +-15/45 deg
//     set: the whole call, every component, on one thread. Counters, measured in the same
//     run: policy_ms (mvp alone), shield_ms (mvp then the shield) and their ratio; and
//     threaded_ms, the shield's clusters spread over a ForkJoinPool of one thread per core
//     (as the service runs it), with threaded_over_policy; and overlapped_ms, the same pool
//     forming the clusters while mvp decides, then checking them
//     (ShieldPolicy::DecideOverlapped, as the service runs it), with overlapped_over_threaded.
#include <benchmark/benchmark.h>

#include <chrono>
#include <algorithm>
#include <cmath>
#include <memory>
#include <thread>
#include <string>

#include "core/action_set.h"
#include "core/angles.h"
#include "core/city.h"
#include "core/conflict_graph.h"
#include "core/fork_join.h"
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

void BM_ShieldCity(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  CityParams city;
  city.uavs = n;
  city.side_m = std::sqrt(n / 2.5) * 1000.0;
  const Traffic traffic = GenerateCityTraffic(city, 1);
  SeparationParams separation;
  separation.lookahead_s = 20.0;
  const ConflictGraph graph = BuildConflictGraph(traffic, separation);
  auto inner = std::make_shared<MvpPolicy>(MvpOptions{.actions = *ActionSet::Builtin("turns15_45")});
  const ShieldPolicy shield(inner);
  ForkJoinPool pool(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  const ParallelRunner runner = pool.Runner();
  using Clock = std::chrono::steady_clock;
  double policy_s = 0.0, shield_s = 0.0, threaded_s = 0.0, overlapped_s = 0.0;
  int changed = 0;
  bool was_overlapped = false;
  for (auto _ : state) {
    const Clock::time_point t0 = Clock::now();
    const Decision proposal = inner->Decide(graph, traffic);
    const Clock::time_point t1 = Clock::now();
    const Decision d = shield.Decide(graph, traffic);
    const Clock::time_point t2 = Clock::now();
    const Decision threaded = shield.Verify(graph, traffic, inner->Decide(graph, traffic), &runner);
    const Clock::time_point t3 = Clock::now();
    ShieldPolicy::OverlapTiming timing;
    const Decision overlapped = shield.DecideOverlapped(graph, traffic, &runner, &timing);
    was_overlapped = timing.overlapped;
    const Clock::time_point t4 = Clock::now();
    overlapped_s += std::chrono::duration<double>(t4 - t3).count();
    benchmark::DoNotOptimize(overlapped.uavs.data());
    policy_s += std::chrono::duration<double>(t1 - t0).count();
    shield_s += std::chrono::duration<double>(t2 - t1).count();
    threaded_s += std::chrono::duration<double>(t3 - t2).count();
    benchmark::DoNotOptimize(threaded.uavs.data());
    changed = 0;
    for (const UavDecision& u : d.uavs) changed += u.shield_changed ? 1 : 0;
    benchmark::DoNotOptimize(proposal.uavs.data());
    benchmark::DoNotOptimize(d.uavs.data());
  }
  const double iterations = static_cast<double>(state.iterations());
  state.counters["components"] = static_cast<double>(graph.Components().size());
  state.counters["changed"] = changed;
  state.counters["policy_ms"] = 1e3 * policy_s / iterations;
  state.counters["shield_ms"] = 1e3 * shield_s / iterations;
  state.counters["shield_over_policy"] = policy_s > 0.0 ? shield_s / policy_s : 0.0;
  state.counters["threaded_ms"] = 1e3 * threaded_s / iterations;
  state.counters["threaded_over_policy"] = policy_s > 0.0 ? threaded_s / policy_s : 0.0;
  state.counters["overlapped_ms"] = 1e3 * overlapped_s / iterations;
  state.counters["overlapped_over_threaded"] = threaded_s > 0.0 ? overlapped_s / threaded_s : 0.0;
  state.counters["threads"] = pool.threads();
  state.counters["overlapped"] = was_overlapped ? 1 : 0;
}
BENCHMARK(BM_ShieldCity)->Arg(1000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace uavcr
