#include "server/config.h"

#include <cstdlib>
#include <limits>
#include <map>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace uavcr::server {
namespace {

using Setter = std::function<absl::Status(absl::string_view value, ServerConfig* config)>;

struct FlagDef {
  std::string name;   // without the dashes
  std::string env;    // environment variable
  std::string value;  // placeholder in --help
  std::string default_text;
  std::string help;
  Setter set;
};

absl::Status Bad(absl::string_view value, absl::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat("\"", value, "\" ", what));
}

Setter String(std::string ServerConfig::*field) {
  return [field](absl::string_view v, ServerConfig* c) {
    c->*field = std::string(v);
    return absl::OkStatus();
  };
}

Setter Int(int ServerConfig::*field, int lo, int hi) {
  return [field, lo, hi](absl::string_view v, ServerConfig* c) {
    int x = 0;
    if (!absl::SimpleAtoi(v, &x)) return Bad(v, "is not an integer");
    if (x < lo || x > hi) return Bad(v, absl::StrCat("is outside [", lo, ", ", hi, "]"));
    c->*field = x;
    return absl::OkStatus();
  };
}

Setter OnOff(bool ServerConfig::*field) {
  return [field](absl::string_view v, ServerConfig* c) {
    if (v != "on" && v != "off") return Bad(v, "is not on or off");
    c->*field = v == "on";
    return absl::OkStatus();
  };
}

template <typename F>
Setter IntRef(F field, int lo, int hi) {
  return [field, lo, hi](absl::string_view v, ServerConfig* c) {
    int x = 0;
    if (!absl::SimpleAtoi(v, &x)) return Bad(v, "is not an integer");
    if (x < lo || x > hi) return Bad(v, absl::StrCat("is outside [", lo, ", ", hi, "]"));
    field(c) = x;
    return absl::OkStatus();
  };
}

template <typename F>
Setter LimitDouble(F field, double lo, double hi) {
  return [field, lo, hi](absl::string_view v, ServerConfig* c) {
    double x = 0;
    if (!absl::SimpleAtod(v, &x) || !(x == x)) return Bad(v, "is not a number");
    if (x < lo || x > hi) return Bad(v, absl::StrCat("is outside [", lo, ", ", hi, "]"));
    field(c) = x;
    return absl::OkStatus();
  };
}

template <typename F>
Setter Duration(F field) {
  return [field](absl::string_view v, ServerConfig* c) {
    absl::StatusOr<absl::Duration> d = ParseDurationFlag(v);
    if (!d.ok()) return d.status();
    field(c) = *d;
    return absl::OkStatus();
  };
}

const std::vector<FlagDef>& Flags() {
  static const auto* flags = new std::vector<FlagDef>{
      {"model-dir", "UAVCR_MODEL_DIR", "DIR", "(none)",
       "Model root, laid out <DIR>/<name>/<version>/{model.json,weights.bin}. Polled for new "
       "complete versions; with no other instruction the highest one is served. Without it "
       "only the fallback policy answers.",
       String(&ServerConfig::model_dir)},
      {"model-name", "UAVCR_MODEL_NAME", "NAME", "(the last name in name order)",
       "Which model under the model root to serve.", String(&ServerConfig::model_name)},
      {"listen", "UAVCR_LISTEN", "HOST:PORT", "0.0.0.0:50051",
       "Public port: uavcr.v1.ResolutionAdvisory, grpc.health.v1.Health and server "
       "reflection. Port 0 picks a free port (see --port-file).",
       String(&ServerConfig::listen)},
      {"admin-listen", "UAVCR_ADMIN_LISTEN", "HOST:PORT", "127.0.0.1:50052",
       "Admin port: uavcr.v1.ModelAdmin (list, load, activate, roll back models). Loopback "
       "only by default; \"\" disables it.",
       String(&ServerConfig::admin_listen)},
      {"metrics-listen", "UAVCR_METRICS_LISTEN", "HOST:PORT", "127.0.0.1:9464",
       "Prometheus metrics at http://HOST:PORT/metrics; \"\" disables it.",
       String(&ServerConfig::metrics_listen)},
      {"poll-interval", "UAVCR_POLL_INTERVAL", "DURATION", "2s",
       "How often the model root is scanned for new versions.",
       Duration([](ServerConfig* c) -> absl::Duration& { return c->poll_interval; })},
      {"fallback-policy", "UAVCR_FALLBACK_POLICY", "mvp|none|unavailable", "mvp",
       "What answers requests for the active model while no model is active: the geometric "
       "resolver (mvp), no resolution (none), or UNAVAILABLE with health NOT_SERVING.",
       [](absl::string_view v, ServerConfig* c) {
         const auto p = ParseFallbackPolicy(std::string(v));
         if (!p) return Bad(v, "is not one of mvp, none, unavailable");
         c->fallback = *p;
         return absl::OkStatus();
       }},
      {"shield", "UAVCR_SHIELD", "on|off", "on",
       "The verifying shield checks every policy's decision before it is sent; a request's "
       "RequestOptions.shield overrides this.",
       OnOff(&ServerConfig::shield)},
      {"threads", "UAVCR_THREADS", "N", "0 (one per core)",
       "Worker threads for large snapshots (more than --inline-max-uavs UAVs). Smaller "
       "ones are answered on gRPC's own threads with no thread hop, as health checks are; "
       "large ones queue for these workers so that they never hold those threads up.",
       Int(&ServerConfig::threads, 0, 4096)},
      {"inline-max-uavs", "UAVCR_INLINE_MAX_UAVS", "N", "64",
       "Snapshots of at most this many UAVs are answered inline (see --threads).",
       Int(&ServerConfig::inline_max_uavs, 0, 10'000'000)},
      {"max-message-bytes", "UAVCR_MAX_MESSAGE_BYTES", "BYTES", "16777216",
       "Largest request message accepted (gRPC max receive message size); larger ones get "
       "RESOURCE_EXHAUSTED.",
       Int(&ServerConfig::max_message_bytes, 1024, std::numeric_limits<int>::max())},
      {"max-concurrent-streams", "UAVCR_MAX_CONCURRENT_STREAMS", "N", "100",
       "Concurrent RPCs per client connection (HTTP/2 SETTINGS_MAX_CONCURRENT_STREAMS).",
       Int(&ServerConfig::max_concurrent_streams, 1, 1 << 20)},
      {"max-uavs", "UAVCR_MAX_UAVS", "N", "20000",
       "Most UAV states in one snapshot; more is RESOURCE_EXHAUSTED.",
       IntRef([](ServerConfig* c) -> int& { return c->limits.max_uavs; }, 1, 10'000'000)},
      {"max-candidate-pairs", "UAVCR_MAX_CANDIDATE_PAIRS", "N", "10000000",
       "Most UAV pairs of one snapshot close enough to conflict within the look-ahead (a "
       "grid count before detection); bounds the work of one request. More is "
       "RESOURCE_EXHAUSTED.",
       [](absl::string_view v, ServerConfig* c) {
         int64_t x = 0;
         if (!absl::SimpleAtoi(v, &x) || x < 1) return Bad(v, "is not a positive integer");
         c->limits.max_candidate_pairs = x;
         return absl::OkStatus();
       }},
      {"max-state-age", "UAVCR_MAX_STATE_AGE", "DURATION", "10s",
       "A state whose measured_at is older than this before the snapshot time is refused "
       "(INVALID_ARGUMENT); younger ones are projected to the snapshot time.",
       Duration([](ServerConfig* c) -> absl::Duration& { return c->limits.max_state_age; })},
      {"max-clock-skew", "UAVCR_MAX_CLOCK_SKEW", "DURATION", "2s",
       "How far a state's measured_at may lie after the snapshot time.",
       Duration([](ServerConfig* c) -> absl::Duration& { return c->limits.max_clock_skew; })},
      {"max-snapshot-skew", "UAVCR_MAX_SNAPSHOT_SKEW", "DURATION", "24h",
       "How far a snapshot's time may lie from the server clock. Generous so that clients "
       "replaying recorded or simulated traffic can send synthetic times near now; an unset "
       "snapshot time means the receive time. 0 disables the check.",
       Duration([](ServerConfig* c) -> absl::Duration& { return c->limits.max_snapshot_skew; })},
      {"max-extent-m", "UAVCR_MAX_EXTENT_M", "METRES", "200000",
       "Largest snapshot extent: every UAV must lie within half of it from the local frame's "
       "origin, where the projection's error stays far below a metre (about 3 cm at 100 km).",
       LimitDouble([](ServerConfig* c) -> double& { return c->limits.max_extent_m; }, 1000.0,
                   1000000.0)},
      {"drain-deadline", "UAVCR_DRAIN_DEADLINE", "DURATION", "10s",
       "On SIGTERM/SIGINT: health goes NOT_SERVING, new calls are refused, calls in flight "
       "get this long to finish before they are cancelled; then the process exits 0.",
       Duration([](ServerConfig* c) -> absl::Duration& { return c->drain_deadline; })},
      {"tls-cert", "UAVCR_TLS_CERT", "FILE", "(plaintext)",
       "PEM certificate chain of the server, for TLS on the public and admin ports (with "
       "--tls-key). Without both the ports are plaintext, which the server logs at start.",
       String(&ServerConfig::tls_cert)},
      {"tls-key", "UAVCR_TLS_KEY", "FILE", "(plaintext)", "PEM private key for --tls-cert.",
       String(&ServerConfig::tls_key)},
      {"tls-client-ca", "UAVCR_TLS_CLIENT_CA", "FILE", "(none)",
       "PEM CA bundle: clients must present a certificate it signed (mutual TLS). Needs "
       "--tls-cert and --tls-key.",
       String(&ServerConfig::tls_client_ca)},
      {"admin-token-file", "UAVCR_ADMIN_TOKEN_FILE", "FILE", "(no token)",
       "File holding the admin bearer token (surrounding whitespace ignored). Admin calls "
       "must then send metadata \"authorization: Bearer <token>\", else UNAUTHENTICATED.",
       String(&ServerConfig::admin_token_file)},
      {"max-loaded-models", "UAVCR_MAX_LOADED_MODELS", "N", "3",
       "Model versions kept in memory (the active one, the rollback target and the most "
       "recently loaded).",
       Int(&ServerConfig::max_loaded_models, 2, 1000)},
      {"log-level", "UAVCR_LOG_LEVEL", "debug|info|warn|error", "info",
       "Least severe level logged (stderr, logfmt, one line per event). Per-request events "
       "are debug.",
       [](absl::string_view v, ServerConfig* c) {
         const auto l = ParseLogLevel(std::string(v));
         if (!l) return Bad(v, "is not one of debug, info, warn, error");
         c->log_level = *l;
         return absl::OkStatus();
       }},
      {"port-file", "UAVCR_PORT_FILE", "FILE", "(none)",
       "Once every port is bound, write \"listen=HOST:PORT\", \"admin=...\" and "
       "\"metrics=...\" lines to FILE (atomically), for ports chosen with :0.",
       String(&ServerConfig::port_file)},
  };
  return *flags;
}

const FlagDef* FindFlag(std::string_view name) {
  for (const FlagDef& f : Flags()) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

}  // namespace

std::optional<FallbackPolicy> ParseFallbackPolicy(std::string_view name) {
  if (name == "mvp") return FallbackPolicy::kMvp;
  if (name == "none") return FallbackPolicy::kNone;
  if (name == "unavailable") return FallbackPolicy::kUnavailable;
  return std::nullopt;
}

std::string_view FallbackPolicyName(FallbackPolicy policy) {
  switch (policy) {
    case FallbackPolicy::kMvp:
      return "mvp";
    case FallbackPolicy::kNone:
      return "none";
    case FallbackPolicy::kUnavailable:
      return "unavailable";
  }
  return "mvp";
}

absl::StatusOr<absl::Duration> ParseDurationFlag(absl::string_view text) {
  absl::Duration d;
  double seconds = 0;
  if (absl::SimpleAtod(text, &seconds) && seconds == seconds) {
    d = absl::Seconds(seconds);
  } else if (!absl::ParseDuration(text, &d)) {
    return Bad(text, "is not a duration (e.g. 10s, 500ms, 1m, or a number of seconds)");
  }
  if (d < absl::ZeroDuration() || d == absl::InfiniteDuration()) {
    return Bad(text, "must be a finite duration >= 0");
  }
  return d;
}

absl::StatusOr<ServerConfig> ParseServerConfig(int argc, const char* const* argv,
                                               const EnvLookup& env) {
  ServerConfig config;
  const EnvLookup lookup = env ? env : [](const char* name) { return std::getenv(name); };
  for (const FlagDef& f : Flags()) {
    const char* value = lookup(f.env.c_str());
    if (value == nullptr) continue;
    if (absl::Status s = f.set(value, &config); !s.ok()) {
      return absl::InvalidArgumentError(absl::StrCat(f.env, ": ", s.message()));
    }
  }
  for (int i = 1; i < argc; ++i) {
    absl::string_view arg = argv[i];
    if (arg == "--help" || arg == "-h" || arg == "-help") {
      config.help = true;
      continue;
    }
    if (!absl::ConsumePrefix(&arg, "--")) {
      return absl::InvalidArgumentError(
          absl::StrCat("unexpected argument \"", arg, "\" (flags start with --; see --help)"));
    }
    absl::string_view name = arg;
    absl::string_view value;
    bool has_value = false;
    if (const size_t eq = arg.find('='); eq != absl::string_view::npos) {
      name = arg.substr(0, eq);
      value = arg.substr(eq + 1);
      has_value = true;
    }
    const FlagDef* f = FindFlag(std::string_view(name.data(), name.size()));
    if (f == nullptr) {
      return absl::InvalidArgumentError(absl::StrCat("unknown flag --", name, " (see --help)"));
    }
    if (!has_value) {
      if (i + 1 >= argc) {
        return absl::InvalidArgumentError(absl::StrCat("--", name, " needs a value"));
      }
      value = argv[++i];
    }
    if (absl::Status s = f->set(value, &config); !s.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("--", name, ": ", s.message()));
    }
  }
  if (config.tls_cert.empty() != config.tls_key.empty()) {
    return absl::InvalidArgumentError("--tls-cert and --tls-key go together");
  }
  if (!config.tls_client_ca.empty() && config.tls_cert.empty()) {
    return absl::InvalidArgumentError("--tls-client-ca needs --tls-cert and --tls-key");
  }
  if (config.listen.empty()) return absl::InvalidArgumentError("--listen must not be empty");
  if (config.poll_interval < absl::Milliseconds(10)) {
    return absl::InvalidArgumentError("--poll-interval must be at least 10ms");
  }
  if (config.model_dir.empty() && config.fallback == FallbackPolicy::kUnavailable && !config.help) {
    return absl::InvalidArgumentError(
        "--fallback-policy=unavailable without --model-dir would never serve; give a model "
        "root or another fallback");
  }
  return config;
}

std::string HelpText() {
  std::string out =
      "uavcr-server: multi-UAV conflict-resolution advisories over gRPC.\n"
      "\n"
      "Usage: uavcr-server [--flag=value | --flag value]...\n"
      "\n"
      "Each flag can also be set by its environment variable; the flag wins. Durations take\n"
      "units (10s, 500ms, 1m) or a plain number of seconds.\n"
      "\n"
      "Services on --listen: uavcr.v1.ResolutionAdvisory (GetAdvisories, StreamAdvisories,\n"
      "DetectConflicts), grpc.health.v1.Health (\"\" and \"uavcr.v1.ResolutionAdvisory\";\n"
      "SERVING once a model or the fallback can answer) and server reflection.\n"
      "On --admin-listen: uavcr.v1.ModelAdmin. Metrics: uavcr_* on --metrics-listen.\n"
      "Logs: logfmt lines on stderr (ts=... level=... event=...).\n"
      "Exit status: 0 after a clean shutdown (SIGTERM/SIGINT), 1 when the server cannot\n"
      "start, 2 for a usage error.\n"
      "\n"
      "Flags:\n";
  for (const FlagDef& f : Flags()) {
    absl::StrAppend(&out, "  --", f.name, "=", f.value, "   [$", f.env,
                    "]  default: ", f.default_text, "\n");
    // Wrap the help text at about 88 columns, indented.
    std::string line = "      ";
    for (absl::string_view word : absl::StrSplit(f.help, ' ')) {
      if (line.size() + word.size() + 1 > 92 && line.size() > 6) {
        absl::StrAppend(&out, line, "\n");
        line = "      ";
      }
      if (line.size() > 6) line.push_back(' ');
      absl::StrAppend(&line, word);
    }
    absl::StrAppend(&out, line, "\n");
  }
  absl::StrAppend(&out, "  --help\n      This text.\n");
  return out;
}

}  // namespace uavcr::server
