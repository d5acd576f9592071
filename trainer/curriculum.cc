#include "trainer/curriculum.h"

#include <charconv>
#include <filesystem>
#include <fstream>
#include <set>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace uavcr::trainer {
namespace {

constexpr char kKnownFields[] = "K, nc=K, nc-share=P, city=P, density=D";

absl::Status Error(const std::string& where, const std::string& what) {
  return absl::InvalidArgumentError(absl::StrCat(where, ": ", what));
}

// The shortest text that reads back as the same double.
std::string Number(double v) {
  char buf[32];
  const auto end = std::to_chars(buf, buf + sizeof(buf), v).ptr;
  return std::string(buf, end);
}

absl::Status ParseAgents(absl::string_view field, const std::string& where, Stage* s) {
  std::vector<absl::string_view> range = absl::StrSplit(field, '-');
  if (range.size() > 2 || !absl::SimpleAtoi(range[0], &s->agents) ||
      !absl::SimpleAtoi(range.back(), &s->agents_max)) {
    return Error(where, absl::StrCat("agents \"", field, "\" is neither N nor LO-HI"));
  }
  if (s->agents < 2) return Error(where, absl::StrCat("agents=", s->agents, " is below 2"));
  if (s->agents_max < s->agents) {
    return Error(where, absl::StrCat("agents ", field, ": the range's end is below its start"));
  }
  return absl::OkStatus();
}

absl::Status ParseShare(absl::string_view key, absl::string_view value, bool below_one,
                        const std::string& where, double* share) {
  if (!absl::SimpleAtod(value, share) || !(*share >= 0.0) ||
      (below_one ? !(*share < 1.0) : !(*share <= 1.0))) {
    return Error(where,
                 absl::StrCat(key, "=", value, " must be a share in [0, 1", below_one ? ")" : "]"));
  }
  return absl::OkStatus();
}

// One FIELD of the grammar (curriculum.h); `index` is its position after EPISODES.
absl::Status ParseField(absl::string_view field, int index, const std::string& where,
                        std::set<std::string>* seen, Stage* s) {
  const size_t eq = field.find('=');
  if (eq == absl::string_view::npos) {
    if (index != 0) {
      return Error(where, absl::StrCat("\"", field,
                                       "\": a bare count of non-cooperative UAVs "
                                       "goes right after the episodes (else write nc=K)"));
    }
    if (!absl::SimpleAtoi(field, &s->non_cooperative)) {
      return Error(where,
                   absl::StrCat("\"", field, "\" is not an integer (fields: ", kKnownFields, ")"));
    }
    seen->insert("nc");
    return absl::OkStatus();
  }
  const std::string key(field.substr(0, eq));
  const absl::string_view value = field.substr(eq + 1);
  if (!seen->insert(key).second) return Error(where, absl::StrCat(key, "= is given twice"));
  if (key == "nc") {
    if (!absl::SimpleAtoi(value, &s->non_cooperative)) {
      return Error(
          where, absl::StrCat("nc=", value, ": a count is a whole number (a share is nc-share=P)"));
    }
    return absl::OkStatus();
  }
  if (key == "nc-share") return ParseShare(key, value, true, where, &s->non_cooperative_share);
  if (key == "city") return ParseShare(key, value, false, where, &s->city_share);
  if (key == "density") {
    if (!absl::SimpleAtod(value, &s->density_per_km2) ||
        !(s->density_per_km2 > 0.0 && s->density_per_km2 <= kPatchMaxDensityPerKm2)) {
      return Error(where, absl::StrCat("density=", value, " must be in (0, ",
                                       Number(kPatchMaxDensityPerKm2), "] UAVs per km^2"));
    }
    return absl::OkStatus();
  }
  return Error(where, absl::StrCat("unknown field \"", field, "\" (fields: ", kKnownFields, ")"));
}

// Checks across fields.
absl::Status CheckStage(const Stage& s, const std::set<std::string>& seen,
                        const std::string& where) {
  if (s.episodes <= 0) {
    return Error(where, absl::StrCat("episodes=", s.episodes, " must be positive"));
  }
  if (s.non_cooperative < 0 || s.non_cooperative >= s.agents) {
    return Error(where, absl::StrCat("non_cooperative=", s.non_cooperative, " must be in [0, ",
                                     s.agents, "): every episode needs a UAV that takes advice"));
  }
  if (seen.count("nc") > 0 && seen.count("nc-share") > 0) {
    return Error(where, "a count and a share of non-cooperative UAVs: give one of them");
  }
  if (seen.count("density") > 0 && !(s.city_share > 0.0)) {
    return Error(where, "density= sets the city patches: it needs city=P with P > 0");
  }
  return absl::OkStatus();
}

absl::StatusOr<Stage> ParseFields(const std::vector<std::string>& fields,
                                  const std::string& where) {
  if (fields.size() < 2) return Error(where, "expected agents:episodes[:field]...");
  Stage s;
  if (auto st = ParseAgents(fields[0], where, &s); !st.ok()) return st;
  if (!absl::SimpleAtoi(fields[1], &s.episodes)) {
    return Error(where, absl::StrCat("episodes \"", fields[1], "\" is not an integer"));
  }
  std::set<std::string> seen;
  for (size_t i = 2; i < fields.size(); ++i) {
    if (auto st = ParseField(fields[i], static_cast<int>(i - 2), where, &seen, &s); !st.ok()) {
      return st;
    }
  }
  if (auto st = CheckStage(s, seen, where); !st.ok()) return st;
  return s;
}

}  // namespace

absl::StatusOr<std::vector<Stage>> ParseCurriculum(const std::string& text) {
  std::vector<Stage> stages;
  int index = 0;
  if (absl::StripAsciiWhitespace(text).empty()) {
    return absl::InvalidArgumentError(absl::StrCat("curriculum \"", text, "\" has no stage"));
  }
  for (absl::string_view part : absl::StrSplit(text, ',')) {
    if (absl::StripAsciiWhitespace(part).empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat("curriculum stage ", index, " of \"", text,
                       "\" is empty (a comma at an end, or two in a row)"));
    }
    std::vector<std::string> fields = absl::StrSplit(absl::StripAsciiWhitespace(part), ':');
    auto stage = ParseFields(fields, absl::StrCat("curriculum stage ", index, " \"", part, "\""));
    if (!stage.ok()) return stage.status();
    stages.push_back(*stage);
    ++index;
  }
  if (stages.empty()) {
    return absl::InvalidArgumentError(absl::StrCat("curriculum \"", text, "\" has no stage"));
  }
  return stages;
}

absl::StatusOr<std::vector<Stage>> ReadCurriculumFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat("curriculum file ", path, ": cannot open"));
  std::vector<Stage> stages;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::vector<std::string> fields =
        absl::StrSplit(line, absl::ByAnyChar(" \t:,"), absl::SkipWhitespace());
    if (fields.empty()) continue;
    auto stage = ParseFields(fields, absl::StrCat(path, ":", line_no));
    if (!stage.ok()) return stage.status();
    stages.push_back(*stage);
  }
  if (stages.empty()) {
    return absl::InvalidArgumentError(absl::StrCat("curriculum file ", path, " has no stage"));
  }
  return stages;
}

namespace {

// Whether `arg` names a file rather than a stage list: a '/', a file extension at its end
// (".txt"; not a number's ".5"), or no ':' at all (every stage has one).
bool LooksLikePath(absl::string_view arg) {
  arg = absl::StripAsciiWhitespace(arg);
  if (arg.empty()) return false;
  if (arg.find('/') != absl::string_view::npos || arg.find(':') == absl::string_view::npos) {
    return true;
  }
  const size_t dot = arg.rfind('.');
  if (dot == absl::string_view::npos || dot + 1 >= arg.size() ||
      !absl::ascii_isalpha(static_cast<unsigned char>(arg[dot + 1]))) {
    return false;
  }
  for (char c : arg.substr(dot + 1)) {
    if (!absl::ascii_isalnum(static_cast<unsigned char>(c))) return false;
  }
  return true;
}

}  // namespace

absl::StatusOr<std::vector<Stage>> CurriculumFromArg(const std::string& arg) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(arg, ec)) return ReadCurriculumFile(arg);
  if (LooksLikePath(arg)) {
    if (std::filesystem::exists(arg, ec)) {
      return absl::InvalidArgumentError(absl::StrCat(arg, ": not a regular file"));
    }
    // A bare word may have been meant as a stage: say what one looks like.
    const bool bare = arg.find('/') == std::string::npos && arg.find('.') == std::string::npos;
    return absl::NotFoundError(absl::StrCat(
        arg, ": no such file", bare ? " (nor a stage list: AGENTS:EPISODES[:FIELD]...)" : ""));
  }
  return ParseCurriculum(arg);
}

std::string StageToString(const Stage& s) {
  std::string out = absl::StrCat(s.agents);
  if (s.agents_max != s.agents) absl::StrAppend(&out, "-", s.agents_max);
  absl::StrAppend(&out, ":", s.episodes);
  if (s.non_cooperative > 0) absl::StrAppend(&out, ":", s.non_cooperative);
  if (s.non_cooperative_share > 0.0) {
    absl::StrAppend(&out, ":nc-share=", Number(s.non_cooperative_share));
  }
  if (s.city_share > 0.0) {
    absl::StrAppend(&out, ":city=", Number(s.city_share));
    if (s.density_per_km2 != kPatchDensityPerKm2) {
      absl::StrAppend(&out, ":density=", Number(s.density_per_km2));
    }
  }
  return out;
}

std::string CurriculumToString(const std::vector<Stage>& stages) {
  std::string out;
  for (size_t i = 0; i < stages.size(); ++i) {
    if (i > 0) out += ",";
    out += StageToString(stages[i]);
  }
  return out;
}

}  // namespace uavcr::trainer
