#include "simclient/commands.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "cli/dispatch.h"
#include "core/city.h"
#include "core/mvp.h"
#include "io/eval_set.h"
#include "io/scenario_file.h"
#include "io/text_file.h"
#include "report/episode_svg.h"
#include "simclient/bluesky_scn.h"
#include "simclient/fly.h"
#include "simclient/load_generator.h"
#include "simclient/shield_option.h"
#include "simclient/swap_drill.h"

namespace uavcr::sim {
namespace {

using cli::kExitFailed;
using cli::kExitOk;
using cli::kExitUsage;

int Fail(std::ostream& err, const absl::Status& status) {
  err << "uavcr-sim: " << status.message() << "\n";
  return kExitFailed;
}

// p99 of the successful requests of `a` over those of `b` (0 without samples).
double P99Ratio(const LoadReport& a, const LoadReport& b) {
  const double pb = b.latency_ok.QuantileMs(0.99);
  return pb > 0 ? a.latency_ok.QuantileMs(0.99) / pb : 0.0;
}

std::string MachineLine() {
  return absl::StrCat(std::thread::hardware_concurrency(), " hardware threads");
}

}  // namespace

// ---------------------------------------------------------------------------------- load
namespace {

using LoadO = LoadCommandOptions;

template <typename M>
auto Pool(M PoolOptions::*m) {
  return [m](LoadO& o) -> M& { return o.pool.*m; };
}

absl::Status CheckLoad(const cli::ParseContext&, LoadO& o) {
  if (o.compare_shield && o.method != LoadMethod::kAdvisories &&
      o.method != LoadMethod::kStream) {
    return absl::InvalidArgumentError("--compare-shield needs --method advisories or stream");
  }
  if (o.swap_every > absl::ZeroDuration() && o.admin.empty()) {
    return absl::InvalidArgumentError("--swap-every needs --admin HOST:PORT");
  }
  return absl::OkStatus();
}

cli::FlagTable<LoadO> MakeLoadFlags() {
  cli::FlagTable<LoadO> t(
      "uavcr-sim load",
      "uavcr-sim load: a load test of the advisory service: C requests in flight over K\n"
      "connections, closed loop or open loop at --rps, after a warm-up; counts by status code,\n"
      "throughput and latency percentiles.");
  t.String("target", "HOST:PORT", "the advisory service", &LoadO::target)
      .Enum(
          "method", "the RPC to load", &LoadO::method,
          {LoadMethod::kAdvisories, LoadMethod::kStream, LoadMethod::kDetect, LoadMethod::kHealth},
          MethodName)
      .Int("uavs", "N", "UAVs per snapshot (generator up to 12, city mix above)",
           Pool(&PoolOptions::uavs))
      .Switch("city", "snapshots from the dense city mix whatever --uavs", Pool(&PoolOptions::city))
      .Double("city-side", "METRES", "side of the city square, m (0 = default density)",
              Pool(&PoolOptions::city_side_m))
      .Int("pool", "N", "distinct pre-generated requests (0 = 256, city 8)",
           Pool(&PoolOptions::size))
      .Int("seed", "S", "seed of the generated snapshots", Pool(&PoolOptions::seed))
      .String("policy", "NAME", "RequestOptions.policy (mvp, none, ...)",
              Pool(&PoolOptions::policy))
      .DefaultMeans("(the active model)")
      .Switch("omit-graph", "ask for advisories only (RequestOptions.omit_graph)",
              Pool(&PoolOptions::omit_graph))
      .Custom(
          "shield", "on|off", "RequestOptions.shield of every request",
          [](absl::string_view v, LoadO& o) -> absl::Status {
            const std::optional<v1::ShieldMode> mode = ParseShieldMode({v.data(), v.size()});
            if (!mode) {
              return absl::InvalidArgumentError(absl::StrCat("\"", v, "\" is not on or off"));
            }
            o.pool.shield = *mode;
            return absl::OkStatus();
          },
          [](const LoadO& o) -> std::string {
            return o.pool.shield == v1::SHIELD_MODE_ON    ? "on"
                   : o.pool.shield == v1::SHIELD_MODE_OFF ? "off"
                                                          : "";
          })
      .DefaultMeans("(the server's default)")
      .Int("invalid-every", "N", "every n-th pool request is invalid on purpose (negative speed)",
           Pool(&PoolOptions::invalid_every))
      .Int("concurrency", "C", "requests in flight (closed loop); cap in open loop",
           &LoadO::concurrency)
      .Int("connections", "K", "gRPC connections (channels with distinct arguments)",
           &LoadO::connections)
      .Double("rps", "R", "open loop at this rate, requests/s (0 = closed loop)", &LoadO::rps)
      .Duration("duration", "measured time", &LoadO::duration)
      .Duration("warmup", "warm-up before the measurement", &LoadO::warmup)
      .Duration("deadline",
                "per-request deadline (0 = none); a plain number is milliseconds, as it always "
                "was here",
                &LoadO::deadline, {.bare_unit = absl::Milliseconds(1)})
      .String("json", "FILE", "write the report as JSON to this file", &LoadO::json_path)
      .Switch("compare-health", "also measure --method health (the ceiling) and report the ratio",
              &LoadO::compare_health)
      .Switch("compare-shield",
              "alternate rounds with the shield off and on (RequestOptions.shield) and report "
              "the ratios",
              &LoadO::compare_shield)
      .Int("compare-rounds", "N",
           "with --compare-health or --compare-shield: alternate this many rounds of the "
           "reference and the method, duration/N each, so that the machine's noise hits both "
           "alike",
           &LoadO::compare_rounds, {.lo = 1})
      .Duration("swap-every", "hot-swap drill: activate the next model version this often",
                &LoadO::swap_every)
      .DefaultMeans("(no drill)")
      .String("admin", "HOST:PORT", "the ModelAdmin service (swap drill)", &LoadO::admin)
      .String("admin-token-file", "FILE", "file holding the admin bearer token",
              &LoadO::admin_token_file)
      .String("model-name", "NAME", "swap drill: only versions of this model", &LoadO::model_name)
      .Switch("fail-on-errors", "exit 1 when a request failed (other than the invalid ones)",
              &LoadO::fail_on_errors)
      .Switch("quiet", "no per-second progress", &LoadO::quiet)
      .Duration("connect-timeout", "how long to wait for the connections", &LoadO::connect_timeout);
  AddTlsFlags(t, &LoadO::tls);
  AddTlsFlags(t, &LoadO::admin_tls, "admin-tls");
  t.Finally(CheckLoad);
  return t;
}

// What a load run measured: the method's totals and, with --compare-health or
// --compare-shield, the reference's (health, the ceiling; or the same requests unshielded),
// added up over the alternating rounds.
struct LoadRun {
  bool compare = false;
  bool compare_shield = false;
  std::string reference = "health";
  int rounds = 1;
  LoadReport health;
  LoadReport total;
  std::vector<double> round_ratios;
  SwapDrillReport swap;
  bool drill = false;
};

LoadOptions RunOptions(const LoadO& o) {
  LoadOptions load;
  load.concurrency = o.concurrency;
  load.rps = o.rps;
  load.duration_s = absl::ToDoubleSeconds(o.duration);
  load.warmup_s = absl::ToDoubleSeconds(o.warmup);
  load.deadline_ms = absl::ToDoubleMilliseconds(o.deadline);
  return load;
}

absl::StatusOr<std::unique_ptr<SwapDrill>> StartDrill(const LoadO& o, std::ostream& err) {
  SwapDrillOptions drill_options;
  drill_options.every_s = absl::ToDoubleSeconds(o.swap_every);
  drill_options.model_name = o.model_name;
  drill_options.log = &err;
  if (!o.admin_token_file.empty()) {
    auto token = ReadToken(o.admin_token_file);
    if (!token.ok()) return token.status();
    drill_options.token = *token;
  }
  auto admin = MakeChannel(o.admin, o.admin_tls);
  if (!admin.ok()) return admin.status();
  auto drill = std::make_unique<SwapDrill>(*admin, drill_options);
  if (auto s = drill->Start(); !s.ok()) return s;
  return drill;
}

// Health and the method alternate in rounds of equal length: on a shared machine the
// throughput drifts by tens of per cent within a minute, and a ratio of two runs taken one
// after the other would measure the drift.
absl::Status RunRounds(const std::vector<std::shared_ptr<grpc::Channel>>& channels,
                       const RequestPool& pool, const RequestPool* health_pool,
                       const LoadOptions& load, std::ostream& err, LoadRun* run) {
  for (int r = 0; r < run->rounds; ++r) {
    LoadOptions o = load;
    o.duration_s = load.duration_s / run->rounds;
    // Later rounds reuse warm connections: a short settling time is enough.
    if (r > 0) o.warmup_s = std::min(load.warmup_s, 0.5);
    double health_rps = 0.0;
    if (health_pool != nullptr) {
      err << absl::StrFormat("== round %d/%d: %s\n", r + 1, run->rounds,
                             run->compare_shield
                                 ? "shield off"
                                 : "health (the ceiling: a round trip with no work)");
      LoadOptions h = o;
      h.parse_responses = h.parse_responses && run->compare_shield;
      auto hr = RunLoad(channels, *health_pool, h);
      if (!hr.ok()) return hr.status();
      health_rps = hr->rps;
      MergeLoadReport(*hr, &run->health);
      err << absl::StrFormat("== round %d/%d: %s%s\n", r + 1, run->rounds, MethodName(pool.method),
                             run->compare_shield ? ", shield on" : "");
    }
    auto mr = RunLoad(channels, pool, o);
    if (!mr.ok()) return mr.status();
    if (health_pool != nullptr) {
      run->round_ratios.push_back(health_rps > 0 ? mr->rps / health_rps : 0.0);
    }
    MergeLoadReport(*mr, &run->total);
  }
  return absl::OkStatus();
}

double RatioToHealth(const LoadRun& run) {
  return run.health.rps > 0 ? run.total.rps / run.health.rps : 0.0;
}

void PrintLoadRun(const LoadRun& run, int concurrency, std::ostream& out) {
  const LoadReport& report = run.total;
  if (run.compare) out << "== " << run.reference << "\n" << FormatLoadReport(run.health) << "\n";
  out << "== " << report.method << (run.compare_shield ? " (shielded)" : "") << "\n"
      << FormatLoadReport(report);
  if (run.compare) {
    out << absl::StrFormat("\n%s%s / %s throughput at concurrency %d: %.1f / %.1f = %.3f",
                           report.method, run.compare_shield ? " shielded" : "", run.reference,
                           concurrency, report.rps, run.health.rps, RatioToHealth(run));
    if (run.rounds > 1) {
      const auto [lo, hi] = std::minmax_element(run.round_ratios.begin(), run.round_ratios.end());
      out << absl::StrFormat(" (%d alternating rounds; per round %.3f to %.3f)", run.rounds, *lo,
                             *hi);
    }
    out << "\n";
    if (run.compare_shield) {
      out << absl::StrFormat(
          "shielded / unshielded latency: p50 %.3f / %.3f ms, p99 %.3f / %.3f ms = %.3f\n",
          report.latency_ok.QuantileMs(0.5), run.health.latency_ok.QuantileMs(0.5),
          report.latency_ok.QuantileMs(0.99), run.health.latency_ok.QuantileMs(0.99),
          P99Ratio(report, run.health));
    }
  }
  if (run.drill) {
    out << absl::StrFormat(
        "\nhot-swap drill: %d swaps done, %d swap failures, %d failed requests\n", run.swap.swaps,
        run.swap.failures, report.errors - report.invalid_sent);
  }
}

std::string LoadRunJson(const LoadRun& run, const std::string& target) {
  const LoadReport& report = run.total;
  uavcr::report::JsonWriter j;
  j.BeginObject();
  WriteLoadReportFields(report, &j);
  j.Field("target", target);
  j.Field("machine", MachineLine());
  if (run.compare) {
    j.Key(run.reference);
    WriteLoadReportJson(run.health, &j);
    j.Field("ratio_to_" + run.reference, RatioToHealth(run));
    if (run.compare_shield) j.Field("p99_ratio_to_unshielded", P99Ratio(report, run.health));
    j.Field("compare_rounds", run.rounds);
    j.Key("ratio_per_round").BeginArray();
    for (double x : run.round_ratios) j.Double(x);
    j.EndArray();
  }
  if (run.drill) {
    j.Key("swap");
    WriteSwapReportJson(run.swap, &j);
    j.Field("failed_requests", report.errors - report.invalid_sent);
  }
  j.EndObject();
  return j.str();
}

}  // namespace

const cli::FlagTable<LoadCommandOptions>& LoadFlags() {
  static const auto* table = new cli::FlagTable<LoadO>(MakeLoadFlags());
  return *table;
}

int RunLoadCommand(const LoadCommandOptions& o, std::ostream& out, std::ostream& err) {
  LoadOptions load = RunOptions(o);
  if (!o.quiet) load.progress = &err;
  auto channels = MakeChannels(o.target, o.connections, o.tls);
  if (!channels.ok()) return Fail(err, channels.status());
  if (auto s = WaitConnected(*channels, o.target, absl::ToDoubleSeconds(o.connect_timeout));
      !s.ok()) {
    return Fail(err, s);
  }

  LoadRun run;
  run.compare_shield = o.compare_shield;
  run.compare = o.compare_shield || (o.compare_health && o.method != LoadMethod::kHealth);
  run.reference = o.compare_shield ? "unshielded" : "health";
  run.rounds = run.compare ? o.compare_rounds : 1;
  PoolOptions pool_options = o.pool;
  std::optional<RequestPool> health_pool;
  if (run.compare) {
    // The reference: health (the ceiling), or the same requests with the shield off while
    // the method's have it on.
    PoolOptions reference = pool_options;
    if (o.compare_shield) {
      reference.shield = v1::SHIELD_MODE_OFF;
      pool_options.shield = v1::SHIELD_MODE_ON;
    }
    auto hp = BuildRequestPool(o.compare_shield ? o.method : LoadMethod::kHealth, reference);
    if (!hp.ok()) return Fail(err, hp.status());
    health_pool = *std::move(hp);
  }
  auto pool = BuildRequestPool(o.method, pool_options);
  if (!pool.ok()) return Fail(err, pool.status());
  err << absl::StrFormat("== %s: %d requests pre-generated (%s, %d UAVs, %.1f kB)\n",
                         MethodName(o.method), pool->requests.size(), pool->source,
                         pool->uavs_per_request, pool->total_bytes / 1024.0);

  std::unique_ptr<SwapDrill> drill;
  if (o.swap_every > absl::ZeroDuration()) {
    auto started = StartDrill(o, err);
    if (!started.ok()) return Fail(err, started.status());
    drill = *std::move(started);
    load.parse_responses = true;
  }
  const absl::Status run_status =
      RunRounds(*channels, *pool, health_pool ? &*health_pool : nullptr, load, err, &run);
  if (drill) {
    drill->Stop();
    if (auto s = drill->ResumeFollowingLatest(); !s.ok()) {
      err << "uavcr-sim: " << s.message() << "\n";
    }
    run.drill = true;
    run.swap = drill->report();
  }
  if (!run_status.ok()) return Fail(err, run_status);

  PrintLoadRun(run, o.concurrency, out);
  if (!o.json_path.empty()) {
    if (auto s = io::WriteTextFile(o.json_path, LoadRunJson(run, o.target)); !s.ok()) {
      return Fail(err, s);
    }
  }
  const LoadReport& report = run.total;
  if (o.fail_on_errors &&
      (report.errors > report.invalid_sent || (run.drill && run.swap.failures > 0))) {
    return kExitFailed;
  }
  return kExitOk;
}

int LoadCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  return cli::Main(LoadFlags(), argc, argv, 1, out, err, RunLoadCommand);
}

// ----------------------------------------------------------------------------------- fly
namespace {

using FlyO = FlyCommandOptions;

// The set's own rule (io/eval_set.h) is checked when it is made, in RunFlyCommand. Flags
// given (on the command line or by their variable) that the set does not use are usage
// errors, as with `uavcr-train eval`, rather than dropped.
absl::Status CheckFly(const cli::ParseContext& context, FlyO& o) {
  const auto given = [&](const char* flag) { return context.given.count(flag) > 0; };
  if (!o.city && !o.scenarios_path.empty()) {
    for (const char* flag : {"agents", "non-cooperative", "seed"}) {
      if (given(flag)) {
        return absl::InvalidArgumentError(absl::StrCat(
            "--", flag, " does not apply with --scenarios: each scenario of the file has its own"));
      }
    }
  }
  if (o.city && given("episode-length")) {
    return absl::InvalidArgumentError("--episode-length does not apply with --city: a city run "
                                      "lasts --duration");
  }
  if (!o.city) {
    for (const char* flag : {"city-routes", "uavs", "duration", "city-side"}) {
      if (given(flag)) return absl::InvalidArgumentError(absl::StrCat("--", flag, " needs --city"));
    }
  }
  return absl::OkStatus();
}

cli::FlagTable<FlyO> MakeFlyFlags() {
  cli::FlagTable<FlyO> t(
      "uavcr-sim fly",
      "uavcr-sim fly: closed-loop episodes through the service: the client simulates the UAVs,\n"
      "sends a snapshot every decision, applies the advisories and reports the figures of\n"
      "`uavcr-train eval`; --city flies dense city traffic against the unmitigated run.");
  t.String("target", "HOST:PORT", "the advisory service", &FlyO::target)
      .Int("agents", "K", "UAVs per generated scenario", &FlyO::agents)
      .Int("episodes", "E", "episodes (generated scenarios, or city runs)", &FlyO::episodes,
           {.lo = 1})
      .Int("seed", "S", "evaluation seed: episode i flies ScenarioSeed(kEval, seed, i)",
           &FlyO::seed)
      .Int("non-cooperative", "K", "of the agents, this many are non-cooperative",
           &FlyO::non_cooperative)
      .String("policy", "NAME",
              "RequestOptions.policy with the shield off (mvp, none, ...); NAME+shield with it "
              "on (dgn+shield, mvp+shield, +shield for the active model)",
              &FlyO::policy)
      .DefaultMeans("(the active model)")
      .String("scenarios", "FILE", "fly the scenarios of this file instead of generated ones",
              &FlyO::scenarios_path)
      .String("json", "FILE", "write the figures as JSON to this file", &FlyO::json_path)
      .String("svg", "DIR", "write one SVG picture per episode into this directory", &FlyO::svg_dir)
      .Duration("deadline", "per-request deadline", &FlyO::deadline)
      .Switch("city", "dense city traffic through the service, against the unmitigated run",
              &FlyO::city)
      .Enum("resume",
            "RequestOptions.resume: the service hands UAVs whose conflicts are behind them "
            "back to their route",
            &FlyO::resume, {true, false}, [](bool on) { return on ? "on" : "off"; })
      .Switch("city-routes", "city: every UAV flies a route of 2-5 legs (core/city.h)",
              &FlyO::city_routes)
      .Int("uavs", "N", "city: UAVs", &FlyO::city_uavs)
      .Duration("duration", "city: simulated time per run", &FlyO::city_duration)
      .Duration("episode-length",
                "simulated time per episode, not city (the paper's 60 s; longer leaves advised "
                "UAVs the time to come back to their routes)",
                &FlyO::episode_length,
                {.lo = absl::Seconds(kDecisionIntervalS), .hi = absl::Seconds(kMaxEpisodeLengthS)})
      .Double("city-side", "METRES", "city: side of the square, m (0 = default density)",
              &FlyO::city_side_m)
      .Switch("quiet", "no progress lines", &FlyO::quiet)
      .Duration("connect-timeout", "how long to wait for the connection", &FlyO::connect_timeout);
  AddTlsFlags(t, &FlyO::tls);
  t.Finally(CheckFly);
  return t;
}

// The traffic to fly: city runs, or the evaluation set (generated or a file's).
struct FlySet {
  std::vector<Traffic> initial;
  std::vector<std::string> names;
  std::string source = "city";
  int agents = 0;
  int non_cooperative = 0;  // a file's: the most non-cooperative UAVs of a scenario
  CityParams city;
};

// The city mix of `fly --city` and `scenarios --city`: `uavs` UAVs over a square of
// `side_m` (0: the default density), on routes of 2 to 5 legs with `routes`, no pair
// starting inside `separation`'s puck (a closed-loop run scores what the advisories do).
CityParams CityMix(int uavs, double side_m, bool routes, const SeparationParams& separation) {
  CityParams city;
  city.uavs = uavs;
  city.start_apart = true;
  city.radius_m = separation.radius_m;
  city.half_height_m = separation.half_height_m;
  if (routes) {
    city.min_legs = 2;
    city.max_legs = 5;
  }
  city.side_m = side_m > 0 ? side_m : 20000.0 * std::sqrt(uavs / 1000.0);
  return city;
}

// Run i of the mix: GenerateCityTraffic(city, ScenarioSeed(kEval, seed, i)), a refusal of
// the mix named by its flags.
absl::StatusOr<Traffic> CityRun(const CityParams& city, uint64_t seed, int i, double side_flag_m) {
  try {
    return GenerateCityTraffic(city,
                               ScenarioSeed(SeedDomain::kEval, seed, static_cast<uint64_t>(i)));
  } catch (const std::invalid_argument& e) {
    return absl::InvalidArgumentError(
        absl::StrCat("--uavs ", city.uavs,
                     side_flag_m > 0 ? absl::StrCat(" with --city-side ", side_flag_m)
                                     : std::string(" at the default density"),
                     ": ", e.what()));
  }
}

std::string CityRunName(uint64_t seed, int i) {
  return absl::StrCat("city seed ", seed, " run ", i);
}

// `separation`: the standard the run counts losses with, which no pair starts inside.
absl::StatusOr<FlySet> CityTraffic(const FlyO& o, const SeparationParams& separation) {
  FlySet set;
  set.city = CityMix(o.city_uavs, o.city_side_m, o.city_routes, separation);
  for (int i = 0; i < o.episodes; ++i) {
    absl::StatusOr<Traffic> run = CityRun(set.city, o.seed, i, o.city_side_m);
    if (!run.ok()) return run.status();
    set.initial.push_back(*std::move(run));
    set.names.push_back(CityRunName(o.seed, i));
  }
  set.agents = o.city_uavs;
  return set;
}

absl::StatusOr<FlySet> EvalTraffic(const FlyO& o) {
  io::EvalSetSpec spec;
  spec.agents = o.agents;
  spec.episodes = o.episodes;
  spec.seed = o.seed;
  spec.non_cooperative = o.non_cooperative;
  spec.scenarios_file = o.scenarios_path;
  absl::StatusOr<io::EvalSet> eval = io::MakeEvalSet(spec);
  if (!eval.ok()) return eval.status();
  FlySet set;
  for (Scenario& s : eval->scenarios) {
    set.names.push_back(s.name);
    set.initial.push_back(std::move(s.traffic));
  }
  set.source = eval->source;
  set.agents = eval->agents;
  set.non_cooperative = eval->non_cooperative;
  return set;
}

// The same traffic flown locally with `none`: what the city would see unmitigated.
absl::StatusOr<FlyRun> FlyUnmitigated(const FlySet& set, const EpisodeLoopOptions& loop) {
  const NonePolicy none;
  EpisodeLoopOptions local = loop;
  local.label = "local:none";
  local.keep_traces = false;
  return FlyEpisodes(
      set.initial, [&none](const ConflictGraph& g, const Traffic& t) { return none.Decide(g, t); },
      local);
}

// A figure that has no value (NaN: no advised UAV, none back) as "n/a", as the JSON's null.
std::string OrNa(const absl::FormatSpec<double>& format, double value) {
  return std::isnan(value) ? std::string("n/a") : absl::StrFormat(format, value);
}

void PrintFly(const FlyRun& run, const FlyRun* baseline, const RemoteDecider& remote,
              const FlySet& set, bool city, std::ostream& out) {
  std::vector<const FlyRun*> rows{&run};
  if (baseline != nullptr) rows.push_back(baseline);
  out << FormatFlyTable(rows, set.agents, city);
  for (const FlyRun* r : rows) {
    const Summary& s = r->summary;
    out << absl::StrFormat(
        "%-30s advised UAVs %d  back on route %s  time to route %s  extra path %s  "
        "final |dev| %.2f deg  resumes %d\n",
        r->label, s.advised_uavs, OrNa("%.4f", s.back_on_route_rate),
        OrNa("%.2f s", s.time_to_route_s), OrNa("%.4f", s.extra_path_fraction),
        s.final_abs_deviation_deg, s.resumes);
  }
  if (city) {
    const double km2 = set.city.side_m * set.city.side_m * 1e-6;
    out << absl::StrFormat("city mix: %d UAVs over %.1f km2 (%.2f per km2)%s\n", set.agents, km2,
                           set.agents / km2,
                           set.city.max_legs > 0
                               ? absl::StrFormat(", routes of %d-%d legs of %.0f-%.0f m",
                                                 set.city.min_legs, set.city.max_legs,
                                                 set.city.leg_min_m, set.city.leg_max_m)
                               : std::string(", straight tracks"));
  }
  out << absl::StrFormat("requests %d  rpc latency ms p50 %.3f p99 %.3f max %.3f",
                         remote.requests(), remote.latency().QuantileMs(0.5),
                         remote.latency().QuantileMs(0.99), remote.latency().max_ns() * 1e-6);
  if (remote.graph_mismatches() > 0) {
    out << absl::StrFormat(
        "  WARNING: %d decisions where the service's conflicts differ from the local graph",
        remote.graph_mismatches());
  }
  out << "\n";
}

absl::Status WriteFlySvgs(const FlyO& o, const FlySet& set, const FlyRun& run,
                          const EpisodeLoopOptions& loop,
                          const std::vector<std::string>& action_names, std::ostream* progress) {
  report::EpisodeSvgOptions svg;
  svg.notes.push_back(absl::StrCat("flown through ", o.target, " by ", run.label));
  svg.separation = loop.sim.separation;
  svg.episode_length_s = loop.sim.episode_length_s;
  svg.label_ids = set.agents <= 40;
  svg.action_names = action_names;
  if (o.city) svg.width_px = 1600;
  if (auto s =
          io::WriteTextFiles(o.svg_dir, report::RenderEpisodeSvgs(run.episodes, set.names, svg));
      !s.ok()) {
    return s;
  }
  if (progress)
    *progress << "wrote " << run.episodes.size() << " SVG files to " << o.svg_dir << "\n";
  return absl::OkStatus();
}

std::string FlyJson(const FlyO& o, const FlySet& set, const FlyRun& run, const FlyRun* baseline,
                    const RemoteDecider& remote, const SeparationParams& separation) {
  uavcr::report::JsonWriter j;
  j.BeginObject();
  j.Field("agents", set.agents);
  j.Field("seed", static_cast<int64_t>(o.seed));
  j.Field("non_cooperative", o.city ? 0 : set.non_cooperative);
  j.Field("target", o.target);
  j.Field("policy", o.policy);
  j.Field("scenarios", set.source);
  j.Field("resume", o.resume);
  if (!o.city) j.Field("episode_length_s", absl::ToDoubleSeconds(o.episode_length));
  WriteFiguresJson(run, &j);
  j.Key("decided_by").BeginObject();
  for (const auto& [p, n] : remote.policies()) j.Field(p, n);
  j.EndObject();
  j.Key("model_versions").BeginObject();
  for (const auto& [v, n] : remote.versions()) j.Field(std::to_string(v), n);
  j.EndObject();
  j.Key("separation").BeginObject();
  j.Field("radius_m", separation.radius_m);
  j.Field("half_height_m", separation.half_height_m);
  j.Field("lookahead_s", separation.lookahead_s);
  j.EndObject();
  j.Field("requests", remote.requests());
  j.Key("rpc_latency_ms").BeginObject();
  j.Field("p50", remote.latency().QuantileMs(0.5));
  j.Field("p99", remote.latency().QuantileMs(0.99));
  j.Field("max", remote.latency().max_ns() * 1e-6);
  j.EndObject();
  j.Field("graph_mismatch_decisions", remote.graph_mismatches());
  if (o.city) {
    j.Field("city", true);
    j.Field("duration_s", absl::ToDoubleSeconds(o.city_duration));
    j.Field("side_m", set.city.side_m);
    j.Field("density_per_km2", set.agents / (set.city.side_m * set.city.side_m * 1e-6));
    j.Field("city_routes", set.city.max_legs > 0);
    j.Key("service").BeginObject();
    WriteFiguresJson(run, &j);
    j.EndObject();
    j.Key("unmitigated").BeginObject();
    WriteFiguresJson(*baseline, &j);
    j.EndObject();
  }
  j.EndObject();
  return j.str();
}

}  // namespace

const cli::FlagTable<FlyCommandOptions>& FlyFlags() {
  static const auto* table = new cli::FlagTable<FlyO>(MakeFlyFlags());
  return *table;
}

int RunFlyCommand(const FlyCommandOptions& o, std::ostream& out, std::ostream& err) {
  std::ostream* progress = o.quiet ? nullptr : &err;
  absl::StatusOr<FlySet> set = o.city ? CityTraffic(o, SeparationParams{}) : EvalTraffic(o);
  if (!set.ok()) {
    // A generated set the rule refuses is a matter of the flags alone.
    if (o.scenarios_path.empty() && absl::IsInvalidArgument(set.status())) {
      return FlyFlags().UsageError(set.status().message(), err);
    }
    return Fail(err, set.status());
  }

  auto channel = MakeChannel(o.target, o.tls);
  if (!channel.ok()) return Fail(err, channel.status());
  if (auto s = WaitConnected({*channel}, o.target, absl::ToDoubleSeconds(o.connect_timeout));
      !s.ok()) {
    return Fail(err, s);
  }
  RemoteOptions remote_options;
  const ShieldedPolicy asked = SplitShieldSuffix(o.policy);
  remote_options.policy = asked.policy;
  remote_options.shield = asked.shield;
  remote_options.resume = o.resume ? v1::RESUME_MODE_ON : v1::RESUME_MODE_OFF;
  remote_options.deadline_s = absl::ToDoubleSeconds(o.deadline);
  RemoteDecider remote(*channel, remote_options);
  auto separation = remote.ProbeSeparation(set->initial.front());
  if (!separation.ok()) {
    // The probe is the first episode's first snapshot: its refusal names it as later ones do.
    const absl::Status& s = separation.status();
    return Fail(err, absl::IsInvalidArgument(s)
                         ? absl::Status(s.code(), absl::StrCat("episode 0: ", s.message()))
                         : s);
  }
  if (o.city && (separation->radius_m != set->city.radius_m ||
                 separation->half_height_m != set->city.half_height_m)) {
    // The service's model keeps another standard: start apart by that one.
    set = CityTraffic(o, *separation);
    if (!set.ok()) return FlyFlags().UsageError(set.status().message(), err);
  }

  EpisodeLoopOptions loop;
  loop.sim.separation = *separation;
  loop.sim.episode_length_s = absl::ToDoubleSeconds(o.city ? o.city_duration : o.episode_length);
  loop.keep_traces = !o.svg_dir.empty();
  loop.progress = progress;
  loop.label = absl::StrCat("service:", asked.policy.empty() ? "active" : "", o.policy);
  if (progress) {
    *progress << absl::StrFormat(
        "flying %d %s episodes of %d UAVs through %s (R %.0f m, half-height %.0f m, look-ahead "
        "%.0f s)\n",
        set->initial.size(), set->source, set->agents, o.target, separation->radius_m,
        separation->half_height_m, separation->lookahead_s);
  }
  auto run =
      FlyEpisodes(set->initial, remote.AsDecideFn(), loop, [&remote] { return remote.status(); });
  if (!run.ok()) return Fail(err, run.status());
  // Actions beyond the paper's three are known only from the advisories that named them.
  if (const std::vector<std::string> names = remote.ActionNames(); names.size() > 3) {
    std::vector<EpisodeStats> stats;
    for (const EpisodeResult& e : run->episodes) stats.push_back(e.stats);
    run->summary = Summarize(stats, names);
  }
  if (remote.policies().size() == 1) {
    run->label = absl::StrCat("service:", remote.policies().begin()->first);
  }
  std::optional<FlyRun> baseline;
  if (o.city) {
    auto b = FlyUnmitigated(*set, loop);
    if (!b.ok()) return Fail(err, b.status());
    baseline = *std::move(b);
  }
  const FlyRun* baseline_run = baseline ? &*baseline : nullptr;

  PrintFly(*run, baseline_run, remote, *set, o.city, out);
  if (loop.keep_traces) {
    if (auto s = WriteFlySvgs(o, *set, *run, loop, remote.ActionNames(), progress); !s.ok()) return Fail(err, s);
  }
  if (!o.json_path.empty()) {
    const std::string json = FlyJson(o, *set, *run, baseline_run, remote, loop.sim.separation);
    if (auto s = io::WriteTextFile(o.json_path, json); !s.ok()) return Fail(err, s);
  }
  return kExitOk;
}

int FlyCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  return cli::Main(FlyFlags(), argc, argv, 1, out, err, RunFlyCommand);
}

// ----------------------------------------------------------------------------- scenarios
namespace {

struct ScenariosOptions {
  int agents = 4;
  int count = 100;
  uint64_t seed = 1;
  int non_cooperative = 0;
  std::string out_path;
  bool city = false;
  bool city_routes = false;
  int city_uavs = 1000;  // fly's
  double city_side_m = 0.0;
};

const cli::FlagTable<ScenariosOptions>& ScenariosFlags() {
  using S = ScenariosOptions;
  static const auto* table = [] {
    auto* t = new cli::FlagTable<S>(
        "uavcr-sim scenarios",
        "uavcr-sim scenarios: writes generated evaluation scenarios as a scenario file.");
    t->Int("agents", "K", "UAVs per scenario", &S::agents)
        .Int("count", "E", "scenarios", &S::count)
        .Int("seed", "S", "scenario i is GenerateScenario(.., ScenarioSeed(kEval, seed, i))",
             &S::seed)
        .Int("non-cooperative", "K", "of the agents, this many are non-cooperative",
             &S::non_cooperative)
        .String("out", "FILE", "scenario file to write (JSON of uavcr.v1.ScenarioSet); required",
                &S::out_path)
        .Switch("city",
                "the dense city mix of `fly --city` instead of Algorithm 1 (run i is fly's)",
                &S::city)
        .Switch("city-routes", "with --city: routes of 2 to 5 legs (fly's --city-routes)",
                &S::city_routes)
        .Int("uavs", "N", "with --city: UAVs per scenario", &S::city_uavs, {.lo = 2})
        .Double("city-side", "METRES", "with --city: side of the square (0 = default density)",
                &S::city_side_m)
        .Finally([](const cli::ParseContext& context, S& o) -> absl::Status {
          if (o.out_path.empty()) return absl::InvalidArgumentError("--out is required");
          for (const char* flag : {"city-routes", "uavs", "city-side"}) {
            if (!o.city && context.given.count(flag) > 0) {
              return absl::InvalidArgumentError(absl::StrCat("--", flag, " needs --city"));
            }
          }
          for (const char* flag : {"agents", "non-cooperative"}) {
            if (o.city && context.given.count(flag) > 0) {
              return absl::InvalidArgumentError(
                  absl::StrCat("--", flag, " does not apply with --city (use --uavs)"));
            }
          }
          return absl::OkStatus();
        });
    return t;
  }();
  return *table;
}

int RunCityScenarios(const ScenariosOptions& o, std::ostream& out, std::ostream& err) {
  const CityParams city = CityMix(o.city_uavs, o.city_side_m, o.city_routes, SeparationParams{});
  std::vector<Scenario> scenarios;
  for (int i = 0; i < o.count; ++i) {
    absl::StatusOr<Traffic> run = CityRun(city, o.seed, i, o.city_side_m);
    if (!run.ok()) return ScenariosFlags().UsageError(run.status().message(), err);
    Scenario s;
    s.name = CityRunName(o.seed, i);
    s.seed = ScenarioSeed(SeedDomain::kEval, o.seed, static_cast<uint64_t>(i));
    s.traffic = *std::move(run);
    scenarios.push_back(std::move(s));
  }
  if (auto s = io::WriteScenarioFile(o.out_path, scenarios); !s.ok()) return Fail(err, s);
  const double km2 = city.side_m * city.side_m * 1e-6;
  out << absl::StrFormat(
      "wrote %d city scenarios of %d UAVs over %.1f km2 (%.2f per km2)%s, "
      "seed %d, to %s\n",
      scenarios.size(), o.city_uavs, km2, o.city_uavs / km2,
      o.city_routes ? ", routes of 2-5 legs" : "", o.seed, o.out_path);
  return kExitOk;
}

int RunScenarios(const ScenariosOptions& o, std::ostream& out, std::ostream& err) {
  if (o.city) return RunCityScenarios(o, out, err);
  io::EvalSetSpec spec;
  spec.agents = o.agents;
  spec.episodes = o.count;
  spec.seed = o.seed;
  spec.non_cooperative = o.non_cooperative;
  spec.episodes_flag = "count";
  auto set = io::MakeEvalSet(spec);
  if (!set.ok()) {
    if (absl::IsInvalidArgument(set.status())) {
      return ScenariosFlags().UsageError(set.status().message(), err);
    }
    return Fail(err, set.status());
  }
  if (auto s = io::WriteScenarioFile(o.out_path, set->scenarios); !s.ok()) return Fail(err, s);
  out << "wrote " << set->scenarios.size() << " scenarios of " << o.agents << " UAVs (seed "
      << o.seed << ") to " << o.out_path << "\n";
  return kExitOk;
}

}  // namespace

int ScenariosCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  return cli::Main(ScenariosFlags(), argc, argv, 1, out, err, RunScenarios);
}

// ----------------------------------------------------------------------------------- scn
namespace {

struct ScnExportCommandOptions {
  std::string scenarios_path;
  std::string out_dir;
  bool no_asas = false;
  ScnExportOptions scn;
};

const cli::FlagTable<ScnExportCommandOptions>& ScnExportFlags() {
  using E = ScnExportCommandOptions;
  static const auto* table = [] {
    auto* t = new cli::FlagTable<E>(
        "uavcr-sim scn export",
        "uavcr-sim scn export: a scenario file as BlueSky .scn files, one a scenario.");
    t->String("scenarios", "FILE", "scenario file to export; required", &E::scenarios_path)
        .String("out", "DIR", "directory for the .scn files; required", &E::out_dir)
        .String("type", "TYPE", "BlueSky aircraft type of every CRE",
                [](E& o) -> std::string& { return o.scn.aircraft_type; })
        .String("reso", "METHOD", "add a RESO line with this method (e.g. MVP)",
                [](E& o) -> std::string& { return o.scn.reso; })
        .DefaultMeans("(no RESO line)")
        .Switch("no-asas", "leave out the ASAS ON / ZONER / ZONEDH / DTLOOK lines", &E::no_asas)
        .Double("radius", "METRES", "ZONER: protected radius, m",
                [](E& o) -> double& { return o.scn.separation.radius_m; })
        .Double("half-height", "METRES", "ZONEDH: vertical threshold, m",
                [](E& o) -> double& { return o.scn.separation.half_height_m; })
        .Double("lookahead", "SECONDS", "DTLOOK: look-ahead, s",
                [](E& o) -> double& { return o.scn.separation.lookahead_s; })
        .Finally([](const cli::ParseContext&, E& o) -> absl::Status {
          if (o.scenarios_path.empty() || o.out_dir.empty()) {
            return absl::InvalidArgumentError("--scenarios and --out are required");
          }
          o.scn.asas = !o.no_asas;
          return absl::OkStatus();
        });
    return t;
  }();
  return *table;
}

int RunScnExport(const ScnExportCommandOptions& o, std::ostream& out, std::ostream& err) {
  auto scenarios = io::ReadScenarioFile(o.scenarios_path);
  if (!scenarios.ok()) return Fail(err, scenarios.status());
  std::vector<std::pair<std::string, std::string>> files;
  for (size_t i = 0; i < scenarios->size(); ++i) {
    auto scn = ScenarioToScn((*scenarios)[i], o.scn);
    if (!scn.ok()) {
      return Fail(err, absl::Status(scn.status().code(),
                                    absl::StrCat(o.scenarios_path, ": ", scn.status().message())));
    }
    files.emplace_back(absl::StrFormat("scenario_%04d.scn", i), *std::move(scn));
  }
  if (auto s = io::WriteTextFiles(o.out_dir, files); !s.ok()) return Fail(err, s);
  out << "wrote " << scenarios->size() << " .scn files to " << o.out_dir << "\n";
  return kExitOk;
}

struct ScnImportOptions {
  std::vector<std::string> files;
  std::string out_path;
};

const cli::FlagTable<ScnImportOptions>& ScnImportFlags() {
  using I = ScnImportOptions;
  static const auto* table = [] {
    auto* t = new cli::FlagTable<I>(
        "uavcr-sim scn import",
        "uavcr-sim scn import: BlueSky .scn files as scenarios (printed, and with --out a "
        "scenario file).");
    t->String("out", "FILE", "write the imported scenarios as a scenario file (JSON)", &I::out_path)
        .Positionals("FILE.scn...", "the BlueSky scenario files", &I::files)
        .Finally([](const cli::ParseContext&, I& o) -> absl::Status {
          if (o.files.empty()) return absl::InvalidArgumentError("name one or more .scn files");
          return absl::OkStatus();
        });
    return t;
  }();
  return *table;
}

void PrintImported(const std::string& file, const ScnImport& imported, std::ostream& out) {
  const Traffic& t = imported.scenario.traffic;
  out << absl::StrFormat(
      "%s: %d UAVs, origin %.6f, %.6f%s\n", file, t.size(), t.origin.lat_deg, t.origin.lon_deg,
      imported.scenario.name.empty() ? "" : "  \"" + imported.scenario.name + "\"");
  for (const UavState& u : t.uavs) {
    out << absl::StrFormat(
        "  %-10s east %9.2f m  north %9.2f m  alt %7.2f m  track %7.3f deg  %6.3f m/s%s\n", u.id,
        u.east_m, u.north_m, u.alt_m, u.track_deg, u.speed_mps,
        u.cooperative ? "" : "  non-cooperative");
  }
  for (const std::string& line : imported.ignored) out << "  ignored " << line << "\n";
}

int RunScnImport(const ScnImportOptions& o, std::ostream& out, std::ostream& err) {
  std::vector<Scenario> scenarios;
  for (const std::string& file : o.files) {
    auto text = io::ReadTextFile(file);
    if (!text.ok()) return Fail(err, text.status());
    auto imported = ScenarioFromScn(*text, file);
    if (!imported.ok()) return Fail(err, imported.status());
    PrintImported(file, *imported, out);
    if (imported->scenario.name.empty()) imported->scenario.name = file;
    scenarios.push_back(std::move(imported->scenario));
  }
  if (!o.out_path.empty()) {
    if (auto s = io::WriteScenarioFile(o.out_path, scenarios); !s.ok()) return Fail(err, s);
    out << "wrote " << scenarios.size() << " scenarios to " << o.out_path << "\n";
  }
  return kExitOk;
}

constexpr char kScnUsage[] =
    "usage: uavcr-sim scn export --scenarios FILE --out DIR [--type M600] [--reso MVP] "
    "[--no-asas]\n"
    "       uavcr-sim scn import FILE.scn... [--out FILE.json]\n";

}  // namespace

int ScnCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  return cli::Dispatch("uavcr-sim scn", kScnUsage,
                       {{"export",
                         [](int c, const char* const* v, std::ostream& out, std::ostream& err) {
                           return cli::Main(ScnExportFlags(), c, v, 1, out, err, RunScnExport);
                         }},
                        {"import",
                         [](int c, const char* const* v, std::ostream& out, std::ostream& err) {
                           return cli::Main(ScnImportFlags(), c, v, 1, out, err, RunScnImport);
                         }}},
                       argc, argv, out, err);
}

// ---------------------------------------------------------------------------------- main
namespace {

constexpr char kSimUsage[] =
    "uavcr-sim: simulated traffic for the uavcr resolution-advisory service\n\n"
    "usage:\n"
    "  uavcr-sim load --target HOST:PORT --method advisories|stream|detect|health --uavs N\n"
    "                 [--concurrency C] [--connections K] [--rps R] [--duration 10s]\n"
    "                 [--warmup 1s] [--deadline 5s] [--json FILE] [--compare-health]\n"
    "                 [--city] [--shield on|off] [--compare-shield]\n"
    "                 [--swap-every 2s --admin HOST:PORT [--admin-token-file F]] [--tls-ca F ...]\n"
    "  uavcr-sim fly --target HOST:PORT --agents K --episodes E --seed S [--json FILE]\n"
    "                [--policy P] [--non-cooperative K] [--svg DIR] [--scenarios FILE]\n"
    "                [--resume on|off] [--episode-length 60s]\n"
    "                [--city [--city-routes] --uavs N --duration 120s]\n"
    "  uavcr-sim scenarios --agents K --count E --seed S --out FILE\n"
    "                      | --city [--city-routes] --uavs N --count E --seed S --out FILE\n"
    "  uavcr-sim scn export --scenarios FILE --out DIR | scn import FILE.scn [--out FILE]\n"
    "  uavcr-sim health --target HOST:PORT [--wait 30s]   exit 0 once the service is SERVING\n"
    "  uavcr-sim admin status|list|load|activate|rollback --admin HOST:PORT\n"
    "                 [--admin-token-file F] [--name N --version V] [--json]\n\n"
    "`uavcr-sim <command> --help` lists the flags of a command, each with its environment\n"
    "variable (UAVCR_SIM_<COMMAND>_<FLAG>).\n";

}  // namespace

int SimMain(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  return cli::Dispatch("uavcr-sim", kSimUsage,
                       {{"load", LoadCommand},
                        {"fly", FlyCommand},
                        {"scenarios", ScenariosCommand},
                        {"scn", ScnCommand},
                        {"health", HealthCommand},
                        {"admin", AdminCommand}},
                       argc, argv, out, err);
}

}  // namespace uavcr::sim
