// Flags, environment variables and --help.
#include "server/config.h"

#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

namespace uavcr::server {
namespace {

absl::StatusOr<ServerConfig> Parse(std::vector<std::string> args,
                                   std::map<std::string, std::string> env = {}) {
  std::vector<const char*> argv = {"uavcr-server"};
  for (const std::string& a : args) argv.push_back(a.c_str());
  return ParseServerConfig(static_cast<int>(argv.size()), argv.data(),
                           [env](const char* name) -> const char* {
                             auto it = env.find(name);
                             return it == env.end() ? nullptr : it->second.c_str();
                           });
}

TEST(ServerConfig, DefaultsAreThoseDocumented) {
  const auto c = Parse({});
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->listen, "0.0.0.0:50051");
  EXPECT_EQ(c->admin_listen, "127.0.0.1:50052");
  EXPECT_EQ(c->metrics_listen, "127.0.0.1:9464");
  EXPECT_EQ(c->fallback, FallbackPolicy::kMvp);
  EXPECT_EQ(c->poll_interval, absl::Seconds(2));
  EXPECT_EQ(c->limits.max_uavs, 20000);
  EXPECT_EQ(c->limits.max_state_age, absl::Seconds(10));
  EXPECT_EQ(c->drain_deadline, absl::Seconds(10));
  EXPECT_FALSE(c->help);
}

TEST(ServerConfig, ShieldIsOnByDefaultAndTakesOnOrOff) {
  EXPECT_TRUE(Parse({})->shield);
  EXPECT_FALSE(Parse({"--shield=off"})->shield);
  EXPECT_FALSE(Parse({}, {{"UAVCR_SHIELD", "off"}})->shield);
  EXPECT_TRUE(Parse({"--shield", "on"}, {{"UAVCR_SHIELD", "off"}})->shield);
  const auto bad = Parse({"--shield=maybe"});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("shield"), std::string::npos) << bad.status();
}

TEST(ServerConfig, FlagsWinOverEnvironmentVariables) {
  const auto c =
      Parse({"--listen=127.0.0.1:7000", "--max-uavs", "50"}, {{"UAVCR_LISTEN", "127.0.0.1:6000"},
                                                              {"UAVCR_MODEL_DIR", "/srv/models"},
                                                              {"UAVCR_MAX_UAVS", "10"},
                                                              {"UAVCR_POLL_INTERVAL", "500ms"}});
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->listen, "127.0.0.1:7000");
  EXPECT_EQ(c->model_dir, "/srv/models");
  EXPECT_EQ(c->limits.max_uavs, 50);
  EXPECT_EQ(c->poll_interval, absl::Milliseconds(500));
}

TEST(ServerConfig, DurationsTakeUnitsOrSeconds) {
  const auto c = Parse({"--max-state-age=2.5", "--drain-deadline=1m", "--max-snapshot-skew=0"});
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->limits.max_state_age, absl::Milliseconds(2500));
  EXPECT_EQ(c->drain_deadline, absl::Minutes(1));
  EXPECT_EQ(c->limits.max_snapshot_skew, absl::ZeroDuration());
  EXPECT_FALSE(Parse({"--drain-deadline=-1s"}).ok());
  EXPECT_FALSE(Parse({"--drain-deadline=soon"}).ok());
}

TEST(ServerConfig, ErrorsNameTheFlagOrVariable) {
  auto c = Parse({"--max-uavs=many"});
  EXPECT_EQ(c.status().message(), "--max-uavs: \"many\" is not an integer");
  c = Parse({}, {{"UAVCR_FALLBACK_POLICY", "maybe"}});
  EXPECT_EQ(c.status().message(),
            "UAVCR_FALLBACK_POLICY: \"maybe\" is not one of mvp, none, unavailable");
  c = Parse({"--no-such-flag=1"});
  EXPECT_EQ(c.status().message(), "unknown flag --no-such-flag (see --help)");
  c = Parse({"--listen"});
  EXPECT_EQ(c.status().message(), "--listen needs a value");
  c = Parse({"positional"});
  EXPECT_FALSE(c.ok());
}

TEST(ServerConfig, PollIntervalHasAFloorAndLogLevelsKeepTheirSpellings) {
  EXPECT_EQ(Parse({"--poll-interval=5ms"}).status().message(),
            "--poll-interval: \"5ms\" is below 10ms");
  const auto c = Parse({"--log-level", "WARNING"});
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->log_level, LogLevel::kWarn);
}

TEST(ServerConfig, TlsFlagsMustBeConsistent) {
  EXPECT_FALSE(Parse({"--tls-cert=a.pem"}).ok());
  EXPECT_FALSE(Parse({"--tls-client-ca=ca.pem"}).ok());
  EXPECT_TRUE(Parse({"--tls-cert=a.pem", "--tls-key=k.pem", "--tls-client-ca=ca.pem"}).ok());
}

TEST(ServerConfig, UnavailableFallbackNeedsAModelRoot) {
  EXPECT_FALSE(Parse({"--fallback-policy=unavailable"}).ok());
  EXPECT_TRUE(Parse({"--fallback-policy=unavailable", "--model-dir=/m"}).ok());
}

TEST(ServerConfig, HelpExplainsEveryFlagWithItsVariable) {
  const auto c = Parse({"--help"});
  ASSERT_TRUE(c.ok());
  EXPECT_TRUE(c->help);
  const std::string help = HelpText();
  for (const char* flag : {"--model-dir",
                           "--model-name",
                           "--listen",
                           "--admin-listen",
                           "--metrics-listen",
                           "--poll-interval",
                           "--fallback-policy",
                           "--threads",
                           "--max-message-bytes",
                           "--max-concurrent-streams",
                           "--max-uavs",
                           "--max-state-age",
                           "--max-clock-skew",
                           "--max-snapshot-skew",
                           "--max-extent-m",
                           "--max-candidate-pairs",
                           "--drain-deadline",
                           "--tls-cert",
                           "--tls-key",
                           "--tls-client-ca",
                           "--admin-token-file",
                           "--log-level",
                           "--port-file",
                           "--max-loaded-models",
                           "--inline-max-uavs"}) {
    EXPECT_NE(help.find(flag), std::string::npos) << flag;
  }
  for (const char* env : {"UAVCR_MODEL_DIR", "UAVCR_LISTEN", "UAVCR_ADMIN_TOKEN_FILE"}) {
    EXPECT_NE(help.find(env), std::string::npos) << env;
  }
}

TEST(ServerConfig, HelpShowsEachDefaultFromTheConfig) {
  const std::string help = HelpText();
  for (const char* line :
       {"  --poll-interval=DURATION   [$UAVCR_POLL_INTERVAL]  default: 2s\n",
        "  --max-uavs=N   [$UAVCR_MAX_UAVS]  default: 20000\n",
        "  --max-snapshot-skew=DURATION   [$UAVCR_MAX_SNAPSHOT_SKEW]  default: 24h\n",
        "  --max-extent-m=METRES   [$UAVCR_MAX_EXTENT_M]  default: 200000\n",
        "  --threads=N   [$UAVCR_THREADS]  default: 0 (one per core)\n",
        "  --model-dir=DIR   [$UAVCR_MODEL_DIR]  default: (none)\n",
        "  --fallback-policy=mvp|none|unavailable   [$UAVCR_FALLBACK_POLICY]  default: mvp\n",
        "  --log-level=debug|info|warn|error   [$UAVCR_LOG_LEVEL]  default: info\n"}) {
    EXPECT_NE(help.find(line), std::string::npos) << line << help;
  }
}

}  // namespace
}  // namespace uavcr::server
