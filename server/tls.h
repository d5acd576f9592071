// Transport security of the public and admin ports: TLS from --tls-cert/--tls-key, mutual
// TLS when --tls-client-ca is given (clients must present a certificate that CA signed),
// plaintext otherwise.
#ifndef UAVCR_SERVER_TLS_H_
#define UAVCR_SERVER_TLS_H_

#include <grpcpp/security/server_credentials.h>

#include <memory>
#include <string>

#include "absl/status/statusor.h"

namespace uavcr::server {

struct TlsFiles {
  std::string cert;       // PEM chain
  std::string key;        // PEM private key
  std::string client_ca;  // PEM bundle; "" = no client certificates asked for

  bool enabled() const { return !cert.empty(); }
};

// Reads the files (errors name the file) and builds the credentials; insecure ones when
// `files` is empty.
absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> MakeServerCredentials(
    const TlsFiles& files);

}  // namespace uavcr::server

#endif  // UAVCR_SERVER_TLS_H_
