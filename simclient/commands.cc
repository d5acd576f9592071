#include "simclient/commands.h"

#include <algorithm>
#include <iostream>
#include <memory>
#include <optional>
#include <thread>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/city.h"
#include "cli/flags.h"
#include "io/eval_set.h"
#include "io/scenario_file.h"
#include "io/text_file.h"
#include "report/episode_svg.h"
#include "core/mvp.h"
#include "simclient/bluesky_scn.h"
#include "simclient/channels.h"
#include "simclient/fly.h"
#include "simclient/load_test.h"
#include "simclient/request_pool.h"
#include "simclient/swap_drill.h"

namespace uavcr::sim {
namespace {

constexpr int kOk = 0;
constexpr int kFailed = 1;
constexpr int kUsage = 2;

int Fail(std::ostream& err, const absl::Status& status) {
  err << "uavcr-sim: " << status.message() << "\n";
  return kFailed;
}

int Help(std::ostream& out, const std::string& command, const cli::Flags& flags) {
  out << "uavcr-sim " << command << " flags:\n" << flags.Help();
  return kOk;
}

int Usage(std::ostream& err, const std::string& command, const cli::Flags& flags,
          const absl::Status& status) {
  err << "uavcr-sim " << command << ": " << status.message() << "\n\nFlags:\n" << flags.Help();
  return kUsage;
}

// Reads the typed flags named in `ints` / `doubles`, stopping at the first malformed one.
struct FlagReader {
  const cli::Flags& flags;
  absl::Status status;
  long long Int(const std::string& name) {
    long long v = 0;
    if (status.ok()) status = flags.Int(name, &v);
    return v;
  }
  double Double(const std::string& name) {
    double v = 0;
    if (status.ok()) status = flags.Double(name, &v);
    return v;
  }
};

std::string MachineLine() {
  return absl::StrCat(std::thread::hardware_concurrency(), " hardware threads");
}

}  // namespace

// ---------------------------------------------------------------------------------- load
int LoadCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  cli::Flags flags;
  flags.Define("target", "127.0.0.1:50051", "HOST:PORT of the advisory service");
  flags.Define("method", "advisories", "advisories | stream | detect | health");
  flags.Define("uavs", "4", "UAVs per snapshot (generator up to 12, city mix above)");
  flags.DefineSwitch("city", "snapshots from the dense city mix whatever --uavs");
  flags.Define("city-side", "0", "side of the city square, m (0 = default density)");
  flags.Define("pool", "0", "distinct pre-generated requests (0 = 256, city 8)");
  flags.Define("seed", "1", "seed of the generated snapshots");
  flags.Define("policy", "", "RequestOptions.policy (\"\" = the active model; mvp, none, ...)");
  flags.DefineSwitch("omit-graph", "ask for advisories only (RequestOptions.omit_graph)");
  flags.Define("invalid-every", "0",
               "every n-th pool request is invalid on purpose (negative speed)");
  flags.Define("concurrency", "8", "requests in flight (closed loop); cap in open loop");
  flags.Define("connections", "1", "gRPC connections (channels with distinct arguments)");
  flags.Define("rps", "0", "open loop at this rate, requests/s (0 = closed loop)");
  flags.Define("duration", "10", "measured seconds");
  flags.Define("warmup", "1", "seconds of warm-up before the measurement");
  flags.Define("deadline", "5000", "per-request deadline, ms (0 = none)");
  flags.Define("json", "", "write the report as JSON to this file");
  flags.DefineSwitch("compare-health",
                     "also measure --method health (the ceiling) and report the ratio");
  flags.Define("compare-rounds", "5",
               "with --compare-health: alternate this many rounds of health and the method, "
               "duration/N each, so that the machine's noise hits both alike");
  flags.Define("swap-every", "0",
               "hot-swap drill: activate the next model version every S seconds");
  flags.Define("admin", "", "HOST:PORT of the ModelAdmin service (swap drill)");
  flags.Define("admin-token-file", "", "file holding the admin bearer token");
  flags.Define("model-name", "", "swap drill: only versions of this model");
  flags.DefineSwitch("fail-on-errors",
                     "exit 1 when a request failed (other than the invalid ones)");
  flags.DefineSwitch("quiet", "no per-second progress");
  flags.Define("connect-timeout", "10", "seconds to wait for the connections");
  DefineTls(&flags);
  DefineTls(&flags, "admin-tls");
  if (auto s = flags.Parse(argc, argv, 1); !s.ok()) return Usage(err, "load", flags, s);
  if (flags.help()) return Help(out, "load", flags);

  FlagReader rd{flags, absl::OkStatus()};
  PoolOptions pool_options;
  pool_options.uavs = static_cast<int>(rd.Int("uavs"));
  pool_options.city = flags.Switch("city");
  pool_options.city_side_m = rd.Double("city-side");
  pool_options.size = static_cast<int>(rd.Int("pool"));
  pool_options.seed = static_cast<uint64_t>(rd.Int("seed"));
  pool_options.policy = flags.Str("policy");
  pool_options.omit_graph = flags.Switch("omit-graph");
  pool_options.invalid_every = static_cast<int>(rd.Int("invalid-every"));
  LoadOptions load;
  load.concurrency = static_cast<int>(rd.Int("concurrency"));
  const int connections = static_cast<int>(rd.Int("connections"));
  load.rps = rd.Double("rps");
  load.duration_s = rd.Double("duration");
  load.warmup_s = rd.Double("warmup");
  load.deadline_ms = rd.Double("deadline");
  const double swap_every = rd.Double("swap-every");
  const int rounds_flag = static_cast<int>(rd.Int("compare-rounds"));
  const double connect_timeout = rd.Double("connect-timeout");
  if (!rd.status.ok()) return Usage(err, "load", flags, rd.status);
  const auto method = ParseMethod(flags.Str("method"));
  if (!method) {
    return Usage(
        err, "load", flags,
        absl::InvalidArgumentError(absl::StrCat("--method=", flags.Str("method"),
                                                " is not advisories, stream, detect or health")));
  }
  if (rounds_flag < 1) {
    return Usage(err, "load", flags, absl::InvalidArgumentError("--compare-rounds must be >= 1"));
  }
  if (swap_every > 0 && flags.Str("admin").empty()) {
    return Usage(err, "load", flags,
                 absl::InvalidArgumentError("--swap-every needs --admin HOST:PORT"));
  }
  if (!flags.Switch("quiet")) load.progress = &err;

  const std::string target = flags.Str("target");
  auto channels = MakeChannels(target, connections, TlsOptions(flags));
  if (!channels.ok()) return Fail(err, channels.status());
  if (auto s = WaitConnected(*channels, target, connect_timeout); !s.ok()) return Fail(err, s);

  const bool compare = flags.Switch("compare-health") && *method != LoadMethod::kHealth;
  std::optional<RequestPool> health_pool;
  if (compare) {
    auto hp = BuildRequestPool(LoadMethod::kHealth, pool_options);
    if (!hp.ok()) return Fail(err, hp.status());
    health_pool = *std::move(hp);
  }
  auto pool = BuildRequestPool(*method, pool_options);
  if (!pool.ok()) return Fail(err, pool.status());
  err << absl::StrFormat("== %s: %d requests pre-generated (%s, %d UAVs, %.1f kB)\n",
                         MethodName(*method), pool->requests.size(), pool->source,
                         pool->uavs_per_request, pool->total_bytes / 1024.0);

  std::unique_ptr<SwapDrill> drill;
  if (swap_every > 0) {
    SwapDrillOptions drill_options;
    drill_options.every_s = swap_every;
    drill_options.model_name = flags.Str("model-name");
    drill_options.log = &err;
    if (!flags.Str("admin-token-file").empty()) {
      auto token = ReadToken(flags.Str("admin-token-file"));
      if (!token.ok()) return Fail(err, token.status());
      drill_options.token = *token;
    }
    auto admin = MakeChannel(flags.Str("admin"), TlsOptions(flags, "admin-tls"));
    if (!admin.ok()) return Fail(err, admin.status());
    drill = std::make_unique<SwapDrill>(*admin, drill_options);
    load.parse_responses = true;
    if (auto s = drill->Start(); !s.ok()) return Fail(err, s);
  }
  // Health and the method alternate in rounds of equal length: on a shared machine the
  // throughput drifts by tens of per cent within a minute, and a ratio of two runs taken one
  // after the other would measure the drift.
  const int rounds = compare ? rounds_flag : 1;
  LoadReport health;
  LoadReport total;
  std::vector<double> round_ratios;
  absl::Status run_status;
  for (int r = 0; r < rounds && run_status.ok(); ++r) {
    LoadOptions o = load;
    o.duration_s = load.duration_s / rounds;
    // Later rounds reuse warm connections: a short settling time is enough.
    if (r > 0) o.warmup_s = std::min(load.warmup_s, 0.5);
    double health_rps = 0.0;
    if (compare) {
      err << absl::StrFormat("== round %d/%d: health (the ceiling: a round trip with no work)\n",
                             r + 1, rounds);
      LoadOptions h = o;
      h.parse_responses = false;
      auto hr = RunLoad(*channels, *health_pool, h);
      if (!hr.ok()) {
        run_status = hr.status();
        break;
      }
      health_rps = hr->rps;
      MergeLoadReport(*hr, &health);
      err << absl::StrFormat("== round %d/%d: %s\n", r + 1, rounds, MethodName(*method));
    }
    auto mr = RunLoad(*channels, *pool, o);
    if (!mr.ok()) {
      run_status = mr.status();
      break;
    }
    if (compare) round_ratios.push_back(health_rps > 0 ? mr->rps / health_rps : 0.0);
    MergeLoadReport(*mr, &total);
  }
  if (drill) {
    drill->Stop();
    if (auto s = drill->ResumeFollowingLatest(); !s.ok())
      err << "uavcr-sim: " << s.message() << "\n";
  }
  if (!run_status.ok()) return Fail(err, run_status);
  const LoadReport* report = &total;

  if (compare) out << "== health\n" << FormatLoadReport(health) << "\n";
  out << "== " << report->method << "\n" << FormatLoadReport(*report);
  double ratio = 0.0;
  if (compare) {
    ratio = health.rps > 0 ? report->rps / health.rps : 0.0;
    out << absl::StrFormat("\n%s / health throughput at concurrency %d: %.1f / %.1f = %.3f",
                           report->method, load.concurrency, report->rps, health.rps, ratio);
    if (rounds > 1) {
      const auto [lo, hi] = std::minmax_element(round_ratios.begin(), round_ratios.end());
      out << absl::StrFormat(" (%d alternating rounds; per round %.3f to %.3f)", rounds, *lo, *hi);
    }
    out << "\n";
  }
  SwapDrillReport swap;
  if (drill) {
    swap = drill->report();
    out << absl::StrFormat(
        "\nhot-swap drill: %d swaps done, %d swap failures, %d failed requests\n", swap.swaps,
        swap.failures, report->errors - report->invalid_sent);
  }

  if (!flags.Str("json").empty()) {
    uavcr::report::JsonWriter j;  // qualified: `report` is a local here
    j.BeginObject();
    WriteLoadReportFields(*report, &j);
    j.Field("target", target);
    j.Field("machine", MachineLine());
    if (compare) {
      j.Key("health");
      WriteLoadReportJson(health, &j);
      j.Field("ratio_to_health", ratio);
      j.Field("compare_rounds", rounds);
      j.Key("ratio_per_round").BeginArray();
      for (double x : round_ratios) j.Double(x);
      j.EndArray();
    }
    if (drill) {
      j.Key("swap");
      WriteSwapReportJson(swap, &j);
      j.Field("failed_requests", report->errors - report->invalid_sent);
    }
    j.EndObject();
    if (auto s = io::WriteTextFile(flags.Str("json"), j.str()); !s.ok()) return Fail(err, s);
  }
  if (flags.Switch("fail-on-errors") &&
      (report->errors > report->invalid_sent || (drill && swap.failures > 0))) {
    return kFailed;
  }
  return kOk;
}

// ----------------------------------------------------------------------------------- fly
int FlyCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  cli::Flags flags;
  flags.Define("target", "127.0.0.1:50051", "HOST:PORT of the advisory service");
  flags.Define("agents", "4", "UAVs per generated scenario");
  flags.Define("episodes", "100", "episodes (generated scenarios, or city runs)");
  flags.Define("seed", "1", "evaluation seed: episode i flies ScenarioSeed(kEval, seed, i)");
  flags.Define("non-cooperative", "0", "of the agents, this many are non-cooperative");
  flags.Define("policy", "", "RequestOptions.policy (\"\" = the active model; mvp, none, ...)");
  flags.Define("scenarios", "", "fly the scenarios of this file instead of generated ones");
  flags.Define("json", "", "write the figures as JSON to this file");
  flags.Define("svg", "", "write one SVG picture per episode into this directory");
  flags.Define("deadline", "10", "per-request deadline, s");
  flags.DefineSwitch("city", "dense city traffic through the service, against the unmitigated run");
  flags.Define("uavs", "1000", "city: UAVs");
  flags.Define("duration", "120", "city: simulated seconds per run");
  flags.Define("city-side", "0", "city: side of the square, m (0 = default density)");
  flags.DefineSwitch("quiet", "no progress lines");
  flags.Define("connect-timeout", "10", "seconds to wait for the connection");
  DefineTls(&flags);
  if (auto s = flags.Parse(argc, argv, 1); !s.ok()) return Usage(err, "fly", flags, s);
  if (flags.help()) return Help(out, "fly", flags);
  FlagReader rd{flags, absl::OkStatus()};
  int agents = static_cast<int>(rd.Int("agents"));
  const int episodes = static_cast<int>(rd.Int("episodes"));
  const uint64_t seed = static_cast<uint64_t>(rd.Int("seed"));
  const int non_coop = static_cast<int>(rd.Int("non-cooperative"));
  const double deadline_s = rd.Double("deadline");
  const int city_uavs = static_cast<int>(rd.Int("uavs"));
  const double city_duration = rd.Double("duration");
  const double city_side = rd.Double("city-side");
  const double connect_timeout = rd.Double("connect-timeout");
  if (!rd.status.ok()) return Usage(err, "fly", flags, rd.status);
  const bool city = flags.Switch("city");
  std::ostream* progress = flags.Switch("quiet") ? nullptr : &err;

  // The traffic to fly.
  std::vector<Traffic> initial;
  std::vector<std::string> names;
  std::string source = "generated";
  int reported_non_coop = non_coop;  // a file's: the most non-cooperative UAVs of a scenario
  CityParams city_params;
  if (city) {
    if (episodes < 1)
      return Usage(err, "fly", flags, absl::InvalidArgumentError("--episodes must be >= 1"));
    city_params.uavs = city_uavs;
    if (city_side > 0) {
      city_params.side_m = city_side;
    } else {
      city_params.side_m = 20000.0 * std::sqrt(city_uavs / 1000.0);
    }
    for (int i = 0; i < episodes; ++i) {
      initial.push_back(GenerateCityTraffic(
          city_params, ScenarioSeed(SeedDomain::kEval, seed, static_cast<uint64_t>(i))));
      names.push_back(absl::StrCat("city seed ", seed, " run ", i));
    }
    agents = city_uavs;
    source = "city";
  } else {
    io::EvalSetSpec spec;
    spec.agents = agents;
    spec.episodes = episodes;
    spec.seed = seed;
    spec.non_cooperative = non_coop;
    spec.scenarios_file = flags.Str("scenarios");
    auto set = io::MakeEvalSet(spec);
    if (!set.ok()) {
      if (spec.scenarios_file.empty() && absl::IsInvalidArgument(set.status())) {
        return Usage(err, "fly", flags, set.status());
      }
      return Fail(err, set.status());
    }
    if (!spec.scenarios_file.empty()) {
      for (const char* ignored : {"agents", "non-cooperative", "seed"}) {
        if (flags.IsSet(ignored))
          err << "uavcr-sim fly: --" << ignored << " is ignored with --scenarios\n";
      }
    }
    for (Scenario& s : set->scenarios) {
      names.push_back(s.name);
      initial.push_back(std::move(s.traffic));
    }
    agents = set->agents;
    reported_non_coop = set->non_cooperative;
    source = set->source;
  }

  const std::string target = flags.Str("target");
  auto channel = MakeChannel(target, TlsOptions(flags));
  if (!channel.ok()) return Fail(err, channel.status());
  if (auto s = WaitConnected({*channel}, target, connect_timeout); !s.ok()) return Fail(err, s);
  RemoteOptions remote_options;
  remote_options.policy = flags.Str("policy");
  remote_options.deadline_s = deadline_s;
  RemoteDecider remote(*channel, remote_options);
  auto separation = remote.ProbeSeparation(initial.front());
  if (!separation.ok()) return Fail(err, separation.status());

  EpisodeLoopOptions loop;
  loop.sim.separation = *separation;
  if (city) loop.sim.episode_length_s = city_duration;
  loop.keep_traces = !flags.Str("svg").empty();
  loop.progress = progress;
  loop.label =
      absl::StrCat("service:", remote_options.policy.empty() ? "active" : remote_options.policy);
  if (progress) {
    *progress << absl::StrFormat(
        "flying %d %s episodes of %d UAVs through %s (R %.0f m, half-height %.0f m, look-ahead "
        "%.0f s)\n",
        initial.size(), source, agents, target, separation->radius_m, separation->half_height_m,
        separation->lookahead_s);
  }
  auto run = FlyEpisodes(initial, remote.AsDecideFn(), loop, [&remote] { return remote.status(); });
  if (!run.ok()) return Fail(err, run.status());
  if (remote.policies().size() == 1) {
    run->label = absl::StrCat("service:", remote.policies().begin()->first);
  }

  std::optional<FlyRun> baseline;
  if (city) {
    const NonePolicy none;
    EpisodeLoopOptions local = loop;
    local.label = "local:none";
    local.keep_traces = false;
    auto b = FlyEpisodes(
        initial, [&none](const ConflictGraph& g, const Traffic& t) { return none.Decide(g, t); },
        local);
    if (!b.ok()) return Fail(err, b.status());
    baseline = *std::move(b);
  }

  std::vector<const FlyRun*> rows{&*run};
  if (baseline) rows.push_back(&*baseline);
  out << FormatFlyTable(rows, agents, city);
  out << absl::StrFormat("requests %d  rpc latency ms p50 %.3f p99 %.3f max %.3f",
                         remote.requests(), remote.latency().QuantileMs(0.5),
                         remote.latency().QuantileMs(0.99), remote.latency().max_ns() * 1e-6);
  if (remote.graph_mismatches() > 0) {
    out << absl::StrFormat(
        "  WARNING: %d decisions where the service's conflicts differ from the local graph",
        remote.graph_mismatches());
  }
  out << "\n";

  if (loop.keep_traces) {
    report::EpisodeSvgOptions svg;
    svg.notes.push_back(absl::StrCat("flown through ", target, " by ", run->label));
    svg.separation = loop.sim.separation;
    svg.episode_length_s = loop.sim.episode_length_s;
    svg.label_ids = agents <= 40;
    if (city) svg.width_px = 1600;
    if (auto s = io::WriteTextFiles(flags.Str("svg"),
                                    report::RenderEpisodeSvgs(run->episodes, names, svg));
        !s.ok()) {
      return Fail(err, s);
    }
    if (progress)
      *progress << "wrote " << run->episodes.size() << " SVG files to " << flags.Str("svg") << "\n";
  }

  if (!flags.Str("json").empty()) {
    report::JsonWriter j;
    j.BeginObject();
    j.Field("agents", agents);
    j.Field("seed", static_cast<int64_t>(seed));
    j.Field("non_cooperative", city ? 0 : reported_non_coop);
    j.Field("target", target);
    j.Field("policy", remote_options.policy);
    j.Field("scenarios", source);
    WriteFiguresJson(*run, &j);
    j.Key("decided_by").BeginObject();
    for (const auto& [p, n] : remote.policies()) j.Field(p, n);
    j.EndObject();
    j.Key("model_versions").BeginObject();
    for (const auto& [v, n] : remote.versions()) j.Field(std::to_string(v), n);
    j.EndObject();
    j.Key("separation").BeginObject();
    j.Field("radius_m", loop.sim.separation.radius_m);
    j.Field("half_height_m", loop.sim.separation.half_height_m);
    j.Field("lookahead_s", loop.sim.separation.lookahead_s);
    j.EndObject();
    j.Field("requests", remote.requests());
    j.Key("rpc_latency_ms").BeginObject();
    j.Field("p50", remote.latency().QuantileMs(0.5));
    j.Field("p99", remote.latency().QuantileMs(0.99));
    j.Field("max", remote.latency().max_ns() * 1e-6);
    j.EndObject();
    j.Field("graph_mismatch_decisions", remote.graph_mismatches());
    if (city) {
      j.Field("city", true);
      j.Field("duration_s", city_duration);
      j.Field("side_m", city_params.side_m);
      j.Key("service").BeginObject();
      WriteFiguresJson(*run, &j);
      j.EndObject();
      j.Key("unmitigated").BeginObject();
      WriteFiguresJson(*baseline, &j);
      j.EndObject();
    }
    j.EndObject();
    if (auto s = io::WriteTextFile(flags.Str("json"), j.str()); !s.ok()) return Fail(err, s);
  }
  return kOk;
}

// ----------------------------------------------------------------------------- scenarios
int ScenariosCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  cli::Flags flags;
  flags.Define("agents", "4", "UAVs per scenario");
  flags.Define("count", "100", "scenarios");
  flags.Define("seed", "1", "scenario i is GenerateScenario(.., ScenarioSeed(kEval, seed, i))");
  flags.Define("non-cooperative", "0", "of the agents, this many are non-cooperative");
  flags.Define("out", "", "scenario file to write (JSON of uavcr.v1.ScenarioSet)");
  if (auto s = flags.Parse(argc, argv, 1); !s.ok()) return Usage(err, "scenarios", flags, s);
  if (flags.help()) return Help(out, "scenarios", flags);
  FlagReader rd{flags, absl::OkStatus()};
  const int agents = static_cast<int>(rd.Int("agents"));
  const int count = static_cast<int>(rd.Int("count"));
  const uint64_t seed = static_cast<uint64_t>(rd.Int("seed"));
  const int non_coop = static_cast<int>(rd.Int("non-cooperative"));
  if (!rd.status.ok()) return Usage(err, "scenarios", flags, rd.status);
  if (flags.Str("out").empty())
    return Usage(err, "scenarios", flags, absl::InvalidArgumentError("--out is required"));
  io::EvalSetSpec spec;
  spec.agents = agents;
  spec.episodes = count;
  spec.seed = seed;
  spec.non_cooperative = non_coop;
  spec.episodes_flag = "count";
  auto set = io::MakeEvalSet(spec);
  if (!set.ok()) {
    if (absl::IsInvalidArgument(set.status())) return Usage(err, "scenarios", flags, set.status());
    return Fail(err, set.status());
  }
  if (auto s = io::WriteScenarioFile(flags.Str("out"), set->scenarios); !s.ok())
    return Fail(err, s);
  out << "wrote " << set->scenarios.size() << " scenarios of " << agents << " UAVs (seed " << seed
      << ") to " << flags.Str("out") << "\n";
  return kOk;
}

// ----------------------------------------------------------------------------------- scn
int ScnCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  const std::string verb = argc >= 2 ? argv[1] : "";
  cli::Flags flags;
  if (verb == "export") {
    flags.Define("scenarios", "", "scenario file to export");
    flags.Define("out", "", "directory for the .scn files");
    flags.Define("type", "M600", "BlueSky aircraft type of every CRE");
    flags.Define("reso", "", "add a RESO line with this method (e.g. MVP)");
    flags.DefineSwitch("no-asas", "leave out the ASAS ON / ZONER / ZONEDH / DTLOOK lines");
    flags.Define("radius", "240", "ZONER: protected radius, m");
    flags.Define("half-height", "30", "ZONEDH: vertical threshold, m");
    flags.Define("lookahead", "8", "DTLOOK: look-ahead, s");
    if (auto s = flags.Parse(argc, argv, 2); !s.ok()) return Usage(err, "scn export", flags, s);
    if (flags.help()) return Help(out, "scn export", flags);
    if (flags.Str("scenarios").empty() || flags.Str("out").empty()) {
      return Usage(err, "scn export", flags,
                   absl::InvalidArgumentError("--scenarios and --out are required"));
    }
    FlagReader rd{flags, absl::OkStatus()};
    ScnExportOptions options;
    options.aircraft_type = flags.Str("type");
    options.reso = flags.Str("reso");
    options.asas = !flags.Switch("no-asas");
    options.separation.radius_m = rd.Double("radius");
    options.separation.half_height_m = rd.Double("half-height");
    options.separation.lookahead_s = rd.Double("lookahead");
    if (!rd.status.ok()) return Usage(err, "scn export", flags, rd.status);
    auto scenarios = io::ReadScenarioFile(flags.Str("scenarios"));
    if (!scenarios.ok()) return Fail(err, scenarios.status());
    std::vector<std::pair<std::string, std::string>> files;
    for (size_t i = 0; i < scenarios->size(); ++i) {
      files.emplace_back(absl::StrFormat("scenario_%04d.scn", i),
                         ScenarioToScn((*scenarios)[i], options));
    }
    if (auto s = io::WriteTextFiles(flags.Str("out"), files); !s.ok()) return Fail(err, s);
    out << "wrote " << scenarios->size() << " .scn files to " << flags.Str("out") << "\n";
    return kOk;
  }
  if (verb == "import") {
    flags.Define("out", "", "write the imported scenarios as a scenario file (JSON)");
    std::vector<std::string> files;
    if (auto s = flags.Parse(argc, argv, 2, &files); !s.ok())
      return Usage(err, "scn import", flags, s);
    if (flags.help()) return Help(out, "scn import", flags);
    if (files.empty())
      return Usage(err, "scn import", flags,
                   absl::InvalidArgumentError("name one or more .scn files"));
    std::vector<Scenario> scenarios;
    for (const std::string& file : files) {
      auto text = io::ReadTextFile(file);
      if (!text.ok()) return Fail(err, text.status());
      auto imported = ScenarioFromScn(*text, file);
      if (!imported.ok()) return Fail(err, imported.status());
      const Traffic& t = imported->scenario.traffic;
      out << absl::StrFormat(
          "%s: %d UAVs, origin %.6f, %.6f%s\n", file, t.size(), t.origin.lat_deg, t.origin.lon_deg,
          imported->scenario.name.empty() ? "" : "  \"" + imported->scenario.name + "\"");
      for (const UavState& u : t.uavs) {
        out << absl::StrFormat(
            "  %-10s east %9.2f m  north %9.2f m  alt %7.2f m  track %7.3f deg  %6.3f m/s%s\n",
            u.id, u.east_m, u.north_m, u.alt_m, u.track_deg, u.speed_mps,
            u.cooperative ? "" : "  non-cooperative");
      }
      for (const std::string& line : imported->ignored) out << "  ignored " << line << "\n";
      if (imported->scenario.name.empty()) imported->scenario.name = file;
      scenarios.push_back(std::move(imported->scenario));
    }
    if (!flags.Str("out").empty()) {
      if (auto s = io::WriteScenarioFile(flags.Str("out"), scenarios); !s.ok())
        return Fail(err, s);
      out << "wrote " << scenarios.size() << " scenarios to " << flags.Str("out") << "\n";
    }
    return kOk;
  }
  err << "usage: uavcr-sim scn export --scenarios FILE --out DIR [--type M600] [--reso MVP] "
         "[--no-asas]\n"
         "       uavcr-sim scn import FILE.scn... [--out FILE.json]\n";
  return kUsage;
}

int SimMain(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  const std::string command = argc >= 2 ? argv[1] : "";
  if (command == "load") return LoadCommand(argc - 1, argv + 1, out, err);
  if (command == "fly") return FlyCommand(argc - 1, argv + 1, out, err);
  if (command == "scenarios") return ScenariosCommand(argc - 1, argv + 1, out, err);
  if (command == "scn") return ScnCommand(argc - 1, argv + 1, out, err);
  if (command == "health") return HealthCommand(argc - 1, argv + 1, out, err);
  if (command == "admin") return AdminCommand(argc - 1, argv + 1, out, err);
  const bool help = command == "help" || command == "--help" || command == "-h";
  (help ? out : err)
      << "uavcr-sim: simulated traffic for the uavcr resolution-advisory service\n\n"
         "  uavcr-sim load --target HOST:PORT --method advisories|stream|detect|health --uavs N\n"
         "                 [--concurrency C] [--connections K] [--rps R] [--duration S] [--warmup "
         "S]\n"
         "                 [--deadline MS] [--json FILE] [--compare-health]\n"
         "                 [--swap-every S --admin HOST:PORT [--admin-token-file F]] [--tls-ca F "
         "...]\n"
         "  uavcr-sim fly --target HOST:PORT --agents K --episodes E --seed S [--json FILE]\n"
         "                [--policy P] [--non-cooperative K] [--svg DIR] [--scenarios FILE]\n"
         "                [--city --uavs N --duration S]\n"
         "  uavcr-sim scenarios --agents K --count E --seed S --out FILE\n"
         "  uavcr-sim scn export --scenarios FILE --out DIR | scn import FILE.scn [--out FILE]\n"
         "  uavcr-sim health --target HOST:PORT [--wait S]   exit 0 once the service is SERVING\n"
         "  uavcr-sim admin status|list|load|activate|rollback --admin HOST:PORT\n"
         "                 [--admin-token-file F] [--name N --version V] [--json]\n\n"
         "`uavcr-sim <command> --help` lists the flags of a command.\n";
  return help ? kOk : kUsage;
}

}  // namespace uavcr::sim
