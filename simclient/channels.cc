#include "simclient/channels.h"

#include <chrono>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "io/text_file.h"

namespace uavcr::sim {

absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> MakeCredentials(
    const ChannelOptions& options) {
  if (options.tls_ca_file.empty() && options.tls_cert_file.empty() &&
      options.tls_key_file.empty()) {
    return grpc::InsecureChannelCredentials();
  }
  if (options.tls_cert_file.empty() != options.tls_key_file.empty()) {
    return absl::InvalidArgumentError("--tls-cert and --tls-key go together (mutual TLS)");
  }
  grpc::SslCredentialsOptions ssl;
  if (!options.tls_ca_file.empty()) {
    auto ca = io::ReadTextFile(options.tls_ca_file);
    if (!ca.ok()) return ca.status();
    ssl.pem_root_certs = *ca;
  }
  if (!options.tls_cert_file.empty()) {
    auto cert = io::ReadTextFile(options.tls_cert_file);
    if (!cert.ok()) return cert.status();
    auto key = io::ReadTextFile(options.tls_key_file);
    if (!key.ok()) return key.status();
    ssl.pem_cert_chain = *cert;
    ssl.pem_private_key = *key;
  }
  return grpc::SslCredentials(ssl);
}

absl::StatusOr<std::vector<std::shared_ptr<grpc::Channel>>> MakeChannels(
    const std::string& target, int count, const ChannelOptions& options) {
  if (target.empty()) return absl::InvalidArgumentError("--target is empty (want HOST:PORT)");
  if (count < 1) return absl::InvalidArgumentError(absl::StrCat("--connections=", count, " < 1"));
  auto creds = MakeCredentials(options);
  if (!creds.ok()) return creds.status();
  std::vector<std::shared_ptr<grpc::Channel>> channels;
  for (int k = 0; k < count; ++k) {
    grpc::ChannelArguments args;
    args.SetInt("uavcr.sim.connection", k);
    args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
    args.SetMaxReceiveMessageSize(-1);
    args.SetMaxSendMessageSize(-1);
    if (!options.tls_server_name.empty()) args.SetSslTargetNameOverride(options.tls_server_name);
    channels.push_back(grpc::CreateCustomChannel(target, *creds, args));
  }
  return channels;
}

absl::StatusOr<std::shared_ptr<grpc::Channel>> MakeChannel(const std::string& target,
                                                           const ChannelOptions& options) {
  auto channels = MakeChannels(target, 1, options);
  if (!channels.ok()) return channels.status();
  return channels->front();
}

absl::Status WaitConnected(const std::vector<std::shared_ptr<grpc::Channel>>& channels,
                           const std::string& target, double timeout_s) {
  const auto deadline = std::chrono::system_clock::now() +
                        std::chrono::microseconds(static_cast<int64_t>(timeout_s * 1e6));
  for (size_t k = 0; k < channels.size(); ++k) {
    if (!channels[k]->WaitForConnected(deadline)) {
      return absl::UnavailableError(absl::StrCat("connection ", k, " to ", target,
                                                 " not established within ", timeout_s, " s"));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<std::string> ReadToken(const std::string& path) {
  auto text = io::ReadTextFile(path);
  if (!text.ok()) return text.status();
  std::string token(absl::StripAsciiWhitespace(*text));
  if (token.empty()) return absl::InvalidArgumentError(absl::StrCat(path, " holds no token"));
  return token;
}

}  // namespace uavcr::sim
