// gRPC channels to the service: plaintext or TLS (optionally mutual), and K distinct
// connections for the load test. Channels that differ in a channel argument never share a
// subchannel, so K channels made here are K TCP connections (each also uses a local
// subchannel pool).
#ifndef UAVCR_SIMCLIENT_CHANNELS_H_
#define UAVCR_SIMCLIENT_CHANNELS_H_

#include <grpcpp/grpcpp.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "cli/flag_table.h"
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

// Adds the TLS flags of a command, <prefix>-ca, -cert, -key and -server-name, to `table`;
// they fill the ChannelOptions that `field` (a member pointer or accessor) reaches.
template <typename Options, typename F>
void AddTlsFlags(cli::FlagTable<Options>& table, F field, const std::string& prefix = "tls") {
  auto part = [field](std::string ChannelOptions::*member) {
    return [field, member](Options& o) -> std::string& { return std::invoke(field, o).*member; };
  };
  table
      .String(prefix + "-ca", "FILE",
              "PEM file of the CA that signed the server's certificate (enables TLS)",
              part(&ChannelOptions::tls_ca_file))
      .String(prefix + "-cert", "FILE", "PEM client certificate (mutual TLS)",
              part(&ChannelOptions::tls_cert_file))
      .String(prefix + "-key", "FILE", "PEM client private key (mutual TLS)",
              part(&ChannelOptions::tls_key_file))
      .String(prefix + "-server-name", "NAME",
              "name the server certificate must carry, when it is not the target's host",
              part(&ChannelOptions::tls_server_name));
}

// The bearer token of the admin port: the file's content without surrounding whitespace.
absl::StatusOr<std::string> ReadToken(const std::string& path);

}  // namespace uavcr::sim

#endif  // UAVCR_SIMCLIENT_CHANNELS_H_
