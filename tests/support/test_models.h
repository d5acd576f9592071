// Real model versions for tests, written through the model store's writer
// (model/model_writer.h) with deterministic random weights: small (hidden width 16), so
// loading and warm-up take milliseconds. Different seeds give different Q values, which is
// all the swap tests need.
#ifndef UAVCR_TESTS_SUPPORT_TEST_MODELS_H_
#define UAVCR_TESTS_SUPPORT_TEST_MODELS_H_

#include <cstdint>
#include <filesystem>
#include <string>

#include "absl/status/statusor.h"
#include "core/action_set.h"
#include "uavcr/v1/model.pb.h"

namespace uavcr::test_support {

// model.json contents of a small DGN (relative features, the default separation standard).
uavcr::v1::ModelInfo SmallModelInfo(const std::string& name, int64_t version);

// Publishes <root>/<name>/<version> (atomically, as the trainer does).
absl::StatusOr<std::filesystem::path> WriteRandomModel(const std::filesystem::path& root,
                                                       const std::string& name, int64_t version,
                                                       uint64_t seed);

// The same with a model of `actions` (one network output per action, recorded in
// model.json's action_specs).
absl::StatusOr<std::filesystem::path> WriteRandomModel(const std::filesystem::path& root,
                                                       const std::string& name, int64_t version,
                                                       uint64_t seed, const ActionSet& actions);

// Publishes <root>/<name>/<version> complete but with its weights corrupted (one byte
// flipped, size kept: the checksum no longer matches). Built beside `root` and renamed in,
// so the poller sees it only complete.
absl::StatusOr<std::filesystem::path> WriteCorruptModel(const std::filesystem::path& root,
                                                        const std::string& name, int64_t version,
                                                        uint64_t seed);

}  // namespace uavcr::test_support

#endif  // UAVCR_TESTS_SUPPORT_TEST_MODELS_H_
