#include "server/proto_time.h"

#include <cstdint>
#include <string>

#include "absl/strings/str_cat.h"

namespace uavcr::server {
namespace {
// 0001-01-01T00:00:00Z and 9999-12-31T23:59:59Z in Unix seconds.
constexpr int64_t kMinTimestampSeconds = -62135596800;
constexpr int64_t kMaxTimestampSeconds = 253402300799;
}  // namespace

bool IsValidTimestamp(const google::protobuf::Timestamp& ts) {
  return ts.seconds() >= kMinTimestampSeconds && ts.seconds() <= kMaxTimestampSeconds &&
         ts.nanos() >= 0 && ts.nanos() <= 999999999;
}

absl::Time FromProtoTime(const google::protobuf::Timestamp& ts) {
  return absl::FromUnixSeconds(ts.seconds()) + absl::Nanoseconds(ts.nanos());
}

void ToProtoTime(absl::Time t, google::protobuf::Timestamp* ts) {
  // Whole seconds (rounded down) and the remainder, so times far from 1970 (beyond the
  // +-292 years of int64 nanoseconds) keep their value.
  const int64_t seconds = absl::ToUnixSeconds(t);
  const int64_t nanos = absl::ToInt64Nanoseconds(t - absl::FromUnixSeconds(seconds));
  ts->set_seconds(seconds);
  ts->set_nanos(static_cast<int32_t>(nanos));
}

std::string FormatProtoTime(const google::protobuf::Timestamp& ts) {
  if (!IsValidTimestamp(ts)) {
    return absl::StrCat("{seconds: ", ts.seconds(), ", nanos: ", ts.nanos(), "}");
  }
  return absl::FormatTime("%Y-%m-%dT%H:%M:%E*SZ", FromProtoTime(ts), absl::UTCTimeZone());
}

}  // namespace uavcr::server
