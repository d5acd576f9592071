// End to end: the real uavcr-server binary, started as an operator would (environment
// variables and flags, ports chosen by the kernel and read back), waited for through the
// health service, exercised, then stopped with SIGTERM and checked for a clean exit.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/time/clock.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "tests/support/http_get.h"
#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"
#include "tests/support/test_models.h"
#include "uavcr/v1/admin_service.grpc.pb.h"
#include "uavcr/v1/advisory_service.grpc.pb.h"

namespace uavcr {
namespace {

namespace fs = std::filesystem;
using test_support::ChildProcess;

// Generous: the machine may be busy with parallel builds.
constexpr absl::Duration kWait = absl::Seconds(90);

std::string Binary() { return std::string(UAVCR_BINARY_DIR) + "/bin/uavcr-server"; }

// "key=value" of a logfmt line (unquoted values only).
std::string Field(const std::string& line, const std::string& key) {
  for (absl::string_view part : absl::StrSplit(line, ' ')) {
    if (absl::StartsWith(part, key + "=")) return std::string(part.substr(key.size() + 1));
  }
  return "";
}

uavcr::v1::GetAdvisoriesRequest HeadOnPair(const std::string& id) {
  uavcr::v1::GetAdvisoriesRequest r;
  r.set_request_id(id);
  auto* a = r.mutable_snapshot()->add_uavs();
  a->set_id("A");
  a->set_latitude_deg(41.4);
  a->set_longitude_deg(2.15);
  a->set_altitude_m(100);
  a->set_track_deg(90);
  a->set_ground_speed_mps(10);
  auto* b = r.mutable_snapshot()->add_uavs();
  *b = *a;
  b->set_id("B");
  b->set_longitude_deg(2.1536);  // ~300 m east
  b->set_track_deg(270);
  return r;
}

bool WaitServing(const std::shared_ptr<grpc::Channel>& channel) {
  auto health = grpc::health::v1::Health::NewStub(channel);
  const absl::Time deadline = absl::Now() + kWait;
  while (absl::Now() < deadline) {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
    grpc::health::v1::HealthCheckResponse r;
    if (health->Check(&ctx, grpc::health::v1::HealthCheckRequest(), &r).ok() &&
        r.status() == grpc::health::v1::HealthCheckResponse::SERVING) {
      return true;
    }
    absl::SleepFor(absl::Milliseconds(50));
  }
  return false;
}

class ServerE2eTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fs::exists(Binary())) << Binary();
    root_ = dir_.path() / "models";
    ASSERT_TRUE(test_support::WriteRandomModel(root_, "dgn", 1, 1).ok());
  }

  // Starts the server (model root from the environment, the rest from flags) and waits for
  // its "listening" line.
  void Start() {
    auto child = ChildProcess::Spawn(
        {Binary(), "--listen=127.0.0.1:0", "--admin-listen=127.0.0.1:0",
         "--metrics-listen=127.0.0.1:0", "--poll-interval=100ms", "--drain-deadline=20s"},
        {"UAVCR_MODEL_DIR=" + root_.string(), "UAVCR_LISTEN=127.0.0.1:1"});
    ASSERT_TRUE(child.ok()) << child.status();
    child_ = *std::move(child);
    std::string line;
    ASSERT_TRUE(child_->WaitForLine(
        [](const std::string& l) { return absl::StrContains(l, "event=listening"); }, kWait, &line))
        << child_->Stderr();
    listen_ = Field(line, "listen");
    admin_ = Field(line, "admin");
    metrics_ = Field(line, "metrics");
    ASSERT_TRUE(absl::StartsWith(listen_, "127.0.0.1:")) << line;  // the flag won
    ASSERT_NE(listen_, "127.0.0.1:0");
    ASSERT_NE(listen_, "127.0.0.1:1");
    channel_ = grpc::CreateChannel(listen_, grpc::InsecureChannelCredentials());
    ASSERT_TRUE(WaitServing(channel_)) << child_->Stderr();
  }

  int StopAndWait() {
    child_->Signal(SIGTERM);
    const std::optional<int> status = child_->Wait(kWait);
    EXPECT_TRUE(status.has_value()) << "no exit after SIGTERM:\n" << child_->Stderr();
    return status.value_or(-1);
  }

  test_support::ScopedTempDir dir_;
  fs::path root_;
  std::unique_ptr<ChildProcess> child_;
  std::string listen_;
  std::string admin_;
  std::string metrics_;
  std::shared_ptr<grpc::Channel> channel_;
};

TEST_F(ServerE2eTest, ServesTheModelAndExitsZeroOnSigterm) {
  ASSERT_NO_FATAL_FAILURE(Start());
  auto stub = uavcr::v1::ResolutionAdvisory::NewStub(channel_);
  for (int i = 0; i < 20; ++i) {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    uavcr::v1::GetAdvisoriesResponse r;
    const grpc::Status st = stub->GetAdvisories(&ctx, HeadOnPair(absl::StrCat("e2e-", i)), &r);
    ASSERT_TRUE(st.ok()) << st.error_message();
    EXPECT_EQ(r.request_id(), absl::StrCat("e2e-", i));
    EXPECT_EQ(r.source().policy(), "dgn");
    EXPECT_EQ(r.source().model_version(), 1);
    EXPECT_EQ(r.conflicts_size(), 1);
    EXPECT_EQ(r.advisories_size(), 2);
  }
  {
    auto admin = uavcr::v1::ModelAdmin::NewStub(
        grpc::CreateChannel(admin_, grpc::InsecureChannelCredentials()));
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    uavcr::v1::GetStatusResponse s;
    ASSERT_TRUE(admin->GetStatus(&ctx, uavcr::v1::GetStatusRequest(), &s).ok());
    EXPECT_EQ(s.active().version(), 1);
    EXPECT_TRUE(s.serving());
  }
  const int status = StopAndWait();
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status << "\n" << child_->Stderr();
  // Structured logs: every line is an event; the lifecycle is there; requests are not.
  const std::vector<std::string> lines = child_->StderrLines();
  std::map<std::string, int> events;
  for (const std::string& l : lines) {
    EXPECT_TRUE(absl::StartsWith(l, "ts=")) << l;
    EXPECT_FALSE(Field(l, "level").empty()) << l;
    ++events[Field(l, "event")];
  }
  for (const char* e : {"starting", "model_found", "model_ready", "model_activated", "serving",
                        "listening", "plaintext", "signal", "draining", "stopped", "exit"}) {
    EXPECT_EQ(events[e], 1) << "event=" << e << "\n" << child_->Stderr();
  }
  EXPECT_LT(lines.size(), 30u) << "per-request logging at the default level?\n" << child_->Stderr();
}

TEST_F(ServerE2eTest, SigtermDrainsAStreamInFlightThenExitsZero) {
  ASSERT_NO_FATAL_FAILURE(Start());
  auto stub = uavcr::v1::ResolutionAdvisory::NewStub(channel_);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  auto stream = stub->StreamAdvisories(&ctx);
  uavcr::v1::GetAdvisoriesResponse r;
  ASSERT_TRUE(stream->Write(HeadOnPair("s0")));
  ASSERT_TRUE(stream->Read(&r));
  // The server is done with that message (nothing in flight): it waits for the next one.
  const int metrics_port = std::stoi(metrics_.substr(metrics_.rfind(':') + 1));
  const absl::Time deadline = absl::Now() + kWait;
  bool idle = false;
  while (!idle && absl::Now() < deadline) {
    auto m = test_support::HttpGet("127.0.0.1", metrics_port, "/metrics");
    idle = m.ok() && absl::StrContains(m->body, "\nuavcr_inflight_requests 0\n");
    if (!idle) absl::SleepFor(absl::Milliseconds(20));
  }
  ASSERT_TRUE(idle);
  child_->Signal(SIGTERM);
  ASSERT_TRUE(child_->WaitForLine(
      [](const std::string& l) { return absl::StrContains(l, "event=draining"); }, kWait));
  // Answered although the server is draining, then ended with UNAVAILABLE.
  ASSERT_TRUE(stream->Write(HeadOnPair("s1")));
  ASSERT_TRUE(stream->Read(&r));
  EXPECT_EQ(r.request_id(), "s1");
  const grpc::Status st = stream->Finish();
  EXPECT_EQ(st.error_code(), grpc::StatusCode::UNAVAILABLE) << st.error_message();
  const std::optional<int> status = child_->Wait(kWait);
  ASSERT_TRUE(status.has_value());
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 0) << *status;
}

TEST(ServerCommandLine, HelpExplainsEveryFlagAndExitsZero) {
  auto child = ChildProcess::Spawn({Binary(), "--help"}, {}, /*capture_stdout=*/true);
  ASSERT_TRUE(child.ok());
  const std::optional<int> status = (*child)->Wait(kWait);
  ASSERT_TRUE(status.has_value());
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 0);
  (*child)->WaitForLine([](const std::string& l) { return absl::StrContains(l, "--help"); }, kWait);
  const std::string help = (*child)->Stderr();
  for (const char* flag : {"--model-dir", "--listen", "--admin-listen", "--metrics-listen",
                           "--poll-interval", "--fallback-policy", "--threads", "--drain-deadline",
                           "--tls-cert", "--admin-token-file", "UAVCR_MODEL_DIR"}) {
    EXPECT_TRUE(absl::StrContains(help, flag)) << flag;
  }
}

// As a new user would try it: a model directory that is not there is served around, but never
// silently. The warning names the root, its state and why, and what answers instead.
TEST(ServerCommandLine, AMissingModelDirIsAWarningAtStart) {
  test_support::ScopedTempDir dir;
  const std::string absent = (dir.path() / "nonexistent").string();
  auto child = ChildProcess::Spawn({Binary(), "--model-dir", absent, "--listen=127.0.0.1:0",
                                    "--admin-listen=", "--metrics-listen="});
  ASSERT_TRUE(child.ok()) << child.status();
  std::string line;
  ASSERT_TRUE((*child)->WaitForLine(
      [](const std::string& l) { return absl::StrContains(l, "event=model_root_unusable"); }, kWait,
      &line))
      << (*child)->Stderr();
  EXPECT_EQ(Field(line, "level"), "warn") << line;
  EXPECT_EQ(Field(line, "root"), absent) << line;
  EXPECT_EQ(Field(line, "state"), "MISSING") << line;
  EXPECT_EQ(Field(line, "active"), "none") << line;
  EXPECT_TRUE(absl::StrContains(line, "does not exist")) << line;
  EXPECT_TRUE(absl::StrContains(line, "fallback")) << line;
  (*child)->Signal(SIGTERM);
  const std::optional<int> status = (*child)->Wait(kWait);
  ASSERT_TRUE(status.has_value());
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 0) << *status;
}

// Without --model-dir no model can ever serve: said at warn level too, with the fallback.
TEST(ServerCommandLine, NoModelDirIsAWarningAtStart) {
  auto child = ChildProcess::Spawn(
      {Binary(), "--listen=127.0.0.1:0", "--admin-listen=", "--metrics-listen="});
  ASSERT_TRUE(child.ok()) << child.status();
  std::string line;
  ASSERT_TRUE((*child)->WaitForLine(
      [](const std::string& l) { return absl::StrContains(l, "event=model_root_not_configured"); },
      kWait, &line))
      << (*child)->Stderr();
  EXPECT_EQ(Field(line, "level"), "warn") << line;
  EXPECT_EQ(Field(line, "fallback"), "mvp") << line;
  (*child)->Signal(SIGTERM);
  const std::optional<int> status = (*child)->Wait(kWait);
  ASSERT_TRUE(status.has_value());
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 0) << *status;
}

TEST(ServerCommandLine, ABadFlagIsAUsageErrorNamingIt) {
  auto child = ChildProcess::Spawn({Binary(), "--max-uavs=lots"});
  ASSERT_TRUE(child.ok());
  const std::optional<int> status = (*child)->Wait(kWait);
  ASSERT_TRUE(status.has_value());
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 2) << *status;
  EXPECT_TRUE((*child)->WaitForLine(
      [](const std::string& l) { return absl::StrContains(l, "--max-uavs"); }, kWait))
      << (*child)->Stderr();
}

TEST(ServerCommandLine, APortInUseFailsTheStartWithExitOne) {
  test_support::ScopedTempDir dir;
  // Two servers on one fixed port: the second cannot bind. Bind the first on :0 to learn
  // a port, then ask the second for it.
  auto first = ChildProcess::Spawn(
      {Binary(), "--listen=127.0.0.1:0", "--admin-listen=", "--metrics-listen="});
  ASSERT_TRUE(first.ok());
  std::string line;
  ASSERT_TRUE((*first)->WaitForLine(
      [](const std::string& l) { return absl::StrContains(l, "event=listening"); }, kWait, &line));
  auto second = ChildProcess::Spawn(
      {Binary(), "--listen=" + Field(line, "listen"), "--admin-listen=", "--metrics-listen="});
  ASSERT_TRUE(second.ok());
  const std::optional<int> status = (*second)->Wait(kWait);
  ASSERT_TRUE(status.has_value());
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 1) << *status;
  EXPECT_TRUE((*second)->WaitForLine(
      [](const std::string& l) { return absl::StrContains(l, "event=start_failed"); }, kWait))
      << (*second)->Stderr();
  (*first)->Signal(SIGTERM);
  const std::optional<int> first_status = (*first)->Wait(kWait);
  ASSERT_TRUE(first_status.has_value());
  EXPECT_TRUE(WIFEXITED(*first_status) && WEXITSTATUS(*first_status) == 0);
}

}  // namespace
}  // namespace uavcr
