// `uavcr-sim admin` against an in-process uavcr-server: status and list describe what the
// server holds, activate pins and `--version 0` follows the latest again, rollback returns
// to the previous version, a refused version says why, and a missing token or a bad action
// is an error with the right exit code.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <vector>

#include "simclient/commands.h"
#include "tests/support/json_lite.h"
#include "tests/support/server_harness.h"
#include "tests/support/temp_dir.h"
#include "tests/support/test_models.h"

namespace uavcr::sim {
namespace {

using test_support::Json;
using test_support::TestServer;

struct AdminRun {
  int code = -1;
  std::string out;
  std::string err;
};

AdminRun Admin(std::vector<std::string> args) {
  args.insert(args.begin(), "admin");
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  std::ostringstream out, err;
  AdminRun r;
  r.code = AdminCommand(static_cast<int>(argv.size()), argv.data(), out, err);
  r.out = out.str();
  r.err = err.str();
  return r;
}

class AdminCommandTest : public ::testing::Test {
 protected:
  void Start(const std::string& token_file = "") {
    ASSERT_TRUE(test_support::WriteRandomModel(root_.path(), "dgn", 1, 1).ok());
    ASSERT_TRUE(test_support::WriteRandomModel(root_.path(), "dgn", 2, 2).ok());
    server::ServerConfig config = test_support::TestServerConfig(root_.path().string());
    config.admin_token_file = token_file;
    auto server = TestServer::Start(config);
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = *std::move(server);
    ASSERT_TRUE(server_->WaitServing());
    ASSERT_TRUE(server_->WaitActive("dgn", 2));
    admin_ = server_->server().admin_address();
  }

  Json JsonOf(const std::vector<std::string>& args) {
    std::vector<std::string> a = args;
    a.insert(a.end(), {"--admin", admin_, "--json"});
    const AdminRun r = Admin(a);
    EXPECT_EQ(r.code, 0) << r.err;
    return Json::Parse(r.out);
  }

  test_support::ScopedTempDir root_{"uavcr-simclient-admin"};
  std::unique_ptr<TestServer> server_;
  std::string admin_;
};

TEST_F(AdminCommandTest, StatusAndListDescribeTheServer) {
  Start();
  const Json status = JsonOf({"status"});
  EXPECT_EQ(status["active"]["name"].AsString(), "dgn");
  EXPECT_EQ(status["active"]["version"].AsString(), "2");  // int64 is a JSON string
  EXPECT_TRUE(status["following_latest"].AsBool());
  const Json list = JsonOf({"list"});
  ASSERT_EQ(list["versions"].size(), 2u);

  const AdminRun table = Admin({"status", "--admin", admin_});
  ASSERT_EQ(table.code, 0) << table.err;
  EXPECT_NE(table.out.find("active:           dgn/2 ACTIVE"), std::string::npos) << table.out;
  EXPECT_EQ(table.out.find("WARNING"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("following latest: yes"), std::string::npos) << table.out;
  const AdminRun rows = Admin({"list", "--admin", admin_});
  ASSERT_EQ(rows.code, 0) << rows.err;
  EXPECT_NE(rows.out.find("ACTIVE"), std::string::npos) << rows.out;
}

TEST_F(AdminCommandTest, ActivatePinsRollbackReturnsAndVersionZeroFollowsTheLatest) {
  Start();
  const AdminRun activate =
      Admin({"activate", "--admin", admin_, "--name", "dgn", "--version", "1"});
  ASSERT_EQ(activate.code, 0) << activate.err;
  EXPECT_NE(activate.out.find("active dgn/1"), std::string::npos) << activate.out;
  EXPECT_NE(activate.out.find("previous dgn/2"), std::string::npos) << activate.out;
  Json status = JsonOf({"status"});
  EXPECT_EQ(status["active"]["version"].AsString(), "1");
  EXPECT_FALSE(status["following_latest"].AsBool());

  const AdminRun back = Admin({"rollback", "--admin", admin_});
  ASSERT_EQ(back.code, 0) << back.err;
  EXPECT_NE(back.out.find("active dgn/2"), std::string::npos) << back.out;

  ASSERT_EQ(Admin({"activate", "--admin", admin_, "--name", "dgn", "--version", "1"}).code, 0);
  const AdminRun latest = Admin({"activate", "--admin", admin_, "--version", "0"});
  ASSERT_EQ(latest.code, 0) << latest.err;
  EXPECT_NE(latest.out.find("following the latest version"), std::string::npos) << latest.out;
  status = JsonOf({"status"});
  EXPECT_EQ(status["active"]["version"].AsString(), "2");
  EXPECT_TRUE(status["following_latest"].AsBool());
}

TEST_F(AdminCommandTest, ARefusedLoadSaysWhyAndTheActiveVersionKeepsServing) {
  Start();
  ASSERT_TRUE(test_support::WriteCorruptModel(root_.path(), "dgn", 3, 3).ok());
  const AdminRun load = Admin({"load", "--admin", admin_, "--name", "dgn", "--version", "3"});
  EXPECT_EQ(load.code, 1);
  EXPECT_NE(load.err.find("uavcr-sim admin load: "), std::string::npos) << load.err;
  EXPECT_EQ(JsonOf({"status"})["active"]["version"].AsString(), "2");

  const AdminRun ok = Admin({"load", "--admin", admin_, "--path", "dgn/1"});
  ASSERT_EQ(ok.code, 0) << ok.err;
  EXPECT_NE(ok.out.find("loaded dgn/1"), std::string::npos) << ok.out;
}

TEST_F(AdminCommandTest, TheTokenIsSentAndItsAbsenceIsReported) {
  const std::string token_file = (root_.path() / "token").string();
  std::ofstream(token_file) << "s3cret\n";
  Start(token_file);
  const AdminRun without = Admin({"status", "--admin", admin_});
  EXPECT_EQ(without.code, 1);
  EXPECT_NE(without.err.find("UNAUTHENTICATED"), std::string::npos) << without.err;
  const AdminRun with = Admin({"status", "--admin", admin_, "--admin-token-file", token_file});
  EXPECT_EQ(with.code, 0) << with.err;
}

TEST(AdminCommandRootTest, StatusWarnsWhenTheModelRootGivesNoModel) {
  test_support::ScopedTempDir dir("uavcr-simclient-admin-root");
  const std::string absent = (dir.path() / "absent").string();
  auto server = TestServer::Start(test_support::TestServerConfig(absent));
  ASSERT_TRUE(server.ok()) << server.status();
  ASSERT_TRUE((*server)->WaitServing());
  const std::string admin = (*server)->server().admin_address();

  const AdminRun table = Admin({"status", "--admin", admin});
  ASSERT_EQ(table.code, 0) << table.err;
  EXPECT_NE(table.out.find("WARNING:          model root MISSING: " + absent +
                           " does not exist; no model can be loaded, the fallback policy (mvp) "
                           "answers"),
            std::string::npos)
      << table.out;
  const AdminRun json = Admin({"status", "--admin", admin, "--json"});
  ASSERT_EQ(json.code, 0) << json.err;
  const Json status = Json::Parse(json.out);
  EXPECT_EQ(status["model_root_state"].AsString(), "MODEL_ROOT_STATE_MISSING");
  EXPECT_EQ(status["model_root_reason"].AsString(), absent + " does not exist");
}

TEST(AdminCommandUsageTest, BadActionsAndFlagsAreUsageErrors) {
  EXPECT_EQ(Admin({}).code, 2);
  const AdminRun unknown = Admin({"promote"});
  EXPECT_EQ(unknown.code, 2);
  EXPECT_NE(unknown.err.find("unknown action \"promote\""), std::string::npos) << unknown.err;
  EXPECT_EQ(Admin({"load"}).code, 2);  // neither --name/--version nor --path
  EXPECT_EQ(Admin({"activate", "--version", "-1"}).code, 2);
  EXPECT_EQ(Admin({"activate", "--version", "3"}).code, 2);  // no --name
  EXPECT_EQ(Admin({"status", "--bogus"}).code, 2);
  // Nobody listens: a failure naming the target within the connect timeout.
  const AdminRun nobody = Admin({"status", "--admin", "127.0.0.1:1", "--connect-timeout", "0.5"});
  EXPECT_EQ(nobody.code, 1);
  EXPECT_NE(nobody.err.find("127.0.0.1:1"), std::string::npos) << nobody.err;
  const AdminRun help = Admin({"--help"});
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("rollback"), std::string::npos);
  EXPECT_EQ(Admin({"load", "--help"}).code, 0);
}

}  // namespace
}  // namespace uavcr::sim
