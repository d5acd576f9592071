#include "cli/dispatch.h"

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "cli/flag_table.h"

namespace uavcr::cli {

int Dispatch(absl::string_view program, absl::string_view usage,
             const std::vector<std::pair<std::string, CommandFn>>& commands, int argc,
             const char* const* argv, std::ostream& out, std::ostream& err) {
  const absl::string_view name = argc >= 2 ? argv[1] : "";
  if (name == "--help" || name == "-h" || name == "-help" || name == "help") {
    out << usage;
    return kExitOk;
  }
  for (const auto& [command, run] : commands) {
    if (name == command) return run(argc - 1, argv + 1, out, err);
  }
  std::string message = "no command given";
  if (absl::StartsWith(name, "-")) {
    message = absl::StrCat("unknown flag ", name, " (flags follow the command)");
  } else if (!name.empty()) {
    message = absl::StrCat("unknown command \"", name, "\"");
  }
  err << program << ": " << message << "\n\n" << usage;
  return kExitUsage;
}

}  // namespace uavcr::cli
