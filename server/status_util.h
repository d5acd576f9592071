// The one place where statuses cross between absl (core, the model store, server internals)
// and gRPC (the wire). The numeric codes of absl::StatusCode and grpc::StatusCode are the
// canonical ones and agree, so the conversion keeps code and message as they are.
#ifndef UAVCR_SERVER_STATUS_UTIL_H_
#define UAVCR_SERVER_STATUS_UTIL_H_

#include <grpcpp/support/status.h>

#include <string_view>

#include "absl/status/status.h"

namespace uavcr::server {

grpc::Status ToGrpcStatus(const absl::Status& status);
absl::Status FromGrpcStatus(const grpc::Status& status);

// "OK", "CANCELLED", ..., "UNAUTHENTICATED" (the canonical names, used as metric labels);
// "UNKNOWN" for a value outside the canonical range.
std::string_view StatusCodeName(grpc::StatusCode code);

// Number of canonical codes (OK = 0 .. UNAUTHENTICATED = 16).
inline constexpr int kNumStatusCodes = 17;

}  // namespace uavcr::server

#endif  // UAVCR_SERVER_STATUS_UTIL_H_
