// The one JSON writer of the reports every front door prints (uavcr-train eval,
// uavcr-baselines, uavcr-sim load / fly / admin): objects, arrays, strings (escaped),
// integers, doubles. One spelling of every number: a double is written in the shortest form
// that reads back exactly ("0.25", "1.0", "1e-07"), and a value that is not a number (NaN, an
// infinity: "no value", such as the minimum separation of an episode without any pair) is
// null. Pretty-printed with two-space indents.
//
// Usage: w.BeginObject(); w.Key("rps"); w.Double(3.5); w.EndObject(); w.str().
// Not thread-safe. Core types only (the standard library).
#ifndef UAVCR_REPORT_JSON_WRITER_H_
#define UAVCR_REPORT_JSON_WRITER_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace uavcr::report {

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
  JsonWriter& Uint(uint64_t value);
  JsonWriter& Double(double value);
  JsonWriter& Bool(bool value);
  JsonWriter& Null();

  // Key + value shorthands.
  JsonWriter& Field(std::string_view key, std::string_view value) { return Key(key).String(value); }
  JsonWriter& Field(std::string_view key, const char* value) { return Key(key).String(value); }
  JsonWriter& Field(std::string_view key, int64_t value) { return Key(key).Int(value); }
  JsonWriter& Field(std::string_view key, uint64_t value) { return Key(key).Uint(value); }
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

// `s` as a JSON string literal, quotes included; control characters as \uXXXX.
std::string JsonQuote(std::string_view s);
// The writer's spelling of a double: the shortest decimal form that parses back to the same
// value, with a "." or an exponent ("3.0", not "3"); "null" for NaN and infinities.
std::string JsonNumber(double value);

}  // namespace uavcr::report

#endif  // UAVCR_REPORT_JSON_WRITER_H_
