// uavcr-train: DGN training (`train`) and greedy evaluation against the baselines (`eval`).
// Run `uavcr-train train --help` or `uavcr-train eval --help` for the flags.
#include <iostream>
#include <string>

#include "absl/strings/str_join.h"
#include "cli/dispatch.h"
#include "cli/flags.h"
#include "trainer/eval_command.h"
#include "trainer/train_command.h"

namespace uavcr::trainer {
namespace {

constexpr char kUsage[] =
    "usage: uavcr-train train [flags]    train the DGN over a curriculum\n"
    "       uavcr-train eval --model DIR [flags]   greedy evaluation vs baselines\n"
    "       uavcr-train <command> --help\n";

int EvalCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  cli::Flags flags;
  DefineEvalFlags(flags);
  if (auto st = flags.Parse(argc, argv, 1); !st.ok()) {
    err << "uavcr-train eval: " << st.message() << "\n";
    return 2;
  }
  if (flags.help()) {
    out << "uavcr-train eval flags:\n" << flags.Help();
    return 0;
  }
  if (absl::Status status = RunEvalCommand(flags); !status.ok()) {
    err << "uavcr-train eval: " << status.ToString() << "\n";
    return 1;
  }
  return 0;
}

int Main(int argc, char** argv) {
  const std::string command_line = absl::StrJoin(argv, argv + argc, " ");
  return cli::Dispatch(
      "uavcr-train", kUsage,
      {{"train",
        [&command_line](int c, const char* const* v, std::ostream& out, std::ostream& err) {
          return TrainCommand(c, v, command_line, out, err);
        }},
       {"eval", EvalCommand}},
      argc, argv, std::cout, std::cerr);
}

}  // namespace
}  // namespace uavcr::trainer

int main(int argc, char** argv) { return uavcr::trainer::Main(argc, argv); }
