// google.protobuf.Timestamp <-> absl::Time.
#ifndef UAVCR_SERVER_PROTO_TIME_H_
#define UAVCR_SERVER_PROTO_TIME_H_

#include <google/protobuf/timestamp.pb.h>

#include "absl/time/time.h"

namespace uavcr::server {

// True when seconds lie in [0001-01-01, 9999-12-31] and nanos in [0, 1e9), the range the
// Timestamp type documents.
bool IsValidTimestamp(const google::protobuf::Timestamp& ts);

// Precondition: IsValidTimestamp(ts).
absl::Time FromProtoTime(const google::protobuf::Timestamp& ts);
void ToProtoTime(absl::Time t, google::protobuf::Timestamp* ts);

// RFC 3339, UTC, for messages.
std::string FormatProtoTime(const google::protobuf::Timestamp& ts);

}  // namespace uavcr::server

#endif  // UAVCR_SERVER_PROTO_TIME_H_
