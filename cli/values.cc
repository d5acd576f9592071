#include "cli/values.h"

#include <cmath>
#include <cstdio>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"

namespace uavcr::cli {
namespace {

absl::Status Bad(absl::string_view text, absl::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat("\"", text, "\" ", what));
}

// `"x" is outside [lo, hi]`, or below / above the one closed side.
template <typename T, typename Format>
absl::Status CheckRange(absl::string_view text, T x, T lo, T hi, T open_lo, T open_hi,
                        Format format) {
  if (x >= lo && x <= hi) return absl::OkStatus();
  if (lo != open_lo && hi != open_hi) {
    return Bad(text, absl::StrCat("is outside [", format(lo), ", ", format(hi), "]"));
  }
  return x < lo ? Bad(text, absl::StrCat("is below ", format(lo)))
                : Bad(text, absl::StrCat("is above ", format(hi)));
}

std::string UnitName(absl::Duration unit) {
  if (unit == absl::Seconds(1)) return "seconds";
  if (unit == absl::Milliseconds(1)) return "milliseconds";
  return absl::StrCat("units of ", absl::FormatDuration(unit));
}

}  // namespace

absl::StatusOr<int64_t> ParseInt(absl::string_view text, const IntRange& range) {
  int64_t x = 0;
  if (!absl::SimpleAtoi(text, &x)) return Bad(text, "is not an integer");
  auto format = [](int64_t v) { return absl::StrCat(v); };
  if (absl::Status s =
          CheckRange<int64_t>(text, x, range.lo, range.hi, IntRange{}.lo, IntRange{}.hi, format);
      !s.ok()) {
    return s;
  }
  return x;
}

absl::StatusOr<double> ParseDouble(absl::string_view text, const DoubleRange& range) {
  double x = 0;
  if (!absl::SimpleAtod(text, &x) || !std::isfinite(x)) return Bad(text, "is not a number");
  if (absl::Status s = CheckRange<double>(text, x, range.lo, range.hi, DoubleRange{}.lo,
                                          DoubleRange{}.hi, FormatDouble);
      !s.ok()) {
    return s;
  }
  return x;
}

bool IsBoolWord(absl::string_view text) { return ParseBool(text).ok(); }

absl::StatusOr<bool> ParseBool(absl::string_view text) {
  if (text == "true" || text == "1" || text == "yes") return true;
  if (text == "false" || text == "0" || text == "no") return false;
  return Bad(text, "is not a boolean (true/false, 1/0, yes/no)");
}

absl::StatusOr<absl::Duration> ParseDuration(absl::string_view text, const DurationForm& form) {
  absl::Duration d;
  double plain = 0;
  if (absl::SimpleAtod(text, &plain) && plain == plain) {
    d = plain * form.bare_unit;
  } else if (!absl::ParseDuration(text, &d)) {
    return Bad(text, absl::StrCat("is not a duration (e.g. 10s, 500ms, 1m30s, or a number of ",
                                  UnitName(form.bare_unit), ")"));
  }
  if (d < absl::ZeroDuration() || d == absl::InfiniteDuration() || d == -absl::InfiniteDuration()) {
    return Bad(text, "must be a finite duration >= 0");
  }
  if (absl::Status s = CheckRange<absl::Duration>(
          text, d, form.lo, form.hi, DurationForm{}.lo, DurationForm{}.hi,
          [](absl::Duration x) { return absl::FormatDuration(x); });
      !s.ok()) {
    return s;
  }
  return d;
}

std::string FormatDouble(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", x);
  double back = 0;
  if (absl::SimpleAtod(buffer, &back) && back == x) return buffer;
  std::snprintf(buffer, sizeof buffer, "%.17g", x);
  return buffer;
}

}  // namespace uavcr::cli
