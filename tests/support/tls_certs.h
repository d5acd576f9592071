// Certificates for TLS tests, made with the `openssl` command at test time: a CA, a server
// certificate for 127.0.0.1 / localhost and a client certificate, both signed by the CA,
// plus a second CA that signed nothing of these (to test refusals). EC P-256 keys, valid
// for two days.
#ifndef UAVCR_TESTS_SUPPORT_TLS_CERTS_H_
#define UAVCR_TESTS_SUPPORT_TLS_CERTS_H_

#include <filesystem>
#include <string>

#include "absl/status/statusor.h"

namespace uavcr::test_support {

struct TestCertificates {
  std::filesystem::path ca_cert;
  std::filesystem::path server_cert;
  std::filesystem::path server_key;
  std::filesystem::path client_cert;
  std::filesystem::path client_key;
  std::filesystem::path other_ca_cert;  // an unrelated CA
  // File contents (PEM) of the above.
  std::string ca_cert_pem, server_cert_pem, server_key_pem, client_cert_pem, client_key_pem,
      other_ca_cert_pem;
};

// True when `openssl` runs.
bool HaveOpenssl();

// Writes the files into `dir` (which must exist). Errors carry openssl's output.
absl::StatusOr<TestCertificates> MakeTestCertificates(const std::filesystem::path& dir);

// The whole file; "" when it cannot be read.
std::string ReadFileOrEmpty(const std::filesystem::path& path);

}  // namespace uavcr::test_support

#endif  // UAVCR_TESTS_SUPPORT_TLS_CERTS_H_
