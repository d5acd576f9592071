// JSON text helpers shared by the report writers of the trainer and the client (the
// service's protobuf JSON comes from protobuf itself).
#ifndef UAVCR_CORE_JSON_TEXT_H_
#define UAVCR_CORE_JSON_TEXT_H_

#include <string>
#include <string_view>

namespace uavcr {

// `s` as a JSON string literal, quotes included; control characters as \uXXXX.
std::string JsonQuote(std::string_view s);

}  // namespace uavcr

#endif  // UAVCR_CORE_JSON_TEXT_H_
