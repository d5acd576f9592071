// The source revision of this build: `git rev-parse --short=12 HEAD`, with "-dirty" when the
// tree had uncommitted changes, or "unknown" outside a git checkout. It is written at every
// build, not when CMake configures, so a binary built after a commit names that commit
// (trained models record it in their provenance; the server prints it in its version line).
#ifndef UAVCR_CLI_REVISION_H_
#define UAVCR_CLI_REVISION_H_

namespace uavcr::cli {

const char* BuildRevision();

}  // namespace uavcr::cli

#endif  // UAVCR_CLI_REVISION_H_
