// Whole-file reads and writes with the path in every error, for the JSON and text files the
// tools write (scenario sets, reports, pictures).
#ifndef UAVCR_IO_TEXT_FILE_H_
#define UAVCR_IO_TEXT_FILE_H_

#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace uavcr::io {

// NOT_FOUND when the file cannot be opened, DATA_LOSS when reading fails.
absl::StatusOr<std::string> ReadTextFile(const std::string& path);
// Truncates; PERMISSION_DENIED when the file cannot be opened, DATA_LOSS when writing fails.
absl::Status WriteTextFile(const std::string& path, std::string_view text);

}  // namespace uavcr::io

#endif  // UAVCR_IO_TEXT_FILE_H_
