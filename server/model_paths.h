// Paths named by admin calls, confined to the model root.
#ifndef UAVCR_SERVER_MODEL_PATHS_H_
#define UAVCR_SERVER_MODEL_PATHS_H_

#include <filesystem>
#include <string_view>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace uavcr::server {

// The existing directory `relative` names under `root`, canonical (symlinks resolved).
// InvalidArgument for an empty or absolute path or one with a ".." component;
// PermissionDenied when it resolves outside the root (a symlink leading out); NotFound when
// it does not exist or is not a directory.
absl::StatusOr<std::filesystem::path> ResolveUnderRoot(const std::filesystem::path& root,
                                                       absl::string_view relative);

}  // namespace uavcr::server

#endif  // UAVCR_SERVER_MODEL_PATHS_H_
