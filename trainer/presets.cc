#include "trainer/presets.h"

#include "absl/strings/str_cat.h"
#include "trainer/curriculum.h"

namespace uavcr::trainer {

absl::StatusOr<std::vector<std::string>> PresetFlags(const std::string& name) {
  if (name == "paper") {
    return std::vector<std::string>{
        absl::StrCat("--curriculum=", kPaperCurriculum),
        "--lookahead=8",  // the authors' DTLOOK 8 (SPEC §11)
        "--features=paper",
        "--w-conflicts=1",
        "--w-deviation=1",
        "--w-severity=1",
        "--bootstrap-unadvised=true",
        "--non-cooperative=0",
        "--hidden=128",
        "--encoder-hidden=128",
        "--heads=8",
        "--head-dim=16",
        "--relation-layers=2",
    };
  }
  return absl::InvalidArgumentError(absl::StrCat("\"", name, "\" is not a preset (known: paper)"));
}

}  // namespace uavcr::trainer
