// uavcr.v1.ModelAdmin on its own port: bearer token, paths confined to the model root,
// listing, loading, activation and status.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/support/fake_clock.h"
#include "tests/support/server_harness.h"
#include "tests/support/temp_dir.h"
#include "tests/support/test_models.h"

namespace uavcr {
namespace {

namespace fs = std::filesystem;
using test_support::TestServer;
using test_support::TestServerConfig;
using test_support::WaitFor;

constexpr char kToken[] = "s3cret-token";

class AdminServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = dir_.path() / "models";
    ASSERT_TRUE(test_support::WriteRandomModel(root_, "dgn", 1, 11).ok());
    ASSERT_TRUE(test_support::WriteRandomModel(root_, "dgn", 2, 22).ok());
    fs::create_directories(dir_.path() / "outside" / "dgn" / "9");
    const fs::path token = dir_.path() / "token";
    std::ofstream(token) << "  " << kToken << "\n";
    server::ServerConfig config = TestServerConfig(root_.string());
    config.admin_token_file = token.string();
    auto s = TestServer::Start(config);
    ASSERT_TRUE(s.ok()) << s.status();
    server_ = *std::move(s);
    ASSERT_TRUE(server_->WaitActive("dgn", 2));
    admin_ = server_->Admin();
  }

  std::unique_ptr<grpc::ClientContext> Ctx(const std::string& token = kToken) {
    auto ctx = test_support::ContextWithDeadline();
    if (!token.empty()) ctx->AddMetadata("authorization", "Bearer " + token);
    return ctx;
  }
  grpc::Status Load(const std::string& path, uavcr::v1::LoadModelResponse* r) {
    uavcr::v1::LoadModelRequest req;
    req.set_path(path);
    return admin_->LoadModel(Ctx().get(), req, r);
  }

  test_support::ScopedTempDir dir_;
  fs::path root_;
  std::unique_ptr<TestServer> server_;
  std::unique_ptr<uavcr::v1::ModelAdmin::Stub> admin_;
};

TEST_F(AdminServiceTest, CallsWithoutTheBearerTokenAreUnauthenticated) {
  uavcr::v1::ListModelsResponse r;
  grpc::Status st = admin_->ListModels(Ctx("").get(), uavcr::v1::ListModelsRequest(), &r);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_NE(st.error_message().find("authorization: Bearer"), std::string::npos);
  st = admin_->ListModels(Ctx("wrong").get(), uavcr::v1::ListModelsRequest(), &r);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  uavcr::v1::RollbackResponse rb;
  st = admin_->Rollback(Ctx("").get(), uavcr::v1::RollbackRequest(), &rb);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  uavcr::v1::ActivateModelRequest a;
  a.set_name("dgn");
  a.set_version(1);
  uavcr::v1::ActivateModelResponse ar;
  st = admin_->ActivateModel(Ctx("s3cret-tokeN").get(), a, &ar);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(server_->server().registry().Active()->id.version, 2);  // nothing changed
  st = admin_->ListModels(Ctx().get(), uavcr::v1::ListModelsRequest(), &r);
  EXPECT_TRUE(st.ok()) << st.error_message();
}

TEST_F(AdminServiceTest, ListModelsGivesStatesPathsAndMetadata) {
  uavcr::v1::ListModelsResponse r;
  ASSERT_TRUE(admin_->ListModels(Ctx().get(), uavcr::v1::ListModelsRequest(), &r).ok());
  ASSERT_EQ(r.versions_size(), 2);
  EXPECT_EQ(r.versions(0).name(), "dgn");
  EXPECT_EQ(r.versions(0).version(), 1);
  EXPECT_EQ(r.versions(0).state(), uavcr::v1::MODEL_STATE_AVAILABLE);
  EXPECT_EQ(r.versions(0).path(), "dgn/1");
  EXPECT_EQ(r.versions(0).info().feature_set(), "relative");  // read without loading
  EXPECT_EQ(r.versions(1).state(), uavcr::v1::MODEL_STATE_ACTIVE);
  EXPECT_EQ(r.versions(1).info().architecture().hidden_dim(), 16);
  EXPECT_FALSE(r.versions(1).info().weights_sha256().empty());
}

TEST_F(AdminServiceTest, LoadModelRefusesPathsOutsideTheModelRoot) {
  uavcr::v1::LoadModelResponse r;
  EXPECT_EQ(Load("/etc", &r).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(Load((root_ / "dgn" / "1").string(), &r).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  const grpc::Status up = Load("../outside/dgn/9", &r);
  EXPECT_EQ(up.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(up.error_message().find(".."), std::string::npos);
  fs::create_directory_symlink(dir_.path() / "outside", root_ / "escape");
  const grpc::Status link = Load("escape/dgn/9", &r);
  EXPECT_EQ(link.error_code(), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_NE(link.error_message().find("outside the model root"), std::string::npos);
  EXPECT_EQ(Load("dgn/7", &r).error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST_F(AdminServiceTest, LoadModelLoadsWithoutActivating) {
  uavcr::v1::LoadModelResponse r;
  const grpc::Status st = Load("dgn/1", &r);
  ASSERT_TRUE(st.ok()) << st.error_message();
  EXPECT_EQ(r.status().version(), 1);
  EXPECT_EQ(r.status().state(), uavcr::v1::MODEL_STATE_READY);
  EXPECT_EQ(server_->server().registry().Active()->id.version, 2);
  uavcr::v1::LoadModelRequest req;
  req.set_name("dgn");
  req.set_version(1);
  ASSERT_TRUE(admin_->LoadModel(Ctx().get(), req, &r).ok());
  req.set_version(0);
  EXPECT_EQ(admin_->LoadModel(Ctx().get(), req, &r).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
}

TEST_F(AdminServiceTest, ACorruptVersionIsRefusedWithTheReason) {
  ASSERT_TRUE(test_support::WriteCorruptModel(root_, "dgn", 3, 33).ok());
  uavcr::v1::LoadModelRequest req;
  req.set_name("dgn");
  req.set_version(3);
  uavcr::v1::LoadModelResponse r;
  const grpc::Status st = admin_->LoadModel(Ctx().get(), req, &r);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_NE(st.error_message().find("dgn/3"), std::string::npos) << st.error_message();
  EXPECT_NE(st.error_message().find("weights"), std::string::npos) << st.error_message();
  uavcr::v1::ListModelsResponse list;
  ASSERT_TRUE(admin_->ListModels(Ctx().get(), uavcr::v1::ListModelsRequest(), &list).ok());
  ASSERT_EQ(list.versions_size(), 3);
  EXPECT_EQ(list.versions(2).state(), uavcr::v1::MODEL_STATE_REFUSED);
  EXPECT_FALSE(list.versions(2).error().empty());
  EXPECT_EQ(server_->server().registry().Active()->id.version, 2);
  uavcr::v1::GetStatusResponse s;
  ASSERT_TRUE(admin_->GetStatus(Ctx().get(), uavcr::v1::GetStatusRequest(), &s).ok());
  EXPECT_GE(s.refused_loads_total(), 1);
}

TEST_F(AdminServiceTest, ActivateAndGetStatus) {
  uavcr::v1::ActivateModelRequest req;
  req.set_name("dgn");
  req.set_version(1);
  uavcr::v1::ActivateModelResponse r;
  ASSERT_TRUE(admin_->ActivateModel(Ctx().get(), req, &r).ok());
  EXPECT_EQ(r.active().version(), 1);
  EXPECT_EQ(r.active().state(), uavcr::v1::MODEL_STATE_ACTIVE);
  EXPECT_EQ(r.previous().version(), 2);
  EXPECT_EQ(r.previous().state(), uavcr::v1::MODEL_STATE_READY);
  uavcr::v1::GetStatusResponse s;
  ASSERT_TRUE(admin_->GetStatus(Ctx().get(), uavcr::v1::GetStatusRequest(), &s).ok());
  EXPECT_EQ(s.active().version(), 1);
  EXPECT_EQ(s.fallback_policy(), "mvp");
  EXPECT_TRUE(s.serving());
  EXPECT_EQ(s.swaps_total(), 2);
  EXPECT_FALSE(s.following_latest());
  EXPECT_FALSE(s.server_version().empty());
  EXPECT_EQ(s.model_root(), root_.string());
  EXPECT_GE(s.uptime_s(), s.active_for_s());
  EXPECT_EQ(s.model_root_state(), uavcr::v1::MODEL_ROOT_STATE_OK);
  EXPECT_EQ(s.model_root_reason(), "");
  req.set_version(42);
  EXPECT_EQ(admin_->ActivateModel(Ctx().get(), req, &r).error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST_F(AdminServiceTest, AVersionDroppedInIsActivatableAtOnce) {
  // Pin to 2, then drop 5 in and activate it before the poller would have noticed.
  uavcr::v1::ActivateModelRequest req;
  req.set_name("dgn");
  req.set_version(2);
  uavcr::v1::ActivateModelResponse r;
  ASSERT_TRUE(admin_->ActivateModel(Ctx().get(), req, &r).ok());
  ASSERT_TRUE(test_support::WriteRandomModel(root_, "dgn", 5, 55).ok());
  req.set_version(5);
  const grpc::Status st = admin_->ActivateModel(Ctx().get(), req, &r);
  ASSERT_TRUE(st.ok()) << st.error_message();
  EXPECT_EQ(server_->server().registry().Active()->id.version, 5);
}

// Status of a server whose model root gives no model: the state, and why in words.
uavcr::v1::GetStatusResponse StatusWithRoot(const std::string& model_dir) {
  auto s = TestServer::Start(TestServerConfig(model_dir));
  EXPECT_TRUE(s.ok()) << s.status();
  if (!s.ok()) return {};
  std::unique_ptr<TestServer> server = *std::move(s);
  EXPECT_TRUE(server->WaitServing());  // after the first poll
  uavcr::v1::GetStatusResponse status;
  auto ctx = test_support::ContextWithDeadline();
  EXPECT_TRUE(server->Admin()->GetStatus(ctx.get(), uavcr::v1::GetStatusRequest(), &status).ok());
  return status;
}

TEST(AdminServiceRootTest, StatusSaysWhyTheModelRootGivesNoModel) {
  test_support::ScopedTempDir dir;
  const fs::path absent = dir.path() / "absent";
  uavcr::v1::GetStatusResponse s = StatusWithRoot(absent.string());
  EXPECT_FALSE(s.has_active());
  EXPECT_EQ(s.model_root_state(), uavcr::v1::MODEL_ROOT_STATE_MISSING);
  EXPECT_EQ(s.model_root_reason(), absent.string() + " does not exist");

  const fs::path file = dir.path() / "a-file";
  std::ofstream(file) << "x\n";
  s = StatusWithRoot(file.string());
  EXPECT_EQ(s.model_root_state(), uavcr::v1::MODEL_ROOT_STATE_UNREADABLE);
  EXPECT_NE(s.model_root_reason().find("not a directory"), std::string::npos)
      << s.model_root_reason();

  fs::create_directories(dir.path() / "empty");
  s = StatusWithRoot((dir.path() / "empty").string());
  EXPECT_EQ(s.model_root_state(), uavcr::v1::MODEL_ROOT_STATE_NO_COMPLETE_VERSION);
  EXPECT_NE(s.model_root_reason().find("no complete version"), std::string::npos)
      << s.model_root_reason();

  s = StatusWithRoot("");
  EXPECT_EQ(s.model_root_state(), uavcr::v1::MODEL_ROOT_STATE_NOT_CONFIGURED);
}

TEST(AdminServiceClockTest, UptimeAndActiveForComeFromTheServerClock) {
  test_support::FakeClock clock;  // outlives the server
  test_support::ScopedTempDir dir;
  const fs::path root = dir.path() / "models";
  ASSERT_TRUE(test_support::WriteRandomModel(root, "dgn", 1, 11).ok());
  server::Server::Options options;
  options.config = TestServerConfig(root.string());
  options.clock = clock.AsFunction();
  auto s = TestServer::Start(std::move(options));
  ASSERT_TRUE(s.ok()) << s.status();
  std::unique_ptr<TestServer> server = *std::move(s);
  ASSERT_TRUE(server->WaitActive("dgn", 1));
  clock.Advance(absl::Seconds(90));
  uavcr::v1::GetStatusResponse status;
  auto ctx = test_support::ContextWithDeadline();
  ASSERT_TRUE(server->Admin()->GetStatus(ctx.get(), uavcr::v1::GetStatusRequest(), &status).ok());
  EXPECT_EQ(status.uptime_s(), 90.0);
  EXPECT_EQ(status.active_for_s(), 90.0);
}

}  // namespace
}  // namespace uavcr
