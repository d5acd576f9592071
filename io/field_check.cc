#include "io/field_check.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace uavcr::io {

absl::Status CheckFinite(absl::string_view where, absl::string_view field, double value) {
  if (std::isfinite(value)) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat(where, field, "=", value, " is not finite"));
}

absl::Status CheckRange(absl::string_view where, absl::string_view field, double value, double lo,
                        double hi, absl::string_view unit) {
  if (absl::Status s = CheckFinite(where, field, value); !s.ok()) return s;
  if (value >= lo && value <= hi) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat(where, field, "=", value, " is outside [", lo, ", ", hi, "]", unit));
}

}  // namespace uavcr::io
