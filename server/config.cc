#include "server/config.h"

#include <limits>

#include "absl/strings/str_cat.h"

namespace uavcr::server {
namespace {

using Config = ServerConfig;

constexpr char kAbout[] =
    "uavcr-server: multi-UAV conflict-resolution advisories over gRPC.\n"
    "\n"
    "Services on --listen: uavcr.v1.ResolutionAdvisory (GetAdvisories, StreamAdvisories,\n"
    "DetectConflicts), grpc.health.v1.Health (\"\" and \"uavcr.v1.ResolutionAdvisory\";\n"
    "SERVING once a model or the fallback can answer) and server reflection.\n"
    "On --admin-listen: uavcr.v1.ModelAdmin. Metrics: uavcr_* on --metrics-listen.\n"
    "Logs: logfmt lines on stderr (ts=... level=... event=...).\n"
    "Exit status: 0 after a clean shutdown (SIGTERM/SIGINT), 1 when the server cannot\n"
    "start, 2 for a usage error.\n";

// A nested field of the config, for the table.
template <typename T>
auto Limit(T ValidationLimits::*field) {
  return [field](Config& c) -> T& { return c.limits.*field; };
}

absl::Status CheckConfig(const cli::ParseContext&, Config& config) {
  if (config.tls_cert.empty() != config.tls_key.empty()) {
    return absl::InvalidArgumentError("--tls-cert and --tls-key go together");
  }
  if (!config.tls_client_ca.empty() && config.tls_cert.empty()) {
    return absl::InvalidArgumentError("--tls-client-ca needs --tls-cert and --tls-key");
  }
  if (config.listen.empty()) return absl::InvalidArgumentError("--listen must not be empty");
  if (config.model_dir.empty() && config.fallback == FallbackPolicy::kUnavailable) {
    return absl::InvalidArgumentError(
        "--fallback-policy=unavailable without --model-dir would never serve; give a model "
        "root or another fallback");
  }
  return absl::OkStatus();
}

cli::FlagTable<Config> MakeTable() {
  cli::FlagTable<Config> t("uavcr-server", kAbout, "UAVCR_");
  t.String("model-dir", "DIR",
           "Model root, laid out <DIR>/<name>/<version>/{model.json,weights.bin}. Polled for new "
           "complete versions; with no other instruction the highest one is served. Without it "
           "only the fallback policy answers.",
           &Config::model_dir)
      .DefaultMeans("(none)")
      .String("model-name", "NAME", "Which model under the model root to serve.",
              &Config::model_name)
      .DefaultMeans("(the last name in name order)")
      .String("listen", "HOST:PORT",
              "Public port: uavcr.v1.ResolutionAdvisory, grpc.health.v1.Health and server "
              "reflection. Port 0 picks a free port (see --port-file).",
              &Config::listen)
      .String("admin-listen", "HOST:PORT",
              "Admin port: uavcr.v1.ModelAdmin (list, load, activate, roll back models). Loopback "
              "only by default; \"\" disables it.",
              &Config::admin_listen)
      .String("metrics-listen", "HOST:PORT",
              "Prometheus metrics at http://HOST:PORT/metrics; \"\" disables it.",
              &Config::metrics_listen)
      .Duration("poll-interval", "How often the model root is scanned for new versions (>= 10ms).",
                &Config::poll_interval, {.lo = absl::Milliseconds(10)})
      .Enum("fallback-policy",
            "What answers requests for the active model while no model is active: the geometric "
            "resolver (mvp), no resolution (none), or UNAVAILABLE with health NOT_SERVING.",
            &Config::fallback,
            {FallbackPolicy::kMvp, FallbackPolicy::kNone, FallbackPolicy::kUnavailable},
            FallbackPolicyName)
      .Enum("shield",
            "The verifying shield checks every policy's decision before it is sent; a "
            "request's RequestOptions.shield overrides this.",
            &Config::shield, {true, false}, [](bool on) { return on ? "on" : "off"; })
      .Enum("resume",
            "Resumption tells advised UAVs whose conflicts are behind them to fly back to their "
            "route (ADVISORY_ACTION_RESUME); a request's RequestOptions.resume overrides this.",
            &Config::resume, {true, false}, [](bool on) { return on ? "on" : "off"; })
      .Int("threads", "N",
           "Worker threads for large snapshots (more than --inline-max-uavs UAVs). Smaller "
           "ones are answered on gRPC's own threads with no thread hop, as health checks are; "
           "large ones queue for these workers so that they never hold those threads up.",
           &Config::threads, {.lo = 0, .hi = 4096})
      .DefaultMeans("(one per core)")
      .Int("shield-threads", "N",
           "Threads one shielded snapshot with many UAVs in conflict (128 or more advised) "
           "spreads the shield's independent clusters over, its own thread included; the "
           "verdict is the same whatever the number. A request that finds them taken by "
           "another runs its shield alone. 1 = never spread.",
           &Config::shield_threads, {.lo = 0, .hi = 256})
      .DefaultMeans("(one per core)")
      .Int("inline-max-uavs", "N",
           "Snapshots of at most this many UAVs are answered inline (see --threads).",
           &Config::inline_max_uavs, {.lo = 0, .hi = 10'000'000})
      .Int("max-message-bytes", "BYTES",
           "Largest request message accepted (gRPC max receive message size); larger ones get "
           "RESOURCE_EXHAUSTED.",
           &Config::max_message_bytes, {.lo = 1024, .hi = std::numeric_limits<int>::max()})
      .Int("max-concurrent-streams", "N",
           "Concurrent RPCs per client connection (HTTP/2 SETTINGS_MAX_CONCURRENT_STREAMS).",
           &Config::max_concurrent_streams, {.lo = 1, .hi = 1 << 20})
      .Int("max-uavs", "N", "Most UAV states in one snapshot; more is RESOURCE_EXHAUSTED.",
           Limit(&ValidationLimits::max_uavs), {.lo = 1, .hi = 10'000'000})
      .Int("max-candidate-pairs", "N",
           "Most UAV pairs of one snapshot close enough to conflict within the look-ahead (a "
           "grid count before detection); bounds the work of one request. More is "
           "RESOURCE_EXHAUSTED.",
           Limit(&ValidationLimits::max_candidate_pairs), {.lo = 1})
      .Duration("max-state-age",
                "A state whose measured_at is older than this before the snapshot time is refused "
                "(INVALID_ARGUMENT); younger ones are projected to the snapshot time.",
                Limit(&ValidationLimits::max_state_age))
      .Duration("max-clock-skew", "How far a state's measured_at may lie after the snapshot time.",
                Limit(&ValidationLimits::max_clock_skew))
      .Duration("max-snapshot-skew",
                "How far a snapshot's time may lie from the server clock. Generous so that clients "
                "replaying recorded or simulated traffic can send synthetic times near now; an "
                "unset snapshot time means the receive time. 0 disables the check.",
                Limit(&ValidationLimits::max_snapshot_skew))
      .Double("max-extent-m", "METRES",
              "Largest snapshot extent: every UAV must lie within half of it from the local "
              "frame's origin, where the projection's error stays far below a metre (about 3 cm "
              "at 100 km).",
              Limit(&ValidationLimits::max_extent_m), {.lo = 1000.0, .hi = 1000000.0})
      .Duration("drain-deadline",
                "On SIGTERM/SIGINT: health goes NOT_SERVING, new calls are refused, calls in "
                "flight get this long to finish before they are cancelled; then the process "
                "exits 0.",
                &Config::drain_deadline)
      .String("tls-cert", "FILE",
              "PEM certificate chain of the server, for TLS on the public and admin ports (with "
              "--tls-key). Without both the ports are plaintext, which the server logs at start.",
              &Config::tls_cert)
      .DefaultMeans("(plaintext)")
      .String("tls-key", "FILE", "PEM private key for --tls-cert.", &Config::tls_key)
      .DefaultMeans("(plaintext)")
      .String("tls-client-ca", "FILE",
              "PEM CA bundle: clients must present a certificate it signed (mutual TLS). Needs "
              "--tls-cert and --tls-key.",
              &Config::tls_client_ca)
      .DefaultMeans("(none)")
      .String("admin-token-file", "FILE",
              "File holding the admin bearer token (surrounding whitespace ignored). Admin calls "
              "must then send metadata \"authorization: Bearer <token>\", else UNAUTHENTICATED.",
              &Config::admin_token_file)
      .DefaultMeans("(no token)")
      .Int("max-loaded-models", "N",
           "Model versions kept in memory (the active one, the rollback target and the most "
           "recently loaded).",
           &Config::max_loaded_models, {.lo = 2, .hi = 1000})
      // Not an Enum: ParseLogLevel also takes "warning" and any letter case, as it always has.
      .Custom(
          "log-level", "debug|info|warn|error",
          "Least severe level logged (stderr, logfmt, one line per event). Per-request events "
          "are debug.",
          [](absl::string_view v, Config& c) -> absl::Status {
            const auto level = ParseLogLevel(std::string_view(v.data(), v.size()));
            if (!level) {
              return absl::InvalidArgumentError(
                  absl::StrCat("\"", v, "\" is not one of debug, info, warn, error"));
            }
            c.log_level = *level;
            return absl::OkStatus();
          },
          [](const Config& c) { return std::string(LogLevelName(c.log_level)); })
      .String("port-file", "FILE",
              "Once every port is bound, write \"listen=HOST:PORT\", \"admin=...\" and "
              "\"metrics=...\" lines to FILE (atomically), for ports chosen with :0.",
              &Config::port_file)
      .DefaultMeans("(none)")
      .Finally(CheckConfig);
  return t;
}

}  // namespace

const cli::FlagTable<ServerConfig>& ServerFlags() {
  static const auto* table = new cli::FlagTable<ServerConfig>(MakeTable());
  return *table;
}

absl::StatusOr<ServerConfig> ParseServerConfig(int argc, const char* const* argv,
                                               const EnvLookup& env) {
  absl::StatusOr<cli::Parsed<ServerConfig>> parsed = ServerFlags().Parse(argc, argv, 1, env);
  if (!parsed.ok()) return parsed.status();
  parsed->options.help = parsed->help;
  return parsed->options;
}

std::string HelpText() { return ServerFlags().Help(); }

}  // namespace uavcr::server
