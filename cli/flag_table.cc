#include "cli/flag_table.h"

#include <cstdlib>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_split.h"

namespace uavcr::cli {
namespace {

std::string Upper(absl::string_view text) {
  std::string out = absl::AsciiStrToUpper(text);
  for (char& c : out) {
    if (c == '-' || c == ' ') c = '_';
  }
  return out;
}

// Edits (insert, delete, replace) from a to b.
size_t EditDistance(absl::string_view a, absl::string_view b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

bool IsHelp(absl::string_view arg) { return arg == "--help" || arg == "-h" || arg == "-help"; }

// Appends `text` wrapped at about 92 columns, each line indented by six spaces.
void AppendWrapped(absl::string_view text, std::string* out) {
  constexpr size_t kIndent = 6;
  constexpr size_t kWidth = 92;
  std::string line(kIndent, ' ');
  for (absl::string_view word : absl::StrSplit(text, ' ', absl::SkipEmpty())) {
    if (line.size() + word.size() + 1 > kWidth && line.size() > kIndent) {
      absl::StrAppend(out, line, "\n");
      line.assign(kIndent, ' ');
    }
    if (line.size() > kIndent) line.push_back(' ');
    absl::StrAppend(&line, word);
  }
  absl::StrAppend(out, line, "\n");
}

constexpr char kConvention[] =
    "Flags take --name=value or --name value; switches stand alone (--name, or --name=false).\n"
    "Durations take units (500ms, 5s, 1m30s); a plain number is seconds unless the flag says\n"
    "otherwise. Each flag can also be set by the environment variable shown beside it; the\n"
    "flag wins over the variable, the variable over the default. Usage errors exit 2.\n";

}  // namespace

std::string EnvPrefix(absl::string_view command) { return Upper(command) + "_"; }

namespace internal {

TableCore::TableCore(std::string command, std::string about, std::string env_prefix)
    : command_(std::move(command)),
      about_(std::move(about)),
      env_prefix_(env_prefix.empty() ? EnvPrefix(command_) : std::move(env_prefix)) {}

void TableCore::AddSpec(FlagSpec spec) {
  spec.env = env_prefix_ + Upper(spec.name);
  specs_.push_back(std::move(spec));
}

FlagSpec& TableCore::last() { return specs_.back(); }

int TableCore::UsageError(absl::string_view message, std::ostream& err) const {
  err << command_ << ": " << message << "\nusage: " << Synopsis()
      << "   (--help lists the flags)\n";
  return kExitUsage;
}

std::string TableCore::Synopsis() const {
  return absl::StrCat(command_, " [flags]",
                      positionals_ ? absl::StrCat(" ", positional_placeholder_) : "");
}

absl::StatusOr<Scan> TableCore::ScanArgs(int argc, const char* const* argv, int first,
                                         const EnvLookup& env) const {
  Scan scan;
  // --help wins wherever it stands, over any error in the other arguments.
  for (int i = first; i < argc && absl::string_view(argv[i]) != "--"; ++i) {
    if (IsHelp(argv[i])) {
      scan.help = true;
      return scan;
    }
  }
  const EnvLookup lookup = env ? env : [](const char* name) { return std::getenv(name); };
  for (size_t i = 0; i < specs_.size(); ++i) {
    if (const char* value = lookup(specs_[i].env.c_str())) {
      scan.assignments.push_back({i, value, specs_[i].env});
    }
  }
  bool rest_positional = false;
  for (int i = first; i < argc; ++i) {
    absl::string_view arg = argv[i];
    if (rest_positional || !absl::StartsWith(arg, "--") || (arg == "--" && positionals_)) {
      if (!positionals_) {
        return absl::InvalidArgumentError(
            absl::StrCat("unexpected argument \"", arg, "\" (flags start with --; see --help)"));
      }
      if (arg == "--" && !rest_positional) {
        rest_positional = true;
      } else {
        scan.positional.emplace_back(arg);
      }
      continue;
    }
    arg.remove_prefix(2);
    absl::string_view name = arg;
    std::string value;
    bool has_value = false;
    if (const size_t eq = arg.find('='); eq != absl::string_view::npos) {
      name = arg.substr(0, eq);
      value = std::string(arg.substr(eq + 1));
      has_value = true;
    }
    const auto spec = std::find_if(specs_.begin(), specs_.end(),
                                   [name](const FlagSpec& s) { return s.name == name; });
    if (spec == specs_.end()) {
      for (const auto& [old, instead] : retired_) {
        if (old == name) {
          return absl::InvalidArgumentError(
              absl::StrCat("--", name, " no longer exists: ", instead));
        }
      }
      std::string message = absl::StrCat("unknown flag --", name);
      const FlagSpec* nearest = nullptr;
      size_t best = std::max<size_t>(2, name.size() / 3) + 1;
      for (const FlagSpec& s : specs_) {
        if (const size_t d = EditDistance(name, s.name); d < best) {
          best = d;
          nearest = &s;
        }
      }
      if (nearest != nullptr) absl::StrAppend(&message, "; did you mean --", nearest->name, "?");
      return absl::InvalidArgumentError(absl::StrCat(message, " (see --help)"));
    }
    if (spec->is_switch) {
      // `--flag true`: only where no positional argument could be meant.
      if (!has_value && !positionals_ && i + 1 < argc && IsBoolWord(argv[i + 1])) {
        value = argv[++i];
        has_value = true;
      }
      if (!has_value) value = "true";
    } else if (!has_value) {
      // The next argument is the value unless it is a flag: `--resume --agents 3` lacks the
      // value of --resume, rather than giving it "--agents" and leaving "3" stray. A single
      // dash is a value (`--x -5`); a value that starts with "--" takes `--name=--value`.
      if (i + 1 >= argc || absl::StartsWith(argv[i + 1], "--"))
        return absl::InvalidArgumentError(absl::StrCat("--", name, " needs a value"));
      value = argv[++i];
    }
    scan.assignments.push_back(
        {static_cast<size_t>(spec - specs_.begin()), std::move(value), absl::StrCat("--", name)});
  }
  return scan;
}

std::string TableCore::HelpText(const std::function<std::string(size_t)>& default_text) const {
  std::string out = about_;
  if (!out.empty() && out.back() != '\n') out.push_back('\n');
  absl::StrAppend(&out, "\nUsage: ", Synopsis(), "\n\n", kConvention, "\n");
  if (positionals_) {
    absl::StrAppend(&out, "Arguments:\n  ", positional_placeholder_, "\n");
    AppendWrapped(positional_help_, &out);
    out.push_back('\n');
  }
  absl::StrAppend(&out, "Flags:\n");
  for (size_t i = 0; i < specs_.size(); ++i) {
    const FlagSpec& f = specs_[i];
    std::string shown = default_text(i);
    if (!f.default_note.empty()) {
      shown = shown.empty() ? f.default_note : absl::StrCat(shown, " ", f.default_note);
    } else if (shown.empty()) {
      shown = "\"\"";
    }
    absl::StrAppend(&out, "  --", f.name, f.is_switch ? "" : absl::StrCat("=", f.placeholder),
                    "   [$", f.env, "]  default: ", shown, f.provenance ? "  (provenance)" : "",
                    "\n");
    AppendWrapped(f.help, &out);
  }
  absl::StrAppend(&out, "  --help\n      This text.\n");
  return out;
}

}  // namespace internal
}  // namespace uavcr::cli
