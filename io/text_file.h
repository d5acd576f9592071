// Whole-file reads and writes with the path in every error, for the JSON and text files the
// tools write (scenario sets, reports, pictures).
#ifndef UAVCR_IO_TEXT_FILE_H_
#define UAVCR_IO_TEXT_FILE_H_

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace uavcr::io {

// NOT_FOUND when the file cannot be opened, DATA_LOSS when reading fails.
absl::StatusOr<std::string> ReadTextFile(const std::string& path);
// Truncates; PERMISSION_DENIED when the file cannot be opened, DATA_LOSS when writing fails.
absl::Status WriteTextFile(const std::string& path, std::string_view text);
// Writes each (file name, text) of `files` into `dir`, created with its parents when missing
// (PERMISSION_DENIED when it cannot be), stopping at the first file that fails.
absl::Status WriteTextFiles(const std::string& dir,
                            const std::vector<std::pair<std::string, std::string>>& files);

}  // namespace uavcr::io

#endif  // UAVCR_IO_TEXT_FILE_H_
