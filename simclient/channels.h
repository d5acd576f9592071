// gRPC channels to the service: plaintext or TLS (optionally mutual), and K distinct
// connections for the load test. Channels that differ in a channel argument never share a
// subchannel, so K channels made here are K TCP connections (each also uses a local
// subchannel pool).
#ifndef UAVCR_SIMCLIENT_CHANNELS_H_
#define UAVCR_SIMCLIENT_CHANNELS_H_

#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "cli/flags.h"

namespace uavcr::sim {

struct ChannelOptions {
  // PEM file paths; all empty = plaintext. ca alone = TLS checking the server; ca + cert +
  // key = mutual TLS.
  std::string tls_ca_file;
  std::string tls_cert_file;
  std::string tls_key_file;
  // Name the server certificate must carry when it differs from the target host.
  std::string tls_server_name;
};

absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> MakeCredentials(
    const ChannelOptions& options);

// `count` channels to `target`; connection k carries the argument uavcr.sim.connection=k.
absl::StatusOr<std::vector<std::shared_ptr<grpc::Channel>>> MakeChannels(
    const std::string& target, int count, const ChannelOptions& options);
absl::StatusOr<std::shared_ptr<grpc::Channel>> MakeChannel(const std::string& target,
                                                           const ChannelOptions& options);

// Waits until every channel is connected (or `timeout_s` passes). Fails naming the target.
absl::Status WaitConnected(const std::vector<std::shared_ptr<grpc::Channel>>& channels,
                           const std::string& target, double timeout_s);

// The TLS flags of a command: <prefix>-ca, -cert, -key, -server-name; and their values.
void DefineTls(cli::Flags* flags, const std::string& prefix = "tls");
ChannelOptions TlsOptions(const cli::Flags& flags, const std::string& prefix = "tls");

// The bearer token of the admin port: the file's content without surrounding whitespace.
absl::StatusOr<std::string> ReadToken(const std::string& path);

}  // namespace uavcr::sim

#endif  // UAVCR_SIMCLIENT_CHANNELS_H_
