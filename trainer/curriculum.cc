#include "trainer/curriculum.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace uavcr::trainer {
namespace {

absl::Status CheckStage(const Stage& s, const std::string& where) {
  if (s.agents < 2) {
    return absl::InvalidArgumentError(absl::StrCat(where, ": agents=", s.agents, " is below 2"));
  }
  if (s.episodes <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(where, ": episodes=", s.episodes, " must be positive"));
  }
  if (s.non_cooperative < 0 || s.non_cooperative >= s.agents) {
    return absl::InvalidArgumentError(
        absl::StrCat(where, ": non_cooperative=", s.non_cooperative, " must be in [0, agents)"));
  }
  return absl::OkStatus();
}

absl::StatusOr<Stage> ParseFields(const std::vector<std::string>& fields,
                                  const std::string& where) {
  if (fields.size() < 2 || fields.size() > 3) {
    return absl::InvalidArgumentError(
        absl::StrCat(where, ": expected agents, episodes[, non_cooperative]"));
  }
  Stage s;
  if (!absl::SimpleAtoi(fields[0], &s.agents) || !absl::SimpleAtoi(fields[1], &s.episodes) ||
      (fields.size() == 3 && !absl::SimpleAtoi(fields[2], &s.non_cooperative))) {
    return absl::InvalidArgumentError(absl::StrCat(where, ": not an integer"));
  }
  if (auto st = CheckStage(s, where); !st.ok()) return st;
  return s;
}

}  // namespace

absl::StatusOr<std::vector<Stage>> ParseCurriculum(const std::string& text) {
  std::vector<Stage> stages;
  int index = 0;
  for (absl::string_view part : absl::StrSplit(text, ',', absl::SkipWhitespace())) {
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

absl::StatusOr<std::vector<Stage>> CurriculumFromArg(const std::string& arg) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(arg, ec)) return ReadCurriculumFile(arg);
  return ParseCurriculum(arg);
}

std::string CurriculumToString(const std::vector<Stage>& stages) {
  std::string out;
  for (size_t i = 0; i < stages.size(); ++i) {
    if (i > 0) out += ",";
    absl::StrAppend(&out, stages[i].agents, ":", stages[i].episodes);
    if (stages[i].non_cooperative > 0) absl::StrAppend(&out, ":", stages[i].non_cooperative);
  }
  return out;
}

}  // namespace uavcr::trainer
