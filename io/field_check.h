// The checks of one numeric field that every reader of the project's messages makes in the
// same words: the service's request validation (server/validate.h), routes
// (io/route_check.h) and scenario files (io/scenario_file.h). So a bad value reads alike
// wherever it is refused:
//   uavs[2] "U2": latitude_deg=91 is outside [-90, 90] degrees
//
// `where` is the caller's prefix (the UAV, the scenario; may be empty) and `field` the
// field's path after it, kept apart so that a check that passes builds no string.
//
// Pure functions; thread-safe.
#ifndef UAVCR_IO_FIELD_CHECK_H_
#define UAVCR_IO_FIELD_CHECK_H_

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace uavcr::io {

// INVALID_ARGUMENT "<where><field>=<value> is not finite" for NaN and infinities.
absl::Status CheckFinite(absl::string_view where, absl::string_view field, double value);

// Finite and within [lo, hi], else INVALID_ARGUMENT
// "<where><field>=<value> is outside [<lo>, <hi>]<unit>" (unit with its leading space).
absl::Status CheckRange(absl::string_view where, absl::string_view field, double value, double lo,
                        double hi, absl::string_view unit = "");

}  // namespace uavcr::io

#endif  // UAVCR_IO_FIELD_CHECK_H_
