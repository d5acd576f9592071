// The one JSON form of uavcr.v1 messages in files: protobuf's JSON mapping with the proto
// field names, every primitive field printed, indented. Model metadata (model.json) and
// scenario sets use it, so a file written by one tool reads in every other.
#ifndef UAVCR_IO_MESSAGE_JSON_H_
#define UAVCR_IO_MESSAGE_JSON_H_

#include <google/protobuf/message.h>

#include <string>
#include <string_view>

#include "absl/status/status.h"

namespace uavcr::io {

// Doubles print in their shortest exact form, so message -> JSON -> message is exact.
std::string MessageToJson(const google::protobuf::Message& message);

enum class UnknownFields {
  kReject,  // a typo in a hand-written file is an error, not a silently ignored field
  kIgnore,  // for files newer writers may extend (model metadata)
};
// INVALID_ARGUMENT naming the message type and protobuf's reason.
absl::Status JsonToMessage(std::string_view json, google::protobuf::Message* message,
                           UnknownFields unknown = UnknownFields::kReject);

}  // namespace uavcr::io

#endif  // UAVCR_IO_MESSAGE_JSON_H_
