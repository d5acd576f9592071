#include "server/status_util.h"

#include <array>
#include <string>

namespace uavcr::server {

grpc::Status ToGrpcStatus(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  const int code = static_cast<int>(status.code());
  if (code <= 0 || code >= kNumStatusCodes) {
    return grpc::Status(grpc::StatusCode::UNKNOWN, std::string(status.message()));
  }
  return grpc::Status(static_cast<grpc::StatusCode>(code), std::string(status.message()));
}

absl::Status FromGrpcStatus(const grpc::Status& status) {
  if (status.ok()) return absl::OkStatus();
  const int code = static_cast<int>(status.error_code());
  if (code <= 0 || code >= kNumStatusCodes) {
    return absl::UnknownError(status.error_message());
  }
  return absl::Status(static_cast<absl::StatusCode>(code), status.error_message());
}

std::string_view StatusCodeName(grpc::StatusCode code) {
  // gRPC's codes are abseil's, so abseil's names; built once, as metrics and logs ask per
  // request.
  static const std::array<std::string, kNumStatusCodes> kNames = [] {
    std::array<std::string, kNumStatusCodes> names;
    for (int i = 0; i < kNumStatusCodes; ++i) {
      names[i] = absl::StatusCodeToString(static_cast<absl::StatusCode>(i));
    }
    return names;
  }();
  const int i = static_cast<int>(code);
  if (i < 0 || i >= kNumStatusCodes) return kNames[static_cast<int>(grpc::StatusCode::UNKNOWN)];
  return kNames[i];
}

}  // namespace uavcr::server
