// A small streaming JSON writer for reports (uavcr-sim load / fly): objects, arrays, strings
// (escaped), integers, doubles (shortest form that reads back exactly; NaN and infinities
// become null, which JSON has no number for). Pretty-printed with two-space indents.
//
// Usage: w.BeginObject(); w.Key("rps"); w.Double(3.5); w.EndObject(); w.str().
// Not thread-safe.
#ifndef UAVCR_SIMCLIENT_JSON_WRITER_H_
#define UAVCR_SIMCLIENT_JSON_WRITER_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/json_text.h"

namespace uavcr::sim {

class JsonWriter {
 public:
  JsonWriter& BeginObject();
  JsonWriter& EndObject();
  JsonWriter& BeginArray();
  JsonWriter& EndArray();
  // Inside an object, every value is preceded by its key.
  JsonWriter& Key(std::string_view key);
  JsonWriter& String(std::string_view value);
  JsonWriter& Int(int64_t value);
  JsonWriter& Double(double value);
  JsonWriter& Bool(bool value);
  JsonWriter& Null();

  // Key + value shorthands.
  JsonWriter& Field(std::string_view key, std::string_view value) { return Key(key).String(value); }
  JsonWriter& Field(std::string_view key, const char* value) { return Key(key).String(value); }
  JsonWriter& Field(std::string_view key, int64_t value) { return Key(key).Int(value); }
  JsonWriter& Field(std::string_view key, int value) { return Key(key).Int(value); }
  JsonWriter& Field(std::string_view key, double value) { return Key(key).Double(value); }
  JsonWriter& Field(std::string_view key, bool value) { return Key(key).Bool(value); }

  // The document so far (complete once every Begin has its End), newline-terminated.
  std::string str() const { return out_ + "\n"; }

 private:
  void BeforeValue();
  void Newline();

  std::string out_;
  // One entry per open container: true while it has no element yet.
  std::vector<bool> first_;
  bool after_key_ = false;
};

// JSON string literal of `s`, quotes included.
using ::uavcr::JsonQuote;
// Shortest decimal form of `value` that parses back to the same double ("1.0", "0.25",
// "1e-07"); "null" for NaN and infinities.
std::string JsonNumber(double value);

}  // namespace uavcr::sim

#endif  // UAVCR_SIMCLIENT_JSON_WRITER_H_
