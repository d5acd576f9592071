// uavcr.v1.ResolutionAdvisory through a real in-process server on 127.0.0.1:0: every RPC,
// the table of bad inputs, policies, overrides, projection, cancellation and reflection.
// No model is loaded here: the fallback (mvp) and the baselines decide; model-backed
// behaviour is in hot_swap_test.cc.
#include <google/protobuf/unknown_field_set.h>
#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <functional>
#include <limits>
#include <set>
#include <string>

#include "absl/strings/str_cat.h"
#include "core/angles.h"
#include "core/city.h"
#include "io/uav_mapping.h"
#include "server/proto_time.h"
#include "tests/support/server_harness.h"

namespace uavcr {
namespace {

using test_support::ContextWithDeadline;
using test_support::FourUavRequest;
using test_support::QuietRequest;
using test_support::TestServer;
using test_support::TestServerConfig;
using uavcr::v1::GetAdvisoriesRequest;
using uavcr::v1::GetAdvisoriesResponse;

class AdvisoryServiceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    server::ServerConfig config = TestServerConfig();
    // Small limits so that the size checks are cheap to exercise.
    config.limits.max_uavs = 8;
    config.limits.max_candidate_pairs = 20;
    config.max_message_bytes = 64 * 1024;
    auto s = TestServer::Start(config);
    ASSERT_TRUE(s.ok()) << s.status();
    server_ = s->release();
    ASSERT_TRUE(server_->WaitServing());
  }
  static void TearDownTestSuite() {
    delete server_;
    server_ = nullptr;
  }

  grpc::Status Advise(const GetAdvisoriesRequest& request, GetAdvisoriesResponse* response) {
    auto ctx = ContextWithDeadline();
    return server_->Advisory()->GetAdvisories(ctx.get(), request, response);
  }

  static TestServer* server_;
};
TestServer* AdvisoryServiceTest::server_ = nullptr;

TEST_F(AdvisoryServiceTest, FourUavsInOneCompoundConflictEachGetAnAdvisory) {
  GetAdvisoriesResponse r;
  const grpc::Status st = Advise(FourUavRequest("req-1"), &r);
  ASSERT_TRUE(st.ok()) << st.error_message();
  EXPECT_EQ(r.request_id(), "req-1");
  // Head-on pairs A-B and C-D (LoS in 3 s) and the four perpendicular pairs already in LoS.
  ASSERT_EQ(r.conflicts_size(), 6);
  int los = 0;
  for (const auto& c : r.conflicts()) {
    los += c.los();
    EXPECT_LT(c.d_cpa_m(), 240.0);
    EXPECT_LE(c.t_in_s(), c.t_out_s());
  }
  EXPECT_EQ(los, 4);
  ASSERT_EQ(r.compound_conflicts_size(), 1);
  EXPECT_EQ(std::set<std::string>(r.compound_conflicts(0).uav_ids().begin(),
                                  r.compound_conflicts(0).uav_ids().end()),
            (std::set<std::string>{"A", "B", "C", "D"}));
  EXPECT_EQ(r.compound_conflicts(0).conflict_indices_size(), 6);
  ASSERT_EQ(r.advisories_size(), 4);
  const GetAdvisoriesRequest req = FourUavRequest();
  for (int i = 0; i < 4; ++i) {
    const auto& a = r.advisories(i);
    EXPECT_EQ(a.uav_id(), req.snapshot().uavs(i).id());
    EXPECT_EQ(a.conflict_indices_size(), 3) << a.uav_id();
    for (const int k : a.conflict_indices()) {
      const auto& c = r.conflicts(k);
      EXPECT_TRUE(c.ownship_id() == a.uav_id() || c.intruder_id() == a.uav_id());
    }
    ASSERT_EQ(a.scores_size(), 3);
    const double expected_delta = a.action() == uavcr::v1::ADVISORY_ACTION_LEFT    ? -15.0
                                  : a.action() == uavcr::v1::ADVISORY_ACTION_RIGHT ? 15.0
                                                                                   : 0.0;
    EXPECT_NEAR(a.delta_track_deg(), expected_delta, 1e-6) << a.uav_id();
    EXPECT_NEAR(AngleDiffDeg(a.target_track_deg(), req.snapshot().uavs(i).track_deg()),
                a.delta_track_deg(), 1e-9);
  }
  EXPECT_EQ(r.source().policy(), "mvp");
  EXPECT_TRUE(r.source().fallback());
  EXPECT_EQ(r.source().model_version(), 0);
  EXPECT_EQ(r.radius_m(), 240.0);
  EXPECT_EQ(r.half_height_m(), 30.0);
  EXPECT_EQ(r.lookahead_s(), 8.0);
  EXPECT_GT(r.timing().total_s(), 0.0);
  EXPECT_GE(r.timing().total_s(), r.timing().detect_s());
  // Unset snapshot time = receive time.
  EXPECT_LT(absl::AbsDuration(server::FromProtoTime(r.time()) - absl::Now()), absl::Minutes(1));
}

TEST_F(AdvisoryServiceTest, QuietTrafficGetsNoAdvisory) {
  GetAdvisoriesResponse r;
  ASSERT_TRUE(Advise(QuietRequest(), &r).ok());
  EXPECT_EQ(r.conflicts_size(), 0);
  EXPECT_EQ(r.advisories_size(), 0);
  EXPECT_EQ(r.compound_conflicts_size(), 0);
}

TEST_F(AdvisoryServiceTest, ARequestWithoutRoutesIsAnsweredAsWithResumptionOff) {
  // Clients from before routes send no route (and maybe no intended track): resumption has
  // nothing to hand back, so on (the default) and off answer alike.
  for (bool with_intended : {false, true}) {
    GetAdvisoriesRequest req = FourUavRequest();
    if (with_intended) {
      for (auto& u : *req.mutable_snapshot()->mutable_uavs()) {
        u.set_intended_track_deg(u.track_deg());
      }
    }
    GetAdvisoriesResponse on, off;
    ASSERT_TRUE(Advise(req, &on).ok());
    req.mutable_options()->set_resume(uavcr::v1::RESUME_MODE_OFF);
    ASSERT_TRUE(Advise(req, &off).ok());
    EXPECT_EQ(on.resumes(), 0);
    ASSERT_EQ(on.advisories_size(), off.advisories_size());
    ASSERT_GT(on.advisories_size(), 0);
    for (int k = 0; k < on.advisories_size(); ++k) {
      EXPECT_EQ(on.advisories(k).uav_id(), off.advisories(k).uav_id());
      EXPECT_EQ(on.advisories(k).action(), off.advisories(k).action());
      EXPECT_EQ(on.advisories(k).target_track_deg(), off.advisories(k).target_track_deg());
    }
  }
}

// A flies 30 deg right of its route north; B has passed it, 300 m west, flying south.
GetAdvisoriesRequest PastItsConflictRequest() {
  GetAdvisoriesRequest req;
  auto* a = req.mutable_snapshot()->add_uavs();
  a->set_id("A");
  a->set_latitude_deg(41.4);
  a->set_longitude_deg(2.15);
  a->set_altitude_m(100);
  a->set_track_deg(30);
  a->set_ground_speed_mps(10);
  a->set_intended_track_deg(0);
  auto* w = a->add_route();
  w->set_latitude_deg(41.45);
  w->set_longitude_deg(2.15);
  w->set_altitude_m(100);
  auto* b = req.mutable_snapshot()->add_uavs();
  *b = *a;
  b->set_id("B");
  b->clear_route();
  b->set_longitude_deg(2.15 - 300.0 / 83500.0);
  b->set_track_deg(180);
  b->set_intended_track_deg(180);
  return req;
}

TEST_F(AdvisoryServiceTest, AUavPastItsConflictIsToldToResumeTowardItsWaypoint) {
  GetAdvisoriesRequest req = PastItsConflictRequest();
  GetAdvisoriesResponse r;
  ASSERT_TRUE(Advise(req, &r).ok());
  ASSERT_EQ(r.advisories_size(), 1);
  EXPECT_EQ(r.resumes(), 1);
  EXPECT_EQ(r.advisories(0).uav_id(), "A");
  EXPECT_EQ(r.advisories(0).action(), uavcr::v1::ADVISORY_ACTION_RESUME);
  EXPECT_NEAR(AngleDiffDeg(r.advisories(0).target_track_deg(), 0.0), 0.0, 1e-3);
  EXPECT_NEAR(r.advisories(0).delta_track_deg(), -30.0, 1e-3);
  req.mutable_options()->set_resume(uavcr::v1::RESUME_MODE_OFF);
  r.Clear();
  ASSERT_TRUE(Advise(req, &r).ok());
  EXPECT_EQ(r.advisories_size(), 0);
  EXPECT_EQ(r.resumes(), 0);
}

TEST(AdvisoryServiceResumeDefaultTest, ServerResumeOffLeavesUnsetRequestsUnresumed) {
  server::ServerConfig config = TestServerConfig();
  config.resume = false;
  auto s = TestServer::Start(config);
  ASSERT_TRUE(s.ok()) << s.status();
  ASSERT_TRUE((*s)->WaitServing());
  GetAdvisoriesRequest req = PastItsConflictRequest();
  GetAdvisoriesResponse r;
  auto ctx = ContextWithDeadline();
  ASSERT_TRUE((*s)->Advisory()->GetAdvisories(ctx.get(), req, &r).ok());
  EXPECT_EQ(r.advisories_size(), 0);
  EXPECT_EQ(r.resumes(), 0);
  // A request that asks for it is still resumed.
  req.mutable_options()->set_resume(uavcr::v1::RESUME_MODE_ON);
  r.Clear();
  auto ctx2 = ContextWithDeadline();
  ASSERT_TRUE((*s)->Advisory()->GetAdvisories(ctx2.get(), req, &r).ok());
  ASSERT_EQ(r.advisories_size(), 1);
  EXPECT_EQ(r.resumes(), 1);
  EXPECT_EQ(r.advisories(0).action(), uavcr::v1::ADVISORY_ACTION_RESUME);
}

TEST_F(AdvisoryServiceTest, EmptySnapshotIsAnsweredEmpty) {
  GetAdvisoriesRequest req;
  GetAdvisoriesResponse r;
  ASSERT_TRUE(Advise(req, &r).ok());
  EXPECT_EQ(r.advisories_size(), 0);
}

TEST_F(AdvisoryServiceTest, NonCooperativeTrafficIsInTheGraphButGetsNoAdvisory) {
  GetAdvisoriesRequest req = FourUavRequest();
  req.mutable_snapshot()->mutable_uavs(1)->set_cooperative(false);  // B
  GetAdvisoriesResponse r;
  ASSERT_TRUE(Advise(req, &r).ok());
  EXPECT_EQ(r.conflicts_size(), 6);
  ASSERT_EQ(r.advisories_size(), 3);
  for (const auto& a : r.advisories()) EXPECT_NE(a.uav_id(), "B");
}

TEST_F(AdvisoryServiceTest, OmitGraphLeavesOutConflictsAndTheirIndices) {
  GetAdvisoriesRequest req = FourUavRequest();
  req.mutable_options()->set_omit_graph(true);
  GetAdvisoriesResponse r;
  ASSERT_TRUE(Advise(req, &r).ok());
  EXPECT_EQ(r.conflicts_size(), 0);
  EXPECT_EQ(r.compound_conflicts_size(), 0);
  ASSERT_EQ(r.advisories_size(), 4);
  for (const auto& a : r.advisories()) EXPECT_EQ(a.conflict_indices_size(), 0);
}

TEST_F(AdvisoryServiceTest, BaselinePoliciesCanBeAskedForByName) {
  GetAdvisoriesRequest req = FourUavRequest();
  req.mutable_options()->set_policy("none");
  // The baselines' own advisories (the shield would turn "none"'s).
  req.mutable_options()->set_shield(uavcr::v1::SHIELD_MODE_OFF);
  GetAdvisoriesResponse r;
  ASSERT_TRUE(Advise(req, &r).ok());
  EXPECT_EQ(r.source().policy(), "none");
  EXPECT_FALSE(r.source().fallback());
  for (const auto& a : r.advisories()) {
    EXPECT_EQ(a.action(), uavcr::v1::ADVISORY_ACTION_NONE);
    EXPECT_EQ(a.delta_track_deg(), 0.0);
  }
  req.mutable_options()->set_policy("mvp_continuous");
  ASSERT_TRUE(Advise(req, &r).ok());
  EXPECT_EQ(r.source().policy(), "mvp_continuous");
  ASSERT_EQ(r.advisories_size(), 4);
  for (const auto& a : r.advisories()) EXPECT_EQ(a.action(), uavcr::v1::ADVISORY_ACTION_TRACK);
}

TEST_F(AdvisoryServiceTest, TheShieldIsOnByDefaultAndSaysWhatItPredicts) {
  GetAdvisoriesResponse r;
  ASSERT_TRUE(Advise(FourUavRequest(), &r).ok());
  EXPECT_EQ(r.source().policy(), "mvp");
  EXPECT_TRUE(r.source().shield());
  EXPECT_GT(r.timing().shield_s(), 0.0);
  EXPECT_GE(r.timing().total_s(), r.timing().policy_s() + r.timing().shield_s());
  ASSERT_EQ(r.advisories_size(), 4);
  for (const auto& a : r.advisories()) {
    ASSERT_TRUE(a.has_predicted_min_separation_m()) << a.uav_id();
    EXPECT_GE(a.predicted_min_separation_m(), 0.0);
  }
  // Off on request: the proto defaults, as an older server would answer.
  GetAdvisoriesRequest req = FourUavRequest();
  req.mutable_options()->set_shield(uavcr::v1::SHIELD_MODE_OFF);
  ASSERT_TRUE(Advise(req, &r).ok());
  EXPECT_FALSE(r.source().shield());
  EXPECT_EQ(r.timing().shield_s(), 0.0);
  EXPECT_EQ(r.unresolvable_components(), 0);
  for (const auto& a : r.advisories()) {
    EXPECT_FALSE(a.has_predicted_min_separation_m());
    EXPECT_FALSE(a.shield_changed());
  }
}

TEST_F(AdvisoryServiceTest, TheShieldTurnsAHoldThatLosesSeparation) {
  GetAdvisoriesRequest req = FourUavRequest();
  req.mutable_options()->set_policy("none");
  GetAdvisoriesResponse r;
  ASSERT_TRUE(Advise(req, &r).ok());
  EXPECT_EQ(r.source().policy(), "none");
  EXPECT_TRUE(r.source().shield());
  int changed = 0;
  for (const auto& a : r.advisories()) {
    if (!a.shield_changed()) {
      EXPECT_EQ(a.action(), uavcr::v1::ADVISORY_ACTION_NONE);
      continue;
    }
    ++changed;
    // A changed advisory is a discrete turn or hold with its target track.
    const double delta = a.action() == uavcr::v1::ADVISORY_ACTION_LEFT    ? -15.0
                         : a.action() == uavcr::v1::ADVISORY_ACTION_RIGHT ? 15.0
                                                                          : 0.0;
    EXPECT_NEAR(a.delta_track_deg(), delta, 1e-6) << a.uav_id();
  }
  EXPECT_GT(changed, 0);
  // A continuous policy's changed advisories are discrete too; the kept ones stay TRACK.
  req.mutable_options()->set_policy("mvp_continuous");
  ASSERT_TRUE(Advise(req, &r).ok());
  for (const auto& a : r.advisories()) {
    EXPECT_EQ(a.action() == uavcr::v1::ADVISORY_ACTION_TRACK, !a.shield_changed()) << a.uav_id();
  }
}

TEST_F(AdvisoryServiceTest, AnUnknownShieldModeIsInvalid) {
  GetAdvisoriesRequest req = FourUavRequest();
  req.mutable_options()->set_shield(static_cast<uavcr::v1::ShieldMode>(7));
  GetAdvisoriesResponse r;
  const grpc::Status st = Advise(req, &r);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(st.error_message().find("options.shield=7"), std::string::npos) << st.error_message();
}

TEST(AdvisoryServiceShieldOff, AServerWithTheShieldOffShieldsOnlyOnRequest) {
  server::ServerConfig config = test_support::TestServerConfig();
  config.shield = false;
  auto s = TestServer::Start(config);
  ASSERT_TRUE(s.ok()) << s.status();
  ASSERT_TRUE((*s)->WaitServing());
  auto stub = (*s)->Advisory();
  GetAdvisoriesRequest req = FourUavRequest();
  GetAdvisoriesResponse r;
  ASSERT_TRUE(stub->GetAdvisories(ContextWithDeadline().get(), req, &r).ok());
  EXPECT_FALSE(r.source().shield());
  req.mutable_options()->set_shield(uavcr::v1::SHIELD_MODE_ON);
  ASSERT_TRUE(stub->GetAdvisories(ContextWithDeadline().get(), req, &r).ok());
  EXPECT_TRUE(r.source().shield());
}

TEST_F(AdvisoryServiceTest, AskingForTheDgnWithoutAModelIsUnavailable) {
  GetAdvisoriesRequest req = FourUavRequest();
  req.mutable_options()->set_policy("dgn");
  GetAdvisoriesResponse r;
  const grpc::Status st = Advise(req, &r);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_NE(st.error_message().find("no DGN model is active"), std::string::npos);
}

TEST_F(AdvisoryServiceTest, SeparationOverridesChangeTheGraphAndAreEchoed) {
  GetAdvisoriesRequest req = FourUavRequest();
  // R = 50 m: the perpendicular pairs (212 m apart, meeting at the centre after 15 s)
  // enter the zone after 15 - 50 / (10 sqrt 2) = 11.5 s and the head-on pairs after
  // (300 - 50) / 20 = 12.5 s: none within the 8 s look-ahead.
  req.mutable_options()->mutable_separation()->set_radius_m(50);
  GetAdvisoriesResponse r;
  ASSERT_TRUE(Advise(req, &r).ok());
  EXPECT_EQ(r.conflicts_size(), 0);
  EXPECT_EQ(r.radius_m(), 50.0);
  req.mutable_options()->mutable_separation()->set_lookahead_s(12);
  ASSERT_TRUE(Advise(req, &r).ok());
  EXPECT_EQ(r.conflicts_size(), 4);  // the perpendicular pairs only
  EXPECT_EQ(r.lookahead_s(), 12.0);
  // (Positions went through WGS84 and a frame centred elsewhere: sub-millimetre changes.)
  for (const auto& c : r.conflicts()) EXPECT_NEAR(c.t_cpa_s(), 15.0, 1e-3);
  // A vertical gap above the half-height separates everything.
  req = FourUavRequest();
  req.mutable_snapshot()->mutable_uavs(1)->set_altitude_m(200);
  req.mutable_snapshot()->mutable_uavs(3)->set_altitude_m(200);
  req.mutable_options()->mutable_separation()->set_half_height_m(50);
  ASSERT_TRUE(Advise(req, &r).ok());
  EXPECT_EQ(r.conflicts_size(), 2);  // A-C and B-D share an altitude
  EXPECT_EQ(r.half_height_m(), 50.0);
}

TEST_F(AdvisoryServiceTest, StatesAreProjectedToTheSnapshotTime) {
  const absl::Time t0 = absl::Now();
  uavcr::v1::DetectConflictsRequest req;
  *req.mutable_snapshot() = test_support::SnapshotAround(
      GeoPoint{41.4, 2.15, 0}, {{"W", -150, 0, 100, 90, 10}, {"E", 150, 0, 100, 270, 10}});
  server::ToProtoTime(t0, req.mutable_snapshot()->mutable_time());
  // W was measured 2 s before the snapshot time: it is 20 m further east by then.
  server::ToProtoTime(t0 - absl::Seconds(2),
                      req.mutable_snapshot()->mutable_uavs(0)->mutable_measured_at());
  uavcr::v1::DetectConflictsResponse r;
  auto ctx = ContextWithDeadline();
  ASSERT_TRUE(server_->Advisory()->DetectConflicts(ctx.get(), req, &r).ok());
  ASSERT_EQ(r.conflicts_size(), 1);
  EXPECT_NEAR(r.conflicts(0).distance_m(), 280.0, 0.05);
  EXPECT_NEAR(r.conflicts(0).t_cpa_s(), 14.0, 1e-3);
}

TEST_F(AdvisoryServiceTest, DetectConflictsGivesTheSameGraphAsGetAdvisories) {
  GetAdvisoriesResponse a;
  ASSERT_TRUE(Advise(FourUavRequest(), &a).ok());
  uavcr::v1::DetectConflictsRequest req;
  *req.mutable_snapshot() = FourUavRequest().snapshot();
  uavcr::v1::DetectConflictsResponse d;
  auto ctx = ContextWithDeadline();
  ASSERT_TRUE(server_->Advisory()->DetectConflicts(ctx.get(), req, &d).ok());
  ASSERT_EQ(d.conflicts_size(), a.conflicts_size());
  for (int i = 0; i < d.conflicts_size(); ++i) {
    EXPECT_EQ(d.conflicts(i).ownship_id(), a.conflicts(i).ownship_id());
    EXPECT_EQ(d.conflicts(i).intruder_id(), a.conflicts(i).intruder_id());
    EXPECT_DOUBLE_EQ(d.conflicts(i).t_cpa_s(), a.conflicts(i).t_cpa_s());
    EXPECT_DOUBLE_EQ(d.conflicts(i).d_cpa_m(), a.conflicts(i).d_cpa_m());
  }
  EXPECT_EQ(d.compound_conflicts_size(), 1);
  EXPECT_EQ(d.radius_m(), 240.0);
}

TEST_F(AdvisoryServiceTest, StreamAnswersEveryMessageInOrder) {
  auto ctx = ContextWithDeadline();
  auto stream = server_->Advisory()->StreamAdvisories(ctx.get());
  constexpr int kMessages = 5;
  for (int i = 0; i < kMessages; ++i) {
    GetAdvisoriesRequest req = i % 2 == 0 ? FourUavRequest() : QuietRequest();
    req.set_request_id(absl::StrCat("m", i));
    ASSERT_TRUE(stream->Write(req));
    GetAdvisoriesResponse r;
    ASSERT_TRUE(stream->Read(&r));
    EXPECT_EQ(r.request_id(), absl::StrCat("m", i));
    EXPECT_EQ(r.advisories_size(), i % 2 == 0 ? 4 : 0);
  }
  ASSERT_TRUE(stream->WritesDone());
  GetAdvisoriesResponse extra;
  EXPECT_FALSE(stream->Read(&extra));
  const grpc::Status st = stream->Finish();
  EXPECT_TRUE(st.ok()) << st.error_message();
}

TEST_F(AdvisoryServiceTest, AnInvalidStreamMessageEndsTheStreamNamingIt) {
  auto ctx = ContextWithDeadline();
  auto stream = server_->Advisory()->StreamAdvisories(ctx.get());
  ASSERT_TRUE(stream->Write(FourUavRequest("ok-0")));
  GetAdvisoriesResponse r;
  ASSERT_TRUE(stream->Read(&r));
  GetAdvisoriesRequest bad = FourUavRequest("bad-1");
  bad.mutable_snapshot()->mutable_uavs(2)->set_ground_speed_mps(-1);
  stream->Write(bad);
  EXPECT_FALSE(stream->Read(&r));
  const grpc::Status st = stream->Finish();
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(st.error_message(),
            "message 1 (request_id \"bad-1\"): uavs[2] \"C\": ground_speed_mps=-1 is negative");
}

TEST_F(AdvisoryServiceTest, ACancelledStreamEndsCleanlyOnTheServer) {
  grpc::ClientContext ctx;
  auto stream = server_->Advisory()->StreamAdvisories(&ctx);
  ASSERT_TRUE(stream->Write(FourUavRequest()));
  GetAdvisoriesResponse r;
  ASSERT_TRUE(stream->Read(&r));
  ctx.TryCancel();
  EXPECT_EQ(stream->Finish().error_code(), grpc::StatusCode::CANCELLED);
  // The handler returned: nothing is left in flight.
  EXPECT_TRUE(test_support::WaitFor([] {
    const auto m = test_support::ParsePrometheusText(server_->server().metrics().TextExposition());
    return m.count("uavcr_inflight_requests") && m.at("uavcr_inflight_requests") == 0.0;
  }));
  GetAdvisoriesResponse after;
  EXPECT_TRUE(Advise(FourUavRequest(), &after).ok());
}

TEST_F(AdvisoryServiceTest, AnExpiredDeadlineIsReportedAndTheServerCarriesOn) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() - std::chrono::seconds(1));
  GetAdvisoriesResponse r;
  EXPECT_EQ(server_->Advisory()->GetAdvisories(&ctx, FourUavRequest(), &r).error_code(),
            grpc::StatusCode::DEADLINE_EXCEEDED);
  EXPECT_TRUE(Advise(FourUavRequest(), &r).ok());
}

TEST_F(AdvisoryServiceTest, HealthSaysServingForTheServerAndTheService) {
  EXPECT_EQ(*test_support::CheckHealth(server_->channel(), ""),
            grpc::health::v1::HealthCheckResponse::SERVING);
  EXPECT_EQ(*test_support::CheckHealth(server_->channel(), "uavcr.v1.ResolutionAdvisory"),
            grpc::health::v1::HealthCheckResponse::SERVING);
  EXPECT_EQ(test_support::CheckHealth(server_->channel(), "no.such.Service").status().code(),
            absl::StatusCode::kNotFound);
}

// Server reflection, spoken with a generic stub (the reflection protos are not installed):
// ServerReflectionRequest{list_services: ""} = field 7, and the response's
// list_services_response (6) holds services (1) with names (1).
TEST_F(AdvisoryServiceTest, ReflectionListsTheServices) {
  grpc::GenericStub stub(server_->channel());
  grpc::CompletionQueue cq;
  grpc::ClientContext ctx;
  ctx.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(30)));
  auto call =
      stub.PrepareCall(&ctx, "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo", &cq);
  void* tag = nullptr;
  bool ok = false;
  auto step = [&](intptr_t expect) {
    EXPECT_TRUE(cq.Next(&tag, &ok));
    EXPECT_EQ(reinterpret_cast<intptr_t>(tag), expect);
    return ok;
  };
  call->StartCall(reinterpret_cast<void*>(1));
  ASSERT_TRUE(step(1));
  const std::string request("\x3a\x00", 2);
  grpc::Slice slice(request);
  grpc::ByteBuffer out(&slice, 1);
  call->Write(out, reinterpret_cast<void*>(2));
  ASSERT_TRUE(step(2));
  grpc::ByteBuffer in;
  call->Read(&in, reinterpret_cast<void*>(3));
  ASSERT_TRUE(step(3));
  call->WritesDone(reinterpret_cast<void*>(4));
  step(4);
  grpc::Status status;
  call->Finish(&status, reinterpret_cast<void*>(5));
  step(5);
  std::vector<grpc::Slice> slices;
  ASSERT_TRUE(in.Dump(&slices).ok());
  std::string bytes;
  for (const auto& s : slices) bytes.append(reinterpret_cast<const char*>(s.begin()), s.size());
  google::protobuf::UnknownFieldSet response;
  ASSERT_TRUE(response.ParseFromString(bytes));
  std::set<std::string> services;
  for (int i = 0; i < response.field_count(); ++i) {
    if (response.field(i).number() != 6) continue;
    google::protobuf::UnknownFieldSet list;
    ASSERT_TRUE(list.ParseFromString(response.field(i).length_delimited()));
    for (int j = 0; j < list.field_count(); ++j) {
      google::protobuf::UnknownFieldSet svc;
      ASSERT_TRUE(svc.ParseFromString(list.field(j).length_delimited()));
      for (int k = 0; k < svc.field_count(); ++k) {
        if (svc.field(k).number() == 1) services.insert(svc.field(k).length_delimited());
      }
    }
  }
  EXPECT_TRUE(services.count("uavcr.v1.ResolutionAdvisory")) << services.size();
  EXPECT_TRUE(services.count("grpc.health.v1.Health"));
}

// ---------------------------------------------------------------------------------------
// The table of bad inputs: each a change to a valid four-UAV request, the status code and
// the exact words the message must carry (the UAV and the field).
struct BadInput {
  std::string name;
  std::function<void(GetAdvisoriesRequest*)> mutate;
  grpc::StatusCode code;
  std::string message;  // a substring of the status message
};

void PrintTo(const BadInput& b, std::ostream* os) { *os << b.name; }

uavcr::v1::UavState* Uav(GetAdvisoriesRequest* r, int i) {
  return r->mutable_snapshot()->mutable_uavs(i);
}
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr auto kInvalid = grpc::StatusCode::INVALID_ARGUMENT;
constexpr auto kExhausted = grpc::StatusCode::RESOURCE_EXHAUSTED;

std::vector<BadInput> BadInputs() {
  return {
      {"RouteWaypointLatitude",
       [](auto* r) {
         for (double lat : {41.401, 91.0}) {
           auto* w = Uav(r, 3)->add_route();
           w->set_latitude_deg(lat);
           w->set_longitude_deg(2.15);
           w->set_altitude_m(100);
         }
       },
       kInvalid, "uavs[3] \"D\": route[1].latitude_deg=91 is outside [-90, 90] degrees"},
      {"UnknownResumeMode",
       [](auto* r) { r->mutable_options()->set_resume(static_cast<uavcr::v1::ResumeMode>(7)); },
       kInvalid, "options.resume=7 is not RESUME_MODE_UNSPECIFIED (0)"},
      {"LatitudeAbove90", [](auto* r) { Uav(r, 2)->set_latitude_deg(91); }, kInvalid,
       "uavs[2] \"C\": latitude_deg=91 is outside [-90, 90] degrees"},
      {"LatitudeNaN", [](auto* r) { Uav(r, 0)->set_latitude_deg(kNaN); }, kInvalid,
       "uavs[0] \"A\": latitude_deg=nan is not finite"},
      {"LongitudeBelowMinus180", [](auto* r) { Uav(r, 1)->set_longitude_deg(-181); }, kInvalid,
       "uavs[1] \"B\": longitude_deg=-181 is outside [-180, 180]"},
      {"LongitudeInfinite", [](auto* r) { Uav(r, 1)->set_longitude_deg(kInf); }, kInvalid,
       "uavs[1] \"B\": longitude_deg=inf is not finite"},
      {"AltitudeTooHigh", [](auto* r) { Uav(r, 3)->set_altitude_m(30000); }, kInvalid,
       "uavs[3] \"D\": altitude_m=30000 is outside [-500, 20000] m"},
      {"AltitudeTooLow", [](auto* r) { Uav(r, 3)->set_altitude_m(-1000); }, kInvalid,
       "uavs[3] \"D\": altitude_m=-1000 is outside"},
      {"Track360", [](auto* r) { Uav(r, 0)->set_track_deg(360); }, kInvalid,
       "uavs[0] \"A\": track_deg=360 is outside [0, 360) degrees"},
      {"TrackNegative", [](auto* r) { Uav(r, 0)->set_track_deg(-0.5); }, kInvalid,
       "uavs[0] \"A\": track_deg=-0.5 is outside"},
      {"SpeedNegative", [](auto* r) { Uav(r, 3)->set_ground_speed_mps(-2); }, kInvalid,
       "uavs[3] \"D\": ground_speed_mps=-2 is negative"},
      {"SpeedAbsurd", [](auto* r) { Uav(r, 3)->set_ground_speed_mps(340); }, kInvalid,
       "uavs[3] \"D\": ground_speed_mps=340 is above the limit of 150 m/s"},
      {"SpeedNaN", [](auto* r) { Uav(r, 3)->set_ground_speed_mps(kNaN); }, kInvalid,
       "uavs[3] \"D\": ground_speed_mps=nan is not finite"},
      {"VerticalSpeedAbsurd", [](auto* r) { Uav(r, 1)->set_vertical_speed_mps(80); }, kInvalid,
       "uavs[1] \"B\": vertical_speed_mps=80 is outside [-50, 50] m/s"},
      {"IntendedTrackOutOfRange", [](auto* r) { Uav(r, 2)->set_intended_track_deg(400); }, kInvalid,
       "uavs[2] \"C\": intended_track_deg=400 is outside [0, 360)"},
      {"IntendedTrackNaN", [](auto* r) { Uav(r, 2)->set_intended_track_deg(kNaN); }, kInvalid,
       "uavs[2] \"C\": intended_track_deg=nan is not finite"},
      {"EmptyId", [](auto* r) { Uav(r, 1)->set_id(""); }, kInvalid, "uavs[1]: id is empty"},
      {"DuplicateId", [](auto* r) { Uav(r, 3)->set_id("A"); }, kInvalid,
       "uavs[3] \"A\": id duplicates uavs[0]"},
      {"OversizeId", [](auto* r) { Uav(r, 2)->set_id(std::string(65, 'x')); }, kInvalid,
       "id is 65 bytes, more than 64"},
      {"StateTooOld",
       [](auto* r) {
         server::ToProtoTime(absl::Now() - absl::Seconds(30), Uav(r, 1)->mutable_measured_at());
       },
       kInvalid, "older than the limit of 10 s (--max-state-age)"},
      {"StateFromTheFuture",
       [](auto* r) {
         server::ToProtoTime(absl::Now() + absl::Seconds(30), Uav(r, 1)->mutable_measured_at());
       },
       kInvalid, "after the snapshot time, more than the allowed clock skew"},
      {"StateTimeInvalid", [](auto* r) { Uav(r, 0)->mutable_measured_at()->set_nanos(-5); },
       kInvalid, "uavs[0] \"A\": measured_at={seconds: 0, nanos: -5} is not a valid timestamp"},
      {"SnapshotTimeDaysOff",
       [](auto* r) {
         server::ToProtoTime(absl::Now() - absl::Hours(72), r->mutable_snapshot()->mutable_time());
       },
       kInvalid, "before the server clock, more than 86400 s (--max-snapshot-skew)"},
      {"RadiusOverrideTooSmall",
       [](auto* r) { r->mutable_options()->mutable_separation()->set_radius_m(5); }, kInvalid,
       "options.separation.radius_m=5 is outside [10, 10000] m"},
      {"HalfHeightOverrideTooSmall",
       [](auto* r) { r->mutable_options()->mutable_separation()->set_half_height_m(0.5); },
       kInvalid, "options.separation.half_height_m=0.5 is outside [1, 3000] m"},
      {"LookaheadOverrideTooLong",
       [](auto* r) { r->mutable_options()->mutable_separation()->set_lookahead_s(601); }, kInvalid,
       "options.separation.lookahead_s=601 is outside [0, 600] s"},
      {"LookaheadOverrideNaN",
       [](auto* r) { r->mutable_options()->mutable_separation()->set_lookahead_s(kNaN); }, kInvalid,
       "options.separation.lookahead_s=nan is not finite"},
      {"UnknownPolicy", [](auto* r) { r->mutable_options()->set_policy("greedy"); }, kInvalid,
       "options.policy=\"greedy\" is not one of"},
      {"FrameOriginOutOfRange",
       [](auto* r) { r->mutable_options()->mutable_frame_origin()->set_latitude_deg(100); },
       kInvalid, "options.frame_origin.latitude_deg=100 is outside [-90, 90]"},
      {"SnapshotTooWide", [](auto* r) { Uav(r, 3)->set_latitude_deg(43.0); }, kInvalid,
       "from the frame origin"},
      {"TooManyUavs",
       [](auto* r) {
         for (int i = 0; i < 5; ++i) {
           auto* u = r->mutable_snapshot()->add_uavs();
           *u = r->snapshot().uavs(0);
           u->set_id(absl::StrCat("extra-", i));
           u->set_latitude_deg(u->latitude_deg() + 0.01 * (i + 1));
         }
       },
       kExhausted, "snapshot has 9 UAVs, more than the limit of 8 (--max-uavs)"},
      {"TooDense",
       [](auto* r) {
         for (int i = 0; i < 4; ++i) {
           auto* u = r->mutable_snapshot()->add_uavs();
           *u = r->snapshot().uavs(0);
           u->set_id(absl::StrCat("stack-", i));
         }
       },
       kExhausted, "snapshot too dense: about 28 pairs of its 8 UAVs"},
      {"MessageTooLarge", [](auto* r) { r->set_request_id(std::string(100 * 1024, 'r')); },
       kExhausted, ""},
  };
}

class BadInputTest : public AdvisoryServiceTest, public ::testing::WithParamInterface<BadInput> {};

TEST_P(BadInputTest, IsRefusedWithTheRightCodeAndMessage) {
  GetAdvisoriesRequest req = FourUavRequest();
  GetParam().mutate(&req);
  GetAdvisoriesResponse r;
  const grpc::Status st = Advise(req, &r);
  EXPECT_EQ(st.error_code(), GetParam().code) << st.error_message();
  EXPECT_NE(st.error_message().find(GetParam().message), std::string::npos)
      << "message: " << st.error_message() << "\nexpected to contain: " << GetParam().message;
  // The same input through DetectConflicts is refused alike (same validation).
  if (GetParam().code == kInvalid && req.options().policy().empty()) {
    uavcr::v1::DetectConflictsRequest d;
    *d.mutable_snapshot() = req.snapshot();
    *d.mutable_options() = req.options();
    uavcr::v1::DetectConflictsResponse dr;
    auto ctx = ContextWithDeadline();
    EXPECT_EQ(server_->Advisory()->DetectConflicts(ctx.get(), d, &dr).error_code(), kInvalid);
  }
}

INSTANTIATE_TEST_SUITE_P(Table, BadInputTest, ::testing::ValuesIn(BadInputs()),
                         [](const auto& info) { return info.param.name; });

TEST_F(AdvisoryServiceTest, TheServerSurvivesTheWholeTable) {
  for (const BadInput& b : BadInputs()) {
    GetAdvisoriesRequest req = FourUavRequest();
    b.mutate(&req);
    GetAdvisoriesResponse r;
    Advise(req, &r);
  }
  GetAdvisoriesResponse r;
  EXPECT_TRUE(Advise(FourUavRequest(), &r).ok());
  EXPECT_EQ(r.advisories_size(), 4);
}

}  // namespace
}  // namespace uavcr

namespace uavcr {
namespace {

// Snapshots above --inline-max-uavs are answered on the worker pool: same answers.
TEST(WorkerPool, LargeSnapshotsAreAnsweredOnTheWorkersAlike) {
  server::ServerConfig config = test_support::TestServerConfig();
  config.inline_max_uavs = 3;  // the four-UAV request goes to the pool
  config.threads = 2;
  auto s = test_support::TestServer::Start(config);
  ASSERT_TRUE(s.ok()) << s.status();
  auto stub = (*s)->Advisory();
  GetAdvisoriesResponse r;
  ASSERT_TRUE(
      stub->GetAdvisories(test_support::ContextWithDeadline().get(), FourUavRequest(), &r).ok());
  EXPECT_EQ(r.advisories_size(), 4);
  EXPECT_EQ(r.conflicts_size(), 6);
  uavcr::v1::DetectConflictsRequest d;
  *d.mutable_snapshot() = FourUavRequest().snapshot();
  uavcr::v1::DetectConflictsResponse dr;
  ASSERT_TRUE(stub->DetectConflicts(test_support::ContextWithDeadline().get(), d, &dr).ok());
  EXPECT_EQ(dr.conflicts_size(), 6);
  auto ctx = test_support::ContextWithDeadline();
  auto stream = stub->StreamAdvisories(ctx.get());
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(stream->Write(FourUavRequest(absl::StrCat("p", i))));
    ASSERT_TRUE(stream->Read(&r));
    EXPECT_EQ(r.request_id(), absl::StrCat("p", i));
    EXPECT_EQ(r.advisories_size(), 4);
  }
  stream->WritesDone();
  EXPECT_TRUE(stream->Finish().ok());
}

// A shielded city snapshot with hundreds of UAVs in conflict, its shield spread over three
// threads, gets the answer of a server that runs it on one: the same advisories, bit for bit.
TEST(ShieldThreads, ALargeSnapshotGetsTheSameAnswerOnOneThreadOrSeveral) {
  CityParams city;
  city.uavs = 600;
  city.side_m = 12000.0;
  GetAdvisoriesRequest request;
  request.set_request_id("city");
  io::TrafficToSnapshot(GenerateCityTraffic(city, 3), request.mutable_snapshot());
  request.mutable_options()->set_policy("mvp");
  request.mutable_options()->set_shield(uavcr::v1::SHIELD_MODE_ON);
  std::vector<GetAdvisoriesResponse> answers;
  for (int threads : {1, 3}) {
    server::ServerConfig config = TestServerConfig();
    config.shield_threads = threads;
    config.limits.max_uavs = 1000;
    auto s = TestServer::Start(config);
    ASSERT_TRUE(s.ok()) << s.status();
    ASSERT_TRUE((*s)->WaitServing());
    GetAdvisoriesResponse r;
    const grpc::Status st =
        (*s)->Advisory()->GetAdvisories(test_support::ContextWithDeadline().get(), request, &r);
    ASSERT_TRUE(st.ok()) << st.error_message();
    answers.push_back(r);
    // On three threads the shield took its overlapped path (clusters formed and checked beside
    // mvp); on one, mvp decided and the shield checked after.
    const auto text = test_support::ScrapeMetrics((*s)->server().metrics_port());
    ASSERT_TRUE(text.ok()) << text.status();
    EXPECT_EQ(test_support::ParsePrometheusText(*text).at("uavcr_shield_overlapped_total"),
              threads > 1 ? 1.0 : 0.0);
  }
  const GetAdvisoriesResponse& one = answers[0];
  const GetAdvisoriesResponse& three = answers[1];
  int changed = 0;
  for (const auto& a : one.advisories()) changed += a.shield_changed() ? 1 : 0;
  EXPECT_GT(one.advisories_size(), 128);
  EXPECT_GT(changed, 0);
  ASSERT_EQ(one.advisories_size(), three.advisories_size());
  for (int i = 0; i < one.advisories_size(); ++i) {
    const auto& a = one.advisories(i);
    const auto& b = three.advisories(i);
    EXPECT_EQ(a.uav_id(), b.uav_id());
    EXPECT_EQ(a.action(), b.action()) << a.uav_id();
    EXPECT_EQ(a.target_track_deg(), b.target_track_deg()) << a.uav_id();
    EXPECT_EQ(a.shield_changed(), b.shield_changed()) << a.uav_id();
    EXPECT_EQ(a.predicted_min_separation_m(), b.predicted_min_separation_m()) << a.uav_id();
  }
  EXPECT_EQ(one.unresolvable_components(), three.unresolvable_components());
}

}  // namespace
}  // namespace uavcr
