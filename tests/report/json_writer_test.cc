#include "report/json_writer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>

namespace uavcr::report {
namespace {

TEST(JsonNumberTest, DoublesReadBackExactlyAndLookLikeDoubles) {
  for (double v : {0.0, 1.0, -2.5, 0.1, 1.0 / 3.0, 6.02214076e23, 1e-7, 123456789.123456789}) {
    const std::string s = JsonNumber(v);
    EXPECT_EQ(std::strtod(s.c_str(), nullptr), v) << s;
    EXPECT_NE(s.find_first_of(".eE"), std::string::npos) << s;
  }
  EXPECT_EQ(JsonNumber(std::numeric_limits<double>::quiet_NaN()), "null");
  EXPECT_EQ(JsonNumber(std::numeric_limits<double>::infinity()), "null");
}

TEST(JsonQuoteTest, EscapesQuotesBackslashesAndControlCharacters) {
  EXPECT_EQ(JsonQuote("a\"b\\c\nd\x01"), "\"a\\\"b\\\\c\\nd\\u0001\"");
}

TEST(JsonWriterTest, NestedObjectsAndArraysAreSeparatedAndIndented) {
  JsonWriter j;
  j.BeginObject();
  j.Field("method", "health");
  j.Field("requests", int64_t{3});
  j.Field("seed", uint64_t{18446744073709551615ULL});
  j.Key("latency_ms").BeginObject().Field("p50", 0.25).EndObject();
  j.Key("list").BeginArray().Int(1).Int(2).EndArray();
  j.Key("empty").BeginObject().EndObject();
  j.EndObject();
  EXPECT_EQ(j.str(),
            "{\n"
            "  \"method\": \"health\",\n"
            "  \"requests\": 3,\n"
            "  \"seed\": 18446744073709551615,\n"
            "  \"latency_ms\": {\n"
            "    \"p50\": 0.25\n"
            "  },\n"
            "  \"list\": [\n"
            "    1,\n"
            "    2\n"
            "  ],\n"
            "  \"empty\": {}\n"
            "}\n");
}

}  // namespace
}  // namespace uavcr::report
