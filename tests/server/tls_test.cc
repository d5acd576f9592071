// TLS and mutual TLS on the public and admin ports, with certificates made by openssl.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include "tests/support/server_harness.h"
#include "tests/support/temp_dir.h"
#include "tests/support/tls_certs.h"

namespace uavcr {
namespace {

using test_support::FourUavRequest;
using test_support::TestServer;
using test_support::TestServerConfig;

std::shared_ptr<grpc::Channel> SecureChannel(const std::string& address, const std::string& ca,
                                             const std::string& cert = "",
                                             const std::string& key = "") {
  grpc::SslCredentialsOptions o;
  o.pem_root_certs = ca;
  o.pem_cert_chain = cert;
  o.pem_private_key = key;
  grpc::ChannelArguments args;
  // The certificate names localhost and 127.0.0.1; check the name explicitly.
  args.SetSslTargetNameOverride("localhost");
  return grpc::CreateCustomChannel(address, grpc::SslCredentials(o), args);
}

grpc::Status Advise(const std::shared_ptr<grpc::Channel>& channel) {
  auto stub = uavcr::v1::ResolutionAdvisory::NewStub(channel);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
  uavcr::v1::GetAdvisoriesResponse r;
  return stub->GetAdvisories(&ctx, FourUavRequest(), &r);
}

grpc::Status AdminStatus(const std::shared_ptr<grpc::Channel>& channel) {
  auto stub = uavcr::v1::ModelAdmin::NewStub(channel);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
  uavcr::v1::GetStatusResponse r;
  return stub->GetStatus(&ctx, uavcr::v1::GetStatusRequest(), &r);
}

class TlsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!test_support::HaveOpenssl()) GTEST_SKIP() << "openssl is not installed";
    auto certs = test_support::MakeTestCertificates(dir_.path());
    ASSERT_TRUE(certs.ok()) << certs.status();
    certs_ = *certs;
  }
  std::unique_ptr<TestServer> Start(bool mutual) {
    server::ServerConfig config = TestServerConfig();
    config.tls_cert = certs_.server_cert.string();
    config.tls_key = certs_.server_key.string();
    if (mutual) config.tls_client_ca = certs_.ca_cert.string();
    auto s = TestServer::Start(config);
    EXPECT_TRUE(s.ok()) << s.status();
    return s.ok() ? *std::move(s) : nullptr;
  }
  test_support::ScopedTempDir dir_;
  test_support::TestCertificates certs_;
};

TEST_F(TlsTest, ClientsThatTrustTheCaAreServedOnBothPorts) {
  auto s = Start(false);
  ASSERT_NE(s, nullptr);
  const auto channel = SecureChannel(s->server().address(), certs_.ca_cert_pem);
  const grpc::Status st = Advise(channel);
  EXPECT_TRUE(st.ok()) << st.error_message();
  EXPECT_TRUE(AdminStatus(SecureChannel(s->server().admin_address(), certs_.ca_cert_pem)).ok());
  auto health = test_support::CheckHealth(channel);
  ASSERT_TRUE(health.ok()) << health.status();
}

TEST_F(TlsTest, PlaintextAndUntrustingClientsAreRefused) {
  auto s = Start(false);
  ASSERT_NE(s, nullptr);
  EXPECT_FALSE(
      Advise(grpc::CreateChannel(s->server().address(), grpc::InsecureChannelCredentials())).ok());
  EXPECT_FALSE(AdminStatus(grpc::CreateChannel(s->server().admin_address(),
                                               grpc::InsecureChannelCredentials()))
                   .ok());
  EXPECT_FALSE(Advise(SecureChannel(s->server().address(), certs_.other_ca_cert_pem)).ok());
}

TEST_F(TlsTest, MutualTlsNeedsAClientCertificateFromTheCa) {
  auto s = Start(true);
  ASSERT_NE(s, nullptr);
  EXPECT_FALSE(Advise(SecureChannel(s->server().address(), certs_.ca_cert_pem)).ok());
  const grpc::Status st = Advise(SecureChannel(s->server().address(), certs_.ca_cert_pem,
                                               certs_.client_cert_pem, certs_.client_key_pem));
  EXPECT_TRUE(st.ok()) << st.error_message();
  EXPECT_TRUE(AdminStatus(SecureChannel(s->server().admin_address(), certs_.ca_cert_pem,
                                        certs_.client_cert_pem, certs_.client_key_pem))
                  .ok());
  // A self-signed certificate the CA never signed does not pass either.
  EXPECT_FALSE(
      Advise(SecureChannel(s->server().address(), certs_.ca_cert_pem, certs_.other_ca_cert_pem,
                           test_support::ReadFileOrEmpty(dir_.path() / "other-ca.key")))
          .ok());
}

TEST_F(TlsTest, MissingCertificateFilesStopTheStartWithTheFlagNamed) {
  server::ServerConfig config = TestServerConfig();
  config.tls_cert = (dir_.path() / "missing.crt").string();
  config.tls_key = certs_.server_key.string();
  auto s = server::Server::Start(server::Server::Options{config, nullptr, nullptr, nullptr});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("--tls-cert"), absl::string_view::npos) << s.status();
}

}  // namespace
}  // namespace uavcr
