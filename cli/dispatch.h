// The front door of a binary made of sub-commands (uavcr-sim, uavcr-train, uavcr-model,
// `uavcr-sim scn`): argv[1] names the command, which runs with argv + 1 (its own name as
// argv[0]) and parses its own flags (cli/flag_table.h).
#ifndef UAVCR_CLI_DISPATCH_H_
#define UAVCR_CLI_DISPATCH_H_

#include <functional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/string_view.h"

namespace uavcr::cli {

using CommandFn =
    std::function<int(int argc, const char* const* argv, std::ostream& out, std::ostream& err)>;

// Runs the command argv[1] names and returns its exit code. `usage` lists the commands:
// `--help`, `-h` or `help` print it to `out` (exit 0). No command, an unknown one, or a flag
// before the command is a usage error: "<program>: ..." and the usage on `err`, exit 2.
int Dispatch(absl::string_view program, absl::string_view usage,
             const std::vector<std::pair<std::string, CommandFn>>& commands, int argc,
             const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace uavcr::cli

#endif  // UAVCR_CLI_DISPATCH_H_
