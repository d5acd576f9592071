#include "server/model_paths.h"

#include <string>
#include <system_error>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"

namespace uavcr::server {

absl::StatusOr<std::filesystem::path> ResolveUnderRoot(const std::filesystem::path& root,
                                                       absl::string_view relative) {
  namespace fs = std::filesystem;
  const std::string shown = absl::StrCat("\"", absl::CHexEscape(relative.substr(0, 256)), "\"");
  if (relative.empty()) return absl::InvalidArgumentError("path is empty");
  if (relative.find('\0') != absl::string_view::npos) {
    return absl::InvalidArgumentError(absl::StrCat("path ", shown, " contains a NUL byte"));
  }
  const fs::path rel{std::string(relative)};
  if (rel.is_absolute() || rel.has_root_name() || rel.has_root_directory()) {
    return absl::InvalidArgumentError(
        absl::StrCat("path ", shown, " is absolute: give it relative to the model root"));
  }
  for (const fs::path& part : rel) {
    if (part == "..") {
      return absl::InvalidArgumentError(
          absl::StrCat("path ", shown, " contains \"..\": it must stay under the model root"));
    }
  }
  std::error_code ec;
  const fs::path canonical_root = fs::canonical(root, ec);
  if (ec) {
    return absl::FailedPreconditionError(
        absl::StrCat("the model root ", root.string(), " is not accessible: ", ec.message()));
  }
  const fs::path target = fs::canonical(canonical_root / rel, ec);
  if (ec) {
    return absl::NotFoundError(
        absl::StrCat("path ", shown, " does not exist under the model root"));
  }
  // Component-wise prefix test: "/models-evil" must not pass for root "/models".
  auto r = canonical_root.begin();
  auto t = target.begin();
  for (; r != canonical_root.end(); ++r, ++t) {
    if (t == target.end() || *r != *t) {
      return absl::PermissionDeniedError(absl::StrCat(
          "path ", shown, " resolves outside the model root (to ", target.string(), ")"));
    }
  }
  if (!fs::is_directory(target, ec)) {
    return absl::NotFoundError(absl::StrCat("path ", shown, " is not a directory"));
  }
  return target;
}

}  // namespace uavcr::server
