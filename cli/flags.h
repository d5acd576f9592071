// Command-line flags of the sub-commands of uavcr-sim and uavcr-train: `--name value` or
// `--name=value`; switches (DefineSwitch) also stand alone (`--city`). Every flag is declared
// with its default and help before parsing, so an unknown or malformed flag is an error
// naming it. (uavcr-server has its own parser, which also reads UAVCR_* variables.)
#ifndef UAVCR_CLI_FLAGS_H_
#define UAVCR_CLI_FLAGS_H_

#include <map>
#include <string>
#include <vector>

#include "absl/status/status.h"

namespace uavcr::cli {

class Flags {
 public:
  // Declares a flag taking a value (name without the leading dashes).
  void Define(const std::string& name, const std::string& default_value, const std::string& help);
  // Declares a boolean switch, false unless given.
  void DefineSwitch(const std::string& name, const std::string& help);

  // Parses argv[first..argc). Fails on an undeclared flag, a missing value or, unless
  // `positional` is given, a positional argument (collected there otherwise).
  absl::Status Parse(int argc, const char* const* argv, int first,
                     std::vector<std::string>* positional = nullptr);

  bool IsSet(const std::string& name) const;  // given on the command line
  std::string Str(const std::string& name) const;
  // Typed getters: fail with `--name=value is not ...` on malformed input.
  absl::Status Int(const std::string& name, long long* out) const;
  absl::Status Double(const std::string& name, double* out) const;
  // A valued flag as a boolean: 1/true/yes or 0/false/no.
  absl::Status Bool(const std::string& name, bool* out) const;
  bool Switch(const std::string& name) const;
  // --help or -h was given (Parse then ignores everything else).
  bool help() const { return help_; }

  // "  --name (default: x)\n      help" lines in declaration order.
  std::string Help() const;

 private:
  struct Entry {
    std::string value;
    std::string default_value;
    std::string help;
    bool is_switch = false;
    bool set = false;
  };
  std::map<std::string, Entry> entries_;
  std::vector<std::string> order_;
  bool help_ = false;
};

}  // namespace uavcr::cli

#endif  // UAVCR_CLI_FLAGS_H_
