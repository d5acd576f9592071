// The text forms of command-line values (flags and their environment variables), one
// reading for every binary: integers and numbers within bounds, booleans, durations with
// units. Errors speak of the value alone (`"x" is not an integer`); the flag table
// (cli/flag_table.h) puts the flag or variable name in front.
#ifndef UAVCR_CLI_VALUES_H_
#define UAVCR_CLI_VALUES_H_

#include <cstdint>
#include <limits>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"

namespace uavcr::cli {

// Closed bounds; the defaults leave a side open.
struct IntRange {
  int64_t lo = std::numeric_limits<int64_t>::min();
  int64_t hi = std::numeric_limits<int64_t>::max();
};
struct DoubleRange {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
};
// A duration flag: the unit of a plain number (seconds unless said otherwise), and closed
// bounds (never negative, never infinite).
struct DurationForm {
  absl::Duration bare_unit = absl::Seconds(1);
  absl::Duration lo = absl::ZeroDuration();
  absl::Duration hi = absl::InfiniteDuration();
};

// A whole decimal number within `range`.
absl::StatusOr<int64_t> ParseInt(absl::string_view text, const IntRange& range = {});
// A finite number within `range`.
absl::StatusOr<double> ParseDouble(absl::string_view text, const DoubleRange& range = {});
// true/false, 1/0, yes/no.
absl::StatusOr<bool> ParseBool(absl::string_view text);
bool IsBoolWord(absl::string_view text);
// "500ms", "5s", "1m30s", "2h" (absl::ParseDuration's units: ns us ms s m h), or a plain
// number of `form.bare_unit`s; finite, within the form's bounds.
absl::StatusOr<absl::Duration> ParseDuration(absl::string_view text, const DurationForm& form = {});

// The shortest of "%g" and "%.17g" that reads back as `x` ("0.96", "0.0001", "200000").
// Durations print as absl::FormatDuration does ("2s", "500ms", "1m30s", "24h").
std::string FormatDouble(double x);

}  // namespace uavcr::cli

#endif  // UAVCR_CLI_VALUES_H_
