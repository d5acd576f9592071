// The weights file (weights.bin of a model version): named float32 matrices, little-endian.
//
//   "UAVCRW01"                           8 bytes magic
//   uint32 tensor_count
//   tensor_count times:
//     uint32 name_length, name bytes (UTF-8, 1..256 bytes, unique)
//     uint32 rows, uint32 cols           each >= 1
//     rows * cols float32                row-major
//   (end of file: trailing bytes are an error)
//
// Tensors are written in name order (NamedTensors is sorted), so equal tensors give equal
// bytes. The reader checks every length against the bytes that remain before reading or
// allocating: a truncated or corrupted file is refused with a status, never a crash or an
// allocation larger than the file.
#ifndef UAVCR_MODEL_WEIGHTS_FILE_H_
#define UAVCR_MODEL_WEIGHTS_FILE_H_

#include <filesystem>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/dgn_eigen.h"

namespace uavcr::model {

inline constexpr std::string_view kWeightsMagic = "UAVCRW01";
inline constexpr std::string_view kDefaultWeightsFileName = "weights.bin";

// The file's bytes. InvalidArgument for an empty or over-long name, or an empty tensor.
absl::StatusOr<std::string> SerializeWeights(const NamedTensors& tensors);
// `source` names the bytes in error messages (usually the path).
absl::StatusOr<NamedTensors> ParseWeights(std::string_view bytes, std::string_view source);

// Writes `path` (not atomically: model versions are published by directory rename).
absl::Status WriteWeightsFile(const std::filesystem::path& path, const NamedTensors& tensors);
absl::StatusOr<NamedTensors> ReadWeightsFile(const std::filesystem::path& path);

// Whole file into memory; NotFound when missing. Refuses files over `max_bytes`.
absl::StatusOr<std::string> ReadFileBytes(const std::filesystem::path& path,
                                          int64_t max_bytes = int64_t{1} << 30);

}  // namespace uavcr::model

#endif  // UAVCR_MODEL_WEIGHTS_FILE_H_
