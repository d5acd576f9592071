// A small command-line parser for the trainer's sub-commands: `--name value` or
// `--name=value`, every flag declared with its default and help text before parsing, so an
// unknown or malformed flag is an error that names it.
#ifndef UAVCR_TRAINER_FLAGS_H_
#define UAVCR_TRAINER_FLAGS_H_

#include <map>
#include <string>
#include <vector>

#include "absl/status/status.h"

namespace uavcr::trainer {

class Flags {
 public:
  // Declares a flag (name without the leading dashes).
  void Define(const std::string& name, const std::string& default_value, const std::string& help);
  // Parses argv[first..argc). Fails on an undeclared flag, a missing value or a positional
  // argument.
  absl::Status Parse(int argc, const char* const* argv, int first);

  bool IsSet(const std::string& name) const;  // given on the command line
  std::string Str(const std::string& name) const;
  // Typed getters: fail with `--name=value is not a ...` on malformed input.
  absl::Status Int(const std::string& name, long long* out) const;
  absl::Status Double(const std::string& name, double* out) const;
  absl::Status Bool(const std::string& name, bool* out) const;

  // "  --name (default: x)  help" lines.
  std::string Help() const;

 private:
  struct Entry {
    std::string value;
    std::string default_value;
    std::string help;
    bool set = false;
  };
  std::map<std::string, Entry> entries_;
  std::vector<std::string> order_;
};

}  // namespace uavcr::trainer

#endif  // UAVCR_TRAINER_FLAGS_H_
