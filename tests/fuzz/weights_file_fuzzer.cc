// Fuzzes the weights-file reader (model/weights_file.h) with arbitrary bytes: it must
// return a status for anything malformed, never crash or allocate beyond the input. What it
// accepts must survive a round trip: serializing the parsed tensors and parsing that again
// gives the same bytes.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "model/weights_file.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace uavcr::model;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const absl::StatusOr<uavcr::NamedTensors> parsed = ParseWeights(bytes, "fuzz-input");
  if (!parsed.ok()) {
    UAVCR_FUZZ_CHECK(!parsed.status().message().empty(), "refusal without a message");
    return 0;
  }
  const absl::StatusOr<std::string> once = SerializeWeights(*parsed);
  UAVCR_FUZZ_CHECK(once.ok(), "accepted tensors do not serialize: %s",
                   std::string(once.status().message()).c_str());
  const absl::StatusOr<uavcr::NamedTensors> reparsed = ParseWeights(*once, "round-trip");
  UAVCR_FUZZ_CHECK(reparsed.ok(), "serialized tensors do not parse: %s",
                   std::string(reparsed.status().message()).c_str());
  UAVCR_FUZZ_CHECK(reparsed->size() == parsed->size(), "%zu tensors became %zu", parsed->size(),
                   reparsed->size());
  const absl::StatusOr<std::string> twice = SerializeWeights(*reparsed);
  UAVCR_FUZZ_CHECK(twice.ok() && *twice == *once, "round trip changed the bytes");
  return 0;
}
