// The one command-line convention of every uavcr binary: a command's flags are a table, each
// flag declared once with its name, value placeholder, help and a typed setter into the
// command's Options struct. Parsing, the environment variables, `--help` (defaults read from
// the table's default Options) and the provenance list all come from that table; a command
// is then `parse -> Options -> Run(const Options&, out, err)` (cli::Main below).
//
// The convention:
//  - `--name=value` or `--name value` (the value may start with a dash: `--x -5`). The last
//    one wins. A separate value never starts with "--": `--name --other` is "--name needs a
//    value"; such a value takes the `=` form (`--name=--value`).
//  - Booleans are switches: `--city` alone. `--city=true` / `--city=false` (also 1/0,
//    yes/no) are accepted, and, in commands that take no positional arguments, a separate
//    boolean word after the switch (`--double-dqn true`, the trainer's old form).
//  - Durations take units: `500ms`, `5s`, `1m30s`, `2h`. A plain number is in the flag's
//    bare unit: seconds, unless its help says otherwise (`uavcr-sim load --deadline`, ms).
//  - Every flag has an environment variable; the flag wins over the variable, the variable
//    over the default. Names: `<prefix><FLAG>`, the flag upper-cased with '-' as '_'. The
//    prefix is UAVCR_ for uavcr-server (`--max-uavs`: UAVCR_MAX_UAVS) and, for the other
//    binaries, UAVCR_ + the binary without "uavcr-" + the sub-command, upper-cased:
//    `uavcr-sim fly --target` UAVCR_SIM_FLY_TARGET, `uavcr-sim scn export --out`
//    UAVCR_SIM_SCN_EXPORT_OUT, `uavcr-train eval --model` UAVCR_TRAIN_EVAL_MODEL,
//    `uavcr-baselines --agents` UAVCR_BASELINES_AGENTS (EnvPrefix() spells the rule out;
//    every `uavcr-sim admin` action shares UAVCR_SIM_ADMIN_).
//  - A misspelt or undeclared flag is an error naming it and, when one is close, the
//    nearest declared flag. `--help` / `-h` prints the table to stdout, exit 0; a usage error
//    is one line on stderr, exit 2.
//
// Thread safety: a table is built once and then only read; Parse and Help are const.
#ifndef UAVCR_CLI_FLAG_TABLE_H_
#define UAVCR_CLI_FLAG_TABLE_H_

#include <algorithm>
#include <functional>
#include <initializer_list>
#include <limits>
#include <ostream>
#include <set>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "cli/values.h"

namespace uavcr::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailed = 1;
inline constexpr int kExitUsage = 2;

// Looks a variable up (null: unset). A null EnvLookup means the process environment.
using EnvLookup = std::function<const char*(const char* name)>;

// "uavcr-sim scn export" -> "UAVCR_SIM_SCN_EXPORT_"; "uavcr-baselines" -> "UAVCR_BASELINES_".
std::string EnvPrefix(absl::string_view command);

// What a table's Finally step sees besides the Options.
struct ParseContext {
  std::vector<std::string> argv;        // the whole command line, argv[0] included
  std::set<std::string> given;          // flags set on the command line or by their variable
  std::vector<std::string> provenance;  // "name=value" of the Provenance() flags, table order
  EnvLookup env;                        // the variables Parse read (null: the process's)

  // Those of `names` that were given, in the order of `names`.
  std::vector<std::string> GivenAmong(std::initializer_list<const char*> names) const {
    std::vector<std::string> out;
    for (const char* name : names) {
      if (given.count(name) > 0) out.emplace_back(name);
    }
    return out;
  }
};

namespace internal {

struct FlagSpec {
  std::string name;         // without the dashes
  std::string placeholder;  // "N", "FILE", "mvp|none"; empty for a switch
  std::string help;
  std::string env;
  std::string default_note;  // DefaultMeans()
  bool is_switch = false;
  bool provenance = false;
};

// One value for the flag specs[index], from its variable or the command line.
struct Assignment {
  size_t index = 0;
  std::string text;
  std::string source;  // "--name" or the variable's name, for messages
};

struct Scan {
  bool help = false;
  std::vector<Assignment> assignments;  // variables first (table order), then argv order
  std::vector<std::string> positional;
};

// The part of a table that does not depend on the Options type.
class TableCore {
 public:
  const std::string& command() const { return command_; }
  // "<command> [flags] <positionals>".
  std::string Synopsis() const;
  // Writes "<command>: <message>" and the usage line to `err`; returns kExitUsage. cli::Main
  // reports parse errors so; a Run reports a usage error it finds later (a value that only
  // the work can judge) the same way.
  int UsageError(absl::string_view message, std::ostream& err) const;

 protected:
  TableCore(std::string command, std::string about, std::string env_prefix);
  void AddSpec(FlagSpec spec);
  FlagSpec& last();
  absl::StatusOr<Scan> ScanArgs(int argc, const char* const* argv, int first,
                                const EnvLookup& env) const;
  // `default_text(i)`: the default of specs_[i] as text.
  std::string HelpText(const std::function<std::string(size_t)>& default_text) const;

  std::string command_;
  std::string about_;
  std::string env_prefix_;
  std::vector<FlagSpec> specs_;
  // Flags that existed once: name, what to use instead.
  std::vector<std::pair<std::string, std::string>> retired_;
  bool positionals_ = false;
  std::string positional_placeholder_;
  std::string positional_help_;
};

// OK when `x` (read from `text`) fits in T, else `"text" is below / above <T's limit>`.
template <typename T>
absl::Status FitsInt(absl::string_view text, int64_t x) {
  if (x < 0 && static_cast<int64_t>(std::numeric_limits<T>::min()) > x) {
    return absl::InvalidArgumentError(
        absl::StrCat("\"", text, "\" is below ", std::numeric_limits<T>::min()));
  }
  if (x > 0 && static_cast<uint64_t>(x) > static_cast<uint64_t>(std::numeric_limits<T>::max())) {
    return absl::InvalidArgumentError(
        absl::StrCat("\"", text, "\" is above ", std::numeric_limits<T>::max()));
  }
  return absl::OkStatus();
}

// The type a field accessor (a data member pointer or a callable Options& -> T&) reaches.
template <typename Options, typename F>
using FieldType = std::remove_cvref_t<std::invoke_result_t<F, Options&>>;

}  // namespace internal

template <typename Options>
struct Parsed {
  Options options;
  bool help = false;  // --help / -h: `options` hold the defaults
};

// A field is named by a data member pointer (`&Options::seed`) or, for a nested field, by a
// callable returning a reference (`[](Options& o) -> int& { return o.limits.max_uavs; }`).
template <typename Options>
class FlagTable : public internal::TableCore {
 public:
  using Setter = std::function<absl::Status(absl::string_view text, Options& options)>;
  // The value as text: the default in --help, and the provenance of an unset flag.
  using Shower = std::function<std::string(const Options& options)>;
  using Finisher = std::function<absl::Status(const ParseContext& context, Options& options)>;

  // `command` as the user types it ("uavcr-sim fly"), for messages and --help; `about` opens
  // --help; `env_prefix` "" = EnvPrefix(command). Parsing starts from `defaults`.
  FlagTable(std::string command, std::string about, std::string env_prefix = "",
            Options defaults = Options{})
      : TableCore(std::move(command), std::move(about), std::move(env_prefix)),
        defaults_(std::move(defaults)) {}

  template <typename F>
  FlagTable& String(std::string name, std::string placeholder, std::string help, F field) {
    return Add(
        std::move(name), std::move(placeholder), std::move(help), false,
        [field](absl::string_view v, Options& o) {
          std::invoke(field, o) = std::string(v);
          return absl::OkStatus();
        },
        [field](const Options& o) { return std::string(Get(field, o)); });
  }

  // Any integer field; `range` in addition to the field type's own limits.
  template <typename F>
  FlagTable& Int(std::string name, std::string placeholder, std::string help, F field,
                 IntRange range = {}) {
    using T = internal::FieldType<Options, F>;
    static_assert(std::is_integral_v<T> && !std::is_same_v<T, bool>);
    return Add(
        std::move(name), std::move(placeholder), std::move(help), false,
        [field, range](absl::string_view v, Options& o) -> absl::Status {
          absl::StatusOr<int64_t> x = ParseInt(v, range);
          if (!x.ok()) return x.status();
          if (absl::Status fits = internal::FitsInt<T>(v, *x); !fits.ok()) return fits;
          std::invoke(field, o) = static_cast<T>(*x);
          return absl::OkStatus();
        },
        [field](const Options& o) { return absl::StrCat(Get(field, o)); });
  }

  template <typename F>
  FlagTable& Double(std::string name, std::string placeholder, std::string help, F field,
                    DoubleRange range = {}) {
    return Add(
        std::move(name), std::move(placeholder), std::move(help), false,
        [field, range](absl::string_view v, Options& o) -> absl::Status {
          absl::StatusOr<double> x = ParseDouble(v, range);
          if (!x.ok()) return x.status();
          std::invoke(field, o) = *x;
          return absl::OkStatus();
        },
        [field](const Options& o) { return FormatDouble(Get(field, o)); });
  }

  // A boolean: `--name` alone sets it; see the convention above for the value forms.
  template <typename F>
  FlagTable& Switch(std::string name, std::string help, F field) {
    return Add(
        std::move(name), "", std::move(help), true,
        [field](absl::string_view v, Options& o) -> absl::Status {
          absl::StatusOr<bool> x = ParseBool(v);
          if (!x.ok()) return x.status();
          std::invoke(field, o) = *x;
          return absl::OkStatus();
        },
        [field](const Options& o) { return std::string(Get(field, o) ? "true" : "false"); });
  }

  // An absl::Duration field; placeholder DURATION.
  template <typename F>
  FlagTable& Duration(std::string name, std::string help, F field, DurationForm form = {}) {
    return Add(
        std::move(name), "DURATION", std::move(help), false,
        [field, form](absl::string_view v, Options& o) -> absl::Status {
          absl::StatusOr<absl::Duration> d = ParseDuration(v, form);
          if (!d.ok()) return d.status();
          std::invoke(field, o) = *d;
          return absl::OkStatus();
        },
        [field](const Options& o) { return absl::FormatDuration(Get(field, o)); });
  }

  // An enumeration: one of `values`, each named by `name_of` (e.g. FallbackPolicyName);
  // placeholder "a|b|c".
  template <typename F, typename NameOf>
  FlagTable& Enum(std::string name, std::string help, F field,
                  std::vector<internal::FieldType<Options, F>> values, NameOf name_of) {
    std::vector<std::string> names;
    for (const auto& v : values) names.emplace_back(name_of(v));
    return Add(
        std::move(name), absl::StrJoin(names, "|"), std::move(help), false,
        [field, values, names](absl::string_view v, Options& o) -> absl::Status {
          for (size_t i = 0; i < values.size(); ++i) {
            if (names[i] == v) {
              std::invoke(field, o) = values[i];
              return absl::OkStatus();
            }
          }
          return absl::InvalidArgumentError(
              absl::StrCat("\"", v, "\" is not one of ", absl::StrJoin(names, ", ")));
        },
        [field, name_of](const Options& o) { return std::string(name_of(Get(field, o))); });
  }

  // Anything else (a list, a value parsed by its own function).
  FlagTable& Custom(std::string name, std::string placeholder, std::string help, Setter set,
                    Shower show) {
    return Add(std::move(name), std::move(placeholder), std::move(help), false, std::move(set),
               std::move(show));
  }

  // Arguments that do not start with "--" (or all after a lone "--") go to `field`, a
  // std::vector<std::string>; without this they are an error.
  template <typename F>
  FlagTable& Positionals(std::string placeholder, std::string help, F field) {
    positionals_ = true;
    positional_placeholder_ = std::move(placeholder);
    positional_help_ = std::move(help);
    positional_set_ = [field](std::vector<std::string> v, Options& o) {
      std::invoke(field, o) = std::move(v);
    };
    return *this;
  }

  // Tags the flag declared last as provenance: ParseContext::provenance lists it.
  FlagTable& Provenance() {
    last().provenance = true;
    return *this;
  }
  // What the default of the flag declared last means, for --help: "0 (one per core)", or the
  // note alone for an empty string ("(none)").
  FlagTable& DefaultMeans(std::string note) {
    last().default_note = std::move(note);
    return *this;
  }
  // A flag that no longer exists: naming it is refused with `instead` (what replaced it),
  // rather than as an unknown flag. Not shown in --help.
  FlagTable& Retired(std::string name, std::string instead) {
    retired_.emplace_back(std::move(name), std::move(instead));
    return *this;
  }
  // Runs after every flag is read: checks across flags and derived fields. Its error is a
  // usage error.
  FlagTable& Finally(Finisher finish) {
    finishers_.push_back(std::move(finish));
    return *this;
  }

  // Parses argv[first..argc) over the defaults: variables first, then flags, then the
  // Finally steps. Errors name the flag or variable: `--max-uavs: "many" is not an integer`.
  absl::StatusOr<Parsed<Options>> Parse(int argc, const char* const* argv, int first,
                                        const EnvLookup& env = nullptr) const {
    absl::StatusOr<internal::Scan> scan = ScanArgs(argc, argv, first, env);
    if (!scan.ok()) return scan.status();
    Parsed<Options> parsed{defaults_, scan->help};
    if (parsed.help) return parsed;
    ParseContext context;
    context.argv.assign(argv, argv + argc);
    context.env = env;
    std::vector<const std::string*> given_text(specs_.size(), nullptr);
    for (const internal::Assignment& a : scan->assignments) {
      if (absl::Status s = setters_[a.index](a.text, parsed.options); !s.ok()) {
        return absl::InvalidArgumentError(absl::StrCat(a.source, ": ", s.message()));
      }
      context.given.insert(specs_[a.index].name);
      given_text[a.index] = &a.text;
    }
    if (positional_set_) positional_set_(std::move(scan->positional), parsed.options);
    for (size_t i = 0; i < specs_.size(); ++i) {
      if (!specs_[i].provenance) continue;
      context.provenance.push_back(absl::StrCat(
          specs_[i].name, "=", given_text[i] ? *given_text[i] : showers_[i](defaults_)));
    }
    for (const Finisher& finish : finishers_) {
      if (absl::Status s = finish(context, parsed.options); !s.ok()) return s;
    }
    return parsed;
  }

  // The --help text: about, usage, the convention, then every flag with its variable and
  // default.
  std::string Help() const {
    return HelpText([this](size_t i) { return showers_[i](defaults_); });
  }

  const Options& defaults() const { return defaults_; }

 private:
  // Reads a field through its accessor. Accessors are written for Options& (a setter needs
  // one); reading through one changes nothing, hence the cast.
  template <typename F>
  static decltype(auto) Get(F field, const Options& o) {
    return std::invoke(field, const_cast<Options&>(o));
  }

  FlagTable& Add(std::string name, std::string placeholder, std::string help, bool is_switch,
                 Setter set, Shower show) {
    internal::FlagSpec spec;
    spec.name = std::move(name);
    spec.placeholder = std::move(placeholder);
    spec.help = std::move(help);
    spec.is_switch = is_switch;
    AddSpec(std::move(spec));
    setters_.push_back(std::move(set));
    showers_.push_back(std::move(show));
    return *this;
  }

  Options defaults_;
  std::vector<Setter> setters_;
  std::vector<Shower> showers_;
  std::vector<Finisher> finishers_;
  std::function<void(std::vector<std::string>, Options&)> positional_set_;
};

// A command's whole front door: parses argv[first..argc) with `table`; --help prints
// table.Help() to `out` (exit 0); a usage error prints "<command>: <message>" and the usage
// line to `err` (exit 2); otherwise returns run(options, out, err).
template <typename Options>
int Main(
    const FlagTable<Options>& table, int argc, const char* const* argv, int first,
    std::ostream& out, std::ostream& err,
    const std::type_identity_t<std::function<int(const Options&, std::ostream&, std::ostream&)>>&
        run,
    const EnvLookup& env = nullptr) {
  absl::StatusOr<Parsed<Options>> parsed = table.Parse(argc, argv, first, env);
  if (!parsed.ok()) return table.UsageError(parsed.status().message(), err);
  if (parsed->help) {
    out << table.Help();
    return kExitOk;
  }
  return run(parsed->options, out, err);
}

}  // namespace uavcr::cli

#endif  // UAVCR_CLI_FLAG_TABLE_H_
