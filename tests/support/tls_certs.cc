#include "tests/support/tls_certs.h"

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "absl/strings/str_cat.h"

namespace uavcr::test_support {
namespace {

// Runs a shell command with its output in `log`; true on exit status 0.
bool Run(const std::string& command, const std::filesystem::path& log) {
  const std::string full = absl::StrCat(command, " >>'", log.string(), "' 2>&1");
  return std::system(full.c_str()) == 0;
}

}  // namespace

std::string ReadFileOrEmpty(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool HaveOpenssl() { return std::system("openssl version >/dev/null 2>&1") == 0; }

absl::StatusOr<TestCertificates> MakeTestCertificates(const std::filesystem::path& dir) {
  TestCertificates c;
  c.ca_cert = dir / "ca.crt";
  c.server_cert = dir / "server.crt";
  c.server_key = dir / "server.key";
  c.client_cert = dir / "client.crt";
  c.client_key = dir / "client.key";
  c.other_ca_cert = dir / "other-ca.crt";
  const std::filesystem::path log = dir / "openssl.log";
  const std::string d = absl::StrCat("'", dir.string(), "'");
  const std::string ec = "-newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes";
  {
    std::ofstream ext(dir / "server.ext");
    ext << "subjectAltName=IP:127.0.0.1,DNS:localhost\n"
        << "basicConstraints=CA:FALSE\n"
        << "keyUsage=digitalSignature,keyEncipherment\n"
        << "extendedKeyUsage=serverAuth\n";
    std::ofstream cext(dir / "client.ext");
    cext << "basicConstraints=CA:FALSE\n"
         << "keyUsage=digitalSignature\n"
         << "extendedKeyUsage=clientAuth\n";
  }
  const std::string ca_ext =
      "-addext basicConstraints=critical,CA:TRUE -addext keyUsage=critical,keyCertSign,cRLSign";
  const std::string steps[] = {
      absl::StrCat("openssl req -x509 ", ec, " -days 2 -subj /CN=uavcr-test-ca ", ca_ext,
                   " -keyout ", d, "/ca.key -out ", d, "/ca.crt"),
      absl::StrCat("openssl req -x509 ", ec, " -days 2 -subj /CN=uavcr-other-ca ", ca_ext,
                   " -keyout ", d, "/other-ca.key -out ", d, "/other-ca.crt"),
      absl::StrCat("openssl req ", ec, " -subj /CN=localhost -keyout ", d, "/server.key -out ", d,
                   "/server.csr"),
      absl::StrCat("openssl x509 -req -in ", d, "/server.csr -CA ", d, "/ca.crt -CAkey ", d,
                   "/ca.key -CAcreateserial -days 2 -extfile ", d, "/server.ext -out ", d,
                   "/server.crt"),
      absl::StrCat("openssl req ", ec, " -subj /CN=uavcr-test-client -keyout ", d,
                   "/client.key -out ", d, "/client.csr"),
      absl::StrCat("openssl x509 -req -in ", d, "/client.csr -CA ", d, "/ca.crt -CAkey ", d,
                   "/ca.key -CAcreateserial -days 2 -extfile ", d, "/client.ext -out ", d,
                   "/client.crt"),
  };
  for (const std::string& step : steps) {
    if (!Run(step, log)) {
      return absl::InternalError(
          absl::StrCat("openssl failed: ", step, "\n", ReadFileOrEmpty(log)));
    }
  }
  c.ca_cert_pem = ReadFileOrEmpty(c.ca_cert);
  c.server_cert_pem = ReadFileOrEmpty(c.server_cert);
  c.server_key_pem = ReadFileOrEmpty(c.server_key);
  c.client_cert_pem = ReadFileOrEmpty(c.client_cert);
  c.client_key_pem = ReadFileOrEmpty(c.client_key);
  c.other_ca_cert_pem = ReadFileOrEmpty(c.other_ca_cert);
  if (c.ca_cert_pem.empty() || c.server_cert_pem.empty() || c.server_key_pem.empty() ||
      c.client_cert_pem.empty() || c.client_key_pem.empty() || c.other_ca_cert_pem.empty()) {
    return absl::InternalError(
        absl::StrCat("openssl wrote no certificate\n", ReadFileOrEmpty(log)));
  }
  return c;
}

}  // namespace uavcr::test_support
