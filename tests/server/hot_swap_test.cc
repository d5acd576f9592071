// Hot swap with real model versions (written by the model store's writer) while clients
// send requests continuously; health transitions; a corrupt version; rollback; drain.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "tests/support/server_harness.h"
#include "tests/support/temp_dir.h"
#include "tests/support/test_models.h"

namespace uavcr {
namespace {

namespace fs = std::filesystem;
using test_support::ContextWithDeadline;
using test_support::FourUavRequest;
using test_support::SeriesKey;
using test_support::TestServer;
using test_support::TestServerConfig;
using test_support::WaitFor;

// One client thread sending GetAdvisories in a loop on its own channel; records the model
// version of every response as runs (version, count) and every failure.
class Client {
 public:
  explicit Client(const std::string& address)
      : stub_(uavcr::v1::ResolutionAdvisory::NewStub(
            grpc::CreateChannel(address, grpc::InsecureChannelCredentials()))) {}

  void Start(const std::atomic<bool>* stop) {
    thread_ = std::thread([this, stop] {
      const uavcr::v1::GetAdvisoriesRequest request = FourUavRequest();
      while (!stop->load()) {
        auto ctx = ContextWithDeadline(absl::Seconds(60));
        uavcr::v1::GetAdvisoriesResponse response;
        const grpc::Status st = stub_->GetAdvisories(ctx.get(), request, &response);
        std::lock_guard<std::mutex> lock(mu_);
        if (!st.ok()) {
          errors_.push_back(absl::StrCat(st.error_code(), ": ", st.error_message()));
          continue;
        }
        const int64_t v = response.source().model_version();
        if (runs_.empty() || runs_.back().first != v) runs_.emplace_back(v, 0);
        ++runs_.back().second;
        if (response.advisories_size() > 0 && !first_scores_.count(v)) {
          first_scores_[v] = std::vector<float>(response.advisories(0).scores().begin(),
                                                response.advisories(0).scores().end());
        }
      }
    });
  }
  void Join() {
    if (thread_.joinable()) thread_.join();
  }
  // Responses answered by `version` so far.
  int Count(int64_t version) const {
    std::lock_guard<std::mutex> lock(mu_);
    int n = 0;
    for (const auto& [v, c] : runs_) n += v == version ? c : 0;
    return n;
  }
  std::vector<std::pair<int64_t, int>> runs() const {
    std::lock_guard<std::mutex> lock(mu_);
    return runs_;
  }
  std::vector<std::string> errors() const {
    std::lock_guard<std::mutex> lock(mu_);
    return errors_;
  }
  std::map<int64_t, std::vector<float>> first_scores() const {
    std::lock_guard<std::mutex> lock(mu_);
    return first_scores_;
  }

 private:
  std::unique_ptr<uavcr::v1::ResolutionAdvisory::Stub> stub_;
  std::thread thread_;
  mutable std::mutex mu_;
  std::vector<std::pair<int64_t, int>> runs_;
  std::vector<std::string> errors_;
  std::map<int64_t, std::vector<float>> first_scores_;
};

class HotSwapTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = dir_.path() / "models";
    ASSERT_TRUE(test_support::WriteRandomModel(root_, "dgn", 1, 101).ok());
    auto s = TestServer::Start(TestServerConfig(root_.string()));
    ASSERT_TRUE(s.ok()) << s.status();
    server_ = *std::move(s);
    ASSERT_TRUE(server_->WaitActive("dgn", 1));
    ASSERT_TRUE(server_->WaitServing());
  }
  void TearDown() override { StopClients(); }

  void StartClients(int n) {
    stop_ = false;
    for (int i = 0; i < n; ++i) {
      clients_.push_back(std::make_unique<Client>(server_->server().address()));
      clients_.back()->Start(&stop_);
    }
  }
  void StopClients() {
    stop_ = true;
    for (auto& c : clients_) c->Join();
  }
  // Every client has had at least `n` responses from `version`.
  bool AllSaw(int64_t version, int n) {
    return WaitFor([&] {
      for (const auto& c : clients_) {
        if (c->Count(version) < n) return false;
      }
      return true;
    });
  }
  std::map<std::string, double> Metrics() {
    return test_support::ParsePrometheusText(server_->server().metrics().TextExposition());
  }
  std::optional<server::ModelRegistry::State> StateOf(int64_t version) {
    for (const auto& v : server_->server().registry().List()) {
      if (v.id.version == version) return v.state;
    }
    return std::nullopt;
  }

  test_support::ScopedTempDir dir_;
  fs::path root_;
  std::unique_ptr<TestServer> server_;
  std::atomic<bool> stop_{false};
  std::vector<std::unique_ptr<Client>> clients_;
};

TEST_F(HotSwapTest, EightClientsSeeTheVersionSwitchExactlyOnceWithNoFailedRequest) {
  StartClients(8);
  ASSERT_TRUE(AllSaw(1, 3));
  ASSERT_TRUE(test_support::WriteRandomModel(root_, "dgn", 2, 202).ok());
  ASSERT_TRUE(server_->WaitActive("dgn", 2));
  ASSERT_TRUE(AllSaw(2, 3));
  StopClients();
  for (size_t i = 0; i < clients_.size(); ++i) {
    EXPECT_TRUE(clients_[i]->errors().empty())
        << "client " << i << ": " << clients_[i]->errors().size()
        << " failed, first: " << clients_[i]->errors().front();
    const auto runs = clients_[i]->runs();
    ASSERT_EQ(runs.size(), 2u) << "client " << i << " switched " << runs.size() - 1 << " times";
    EXPECT_EQ(runs[0].first, 1);
    EXPECT_EQ(runs[1].first, 2);
  }
  // The versions really differ: their Q values for the same snapshot are not the same.
  const auto scores = clients_[0]->first_scores();
  ASSERT_TRUE(scores.count(1) && scores.count(2));
  EXPECT_NE(scores.at(1), scores.at(2));
  const auto m = Metrics();
  EXPECT_EQ(m.at("uavcr_model_swaps_total"), 2.0);  // first activation + the swap
  EXPECT_EQ(m.at(SeriesKey("uavcr_model_info", {{"name", "dgn"}, {"version", "2"}})), 1.0);
  EXPECT_EQ(m.count(SeriesKey("uavcr_model_info", {{"name", "dgn"}, {"version", "1"}})), 0u);
  EXPECT_EQ(m.at("uavcr_fallback_decisions_total"), 0.0);
  EXPECT_EQ(StateOf(1), server::ModelRegistry::State::kReady);
  EXPECT_EQ(StateOf(2), server::ModelRegistry::State::kActive);
}

TEST_F(HotSwapTest, ACorruptVersionIsRefusedAndTheOldOneKeepsServing) {
  StartClients(8);
  ASSERT_TRUE(AllSaw(1, 2));
  ASSERT_TRUE(test_support::WriteCorruptModel(root_, "dgn", 2, 202).ok());
  ASSERT_TRUE(WaitFor([&] { return StateOf(2) == server::ModelRegistry::State::kRefused; }));
  // Requests go on, all on version 1.
  const int before = clients_[0]->Count(1);
  ASSERT_TRUE(WaitFor([&] { return clients_[0]->Count(1) >= before + 5; }));
  StopClients();
  for (const auto& c : clients_) {
    EXPECT_TRUE(c->errors().empty()) << c->errors().front();
    ASSERT_EQ(c->runs().size(), 1u);
    EXPECT_EQ(c->runs()[0].first, 1);
  }
  EXPECT_EQ(server_->server().registry().Active()->id.version, 1);
  const auto m = Metrics();
  EXPECT_EQ(m.at("uavcr_model_refused_loads_total"), 1.0);
  EXPECT_EQ(m.at("uavcr_model_swaps_total"), 1.0);
  EXPECT_EQ(*test_support::CheckHealth(server_->channel()),
            grpc::health::v1::HealthCheckResponse::SERVING);
  // The refusal names the problem.
  for (const auto& v : server_->server().registry().List()) {
    if (v.id.version == 2) {
      EXPECT_NE(v.error.find("weights"), std::string::npos) << v.error;
    }
  }
}

TEST_F(HotSwapTest, RollbackIsOneCallAndPinsTheVersion) {
  ASSERT_TRUE(test_support::WriteRandomModel(root_, "dgn", 2, 202).ok());
  ASSERT_TRUE(server_->WaitActive("dgn", 2));
  StartClients(4);
  ASSERT_TRUE(AllSaw(2, 2));
  auto admin = server_->Admin();
  {
    auto ctx = ContextWithDeadline();
    uavcr::v1::RollbackResponse r;
    const grpc::Status st = admin->Rollback(ctx.get(), uavcr::v1::RollbackRequest(), &r);
    ASSERT_TRUE(st.ok()) << st.error_message();
    EXPECT_EQ(r.active().version(), 1);
    EXPECT_EQ(r.active().state(), uavcr::v1::MODEL_STATE_ACTIVE);
  }
  ASSERT_TRUE(AllSaw(1, 2));
  // A newer version does not undo the rollback...
  ASSERT_TRUE(test_support::WriteRandomModel(root_, "dgn", 3, 303).ok());
  ASSERT_TRUE(WaitFor([&] { return StateOf(3).has_value(); }));
  server_->server().source().PollNow();
  EXPECT_EQ(server_->server().registry().Active()->id.version, 1);
  {
    auto ctx = ContextWithDeadline();
    uavcr::v1::GetStatusResponse s;
    ASSERT_TRUE(admin->GetStatus(ctx.get(), uavcr::v1::GetStatusRequest(), &s).ok());
    EXPECT_FALSE(s.following_latest());
    EXPECT_EQ(s.active().version(), 1);
  }
  // ...until version 0 asks for the latest again.
  {
    auto ctx = ContextWithDeadline();
    uavcr::v1::ActivateModelRequest req;
    req.set_name("dgn");
    uavcr::v1::ActivateModelResponse r;
    const grpc::Status st = admin->ActivateModel(ctx.get(), req, &r);
    ASSERT_TRUE(st.ok()) << st.error_message();
    EXPECT_EQ(r.active().version(), 3);
    EXPECT_EQ(r.previous().version(), 1);
  }
  ASSERT_TRUE(AllSaw(3, 2));
  StopClients();
  for (const auto& c : clients_) {
    EXPECT_TRUE(c->errors().empty()) << c->errors().front();
    const auto runs = c->runs();
    ASSERT_EQ(runs.size(), 3u);
    EXPECT_EQ(runs[0].first, 2);
    EXPECT_EQ(runs[1].first, 1);
    EXPECT_EQ(runs[2].first, 3);
  }
}

TEST_F(HotSwapTest, AStreamSpansASwapAndEachMessageUsesTheModelActiveThen) {
  auto ctx = ContextWithDeadline();
  auto stream = server_->Advisory()->StreamAdvisories(ctx.get());
  uavcr::v1::GetAdvisoriesResponse r;
  ASSERT_TRUE(stream->Write(FourUavRequest("s0")));
  ASSERT_TRUE(stream->Read(&r));
  EXPECT_EQ(r.source().model_version(), 1);
  EXPECT_EQ(r.source().policy(), "dgn");
  ASSERT_TRUE(test_support::WriteRandomModel(root_, "dgn", 2, 202).ok());
  ASSERT_TRUE(server_->WaitActive("dgn", 2));
  ASSERT_TRUE(stream->Write(FourUavRequest("s1")));
  ASSERT_TRUE(stream->Read(&r));
  EXPECT_EQ(r.source().model_version(), 2);
  stream->WritesDone();
  EXPECT_TRUE(stream->Finish().ok());
}

TEST_F(HotSwapTest, DrainLetsTheCallInFlightFinishThenEndsTheStream) {
  auto ctx = ContextWithDeadline();
  auto stream = server_->Advisory()->StreamAdvisories(ctx.get());
  uavcr::v1::GetAdvisoriesResponse r;
  ASSERT_TRUE(stream->Write(FourUavRequest("before")));
  ASSERT_TRUE(stream->Read(&r));
  // The handler is done with that message (and past its drain check) once nothing is in
  // flight: from here on it waits for the next message.
  ASSERT_TRUE(WaitFor([&] { return Metrics().at("uavcr_inflight_requests") == 0.0; }));
  std::thread shutdown([&] { server_->server().Shutdown(absl::Seconds(30)); });
  // On any failure below: cancel the stream so that the shutdown does not wait for it.
  struct Joiner {
    grpc::ClientContext* ctx;
    std::thread* t;
    ~Joiner() {
      ctx->TryCancel();
      t->join();
    }
  } joiner{ctx.get(), &shutdown};
  ASSERT_TRUE(WaitFor([&] { return !server_->server().serving_state().serving(); }));
  // The stream in flight is still answered...
  ASSERT_TRUE(stream->Write(FourUavRequest("during")));
  if (!stream->Read(&r)) {
    const grpc::Status st = stream->Finish();
    FAIL() << "stream ended while draining: " << st.error_code() << " " << st.error_message();
  }
  EXPECT_EQ(r.request_id(), "during");
  // ...then ended so that the client reconnects elsewhere.
  EXPECT_FALSE(stream->Read(&r));
  const grpc::Status st = stream->Finish();
  EXPECT_EQ(st.error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_NE(st.error_message().find("shutting down"), std::string::npos);
}

TEST_F(HotSwapTest, AfterADrainNothingIsServingOrInFlight) {
  server_->server().Shutdown(absl::Seconds(30));
  const auto m = Metrics();
  EXPECT_EQ(m.at("uavcr_serving"), 0.0);
  EXPECT_EQ(m.at("uavcr_inflight_requests"), 0.0);
}

// Fallback "unavailable": NOT_SERVING and UNAVAILABLE until a model appears.
TEST(HealthTransitions, NotServingUntilAModelIsActiveWhenThereIsNoFallback) {
  test_support::ScopedTempDir dir;
  const fs::path root = dir.path() / "models";
  fs::create_directories(root);
  server::ServerConfig config = TestServerConfig(root.string());
  config.fallback = server::FallbackPolicy::kUnavailable;
  auto s = TestServer::Start(config);
  ASSERT_TRUE(s.ok()) << s.status();
  auto& server = **s;
  ASSERT_TRUE(WaitFor([&] {
    auto h = test_support::CheckHealth(server.channel(), "uavcr.v1.ResolutionAdvisory");
    return h.ok() && *h == grpc::health::v1::HealthCheckResponse::NOT_SERVING;
  }));
  EXPECT_EQ(*test_support::CheckHealth(server.channel(), ""),
            grpc::health::v1::HealthCheckResponse::NOT_SERVING);
  {
    auto ctx = ContextWithDeadline();
    uavcr::v1::GetAdvisoriesResponse r;
    const grpc::Status st = server.Advisory()->GetAdvisories(ctx.get(), FourUavRequest(), &r);
    EXPECT_EQ(st.error_code(), grpc::StatusCode::UNAVAILABLE);
    EXPECT_NE(st.error_message().find("fallback policy is \"unavailable\""), std::string::npos);
  }
  EXPECT_EQ(test_support::ParsePrometheusText(server.server().metrics().TextExposition())
                .at("uavcr_serving"),
            0.0);
  // The root exists but holds no complete version.
  EXPECT_EQ(test_support::ParsePrometheusText(server.server().metrics().TextExposition())
                .at("uavcr_model_root_usable"),
            0.0);
  ASSERT_TRUE(test_support::WriteRandomModel(root, "dgn", 4, 404).ok());
  ASSERT_TRUE(server.WaitServing());
  EXPECT_EQ(test_support::ParsePrometheusText(server.server().metrics().TextExposition())
                .at("uavcr_model_root_usable"),
            1.0);
  auto ctx = ContextWithDeadline();
  uavcr::v1::GetAdvisoriesResponse r;
  ASSERT_TRUE(server.Advisory()->GetAdvisories(ctx.get(), FourUavRequest(), &r).ok());
  EXPECT_EQ(r.source().policy(), "dgn");
  EXPECT_EQ(r.source().model_name(), "dgn");
  EXPECT_EQ(r.source().model_version(), 4);
  EXPECT_FALSE(r.source().fallback());
  EXPECT_EQ(r.advisories_size(), 4);
  for (const auto& a : r.advisories()) {
    EXPECT_EQ(a.scores_size(), 3);
    EXPECT_NE(a.action(), uavcr::v1::ADVISORY_ACTION_TRACK);
  }
  EXPECT_EQ(test_support::ParsePrometheusText(server.server().metrics().TextExposition())
                .at("uavcr_serving"),
            1.0);
}

// With the mvp fallback and a model root holding a model, the first answers already come
// from the model: SERVING waits for the first poll.
TEST(HealthTransitions, TheFirstAnswerComesFromTheModelNotTheFallback) {
  test_support::ScopedTempDir dir;
  const fs::path root = dir.path() / "models";
  ASSERT_TRUE(test_support::WriteRandomModel(root, "dgn", 1, 7).ok());
  auto s = TestServer::Start(TestServerConfig(root.string()));
  ASSERT_TRUE(s.ok()) << s.status();
  ASSERT_TRUE((*s)->WaitServing());
  auto ctx = ContextWithDeadline();
  uavcr::v1::GetAdvisoriesResponse r;
  ASSERT_TRUE((*s)->Advisory()->GetAdvisories(ctx.get(), FourUavRequest(), &r).ok());
  EXPECT_EQ(r.source().policy(), "dgn");
  EXPECT_EQ(r.source().model_version(), 1);
}

}  // namespace
}  // namespace uavcr
