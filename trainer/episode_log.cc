#include "trainer/episode_log.h"

#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"

namespace uavcr::trainer {

namespace {

// The columns around the action counts.
constexpr std::array<const char*, 8> kLeading = {
    "episode", "stage", "agents", "non_cooperative", "reward", "los_events", "los_steps", "nmac"};
constexpr std::array<const char*, 6> kTrailing = {
    "epsilon", "loss", "unmitigated_los", "unmitigated_los_steps", "decisions", "wall_s"};

}  // namespace

std::vector<std::string> ActionColumns(const ActionSet& actions) {
  std::vector<std::string> out = actions.Names();
  for (std::string& name : out) absl::AsciiStrToLower(&name);
  return out;
}

std::string CsvHeader(const std::vector<std::string>& action_columns) {
  return absl::StrCat(absl::StrJoin(kLeading, ","), ",", absl::StrJoin(action_columns, ","), ",",
                      absl::StrJoin(kTrailing, ","));
}

std::string CsvRow(const EpisodeRow& r, int num_actions) {
  std::string counts;
  for (int a = 0; a < num_actions; ++a) absl::StrAppend(&counts, r.actions[a], ",");
  return absl::StrFormat("%d,%d,%d,%d,%.6g,%d,%d,%d,%s%.5f,%s,%d,%d,%d,%.3f", r.episode, r.stage,
                         r.agents, r.non_cooperative, r.reward, r.los_events, r.los_steps, r.nmac,
                         counts, r.epsilon,
                         std::isnan(r.loss) ? "" : absl::StrFormat("%.6g", r.loss),
                         r.unmitigated_los, r.unmitigated_los_steps, r.decisions, r.wall_s);
}

std::vector<double> RowToDoubles(const EpisodeRow& r) {
  std::vector<double> v = {static_cast<double>(r.episode),
                           static_cast<double>(r.stage),
                           static_cast<double>(r.agents),
                           static_cast<double>(r.non_cooperative),
                           r.reward,
                           static_cast<double>(r.los_events),
                           static_cast<double>(r.los_steps),
                           static_cast<double>(r.nmac),
                           r.epsilon,
                           r.loss,
                           static_cast<double>(r.unmitigated_los),
                           static_cast<double>(r.unmitigated_los_steps),
                           static_cast<double>(r.decisions),
                           r.wall_s};
  for (int count : r.actions) v.push_back(static_cast<double>(count));
  return v;
}

EpisodeRow RowFromDoubles(const double* v, size_t n) {
  EpisodeRow r;
  if (n != RowToDoubles(r).size()) return r;
  auto i = [&](int k) { return static_cast<int>(v[k]); };
  r.episode = i(0);
  r.stage = i(1);
  r.agents = i(2);
  r.non_cooperative = i(3);
  r.reward = v[4];
  r.los_events = i(5);
  r.los_steps = i(6);
  r.nmac = i(7);
  r.epsilon = v[8];
  r.loss = v[9];
  r.unmitigated_los = i(10);
  r.unmitigated_los_steps = i(11);
  r.decisions = i(12);
  r.wall_s = v[13];
  for (int a = 0; a < kMaxActions; ++a) r.actions[static_cast<size_t>(a)] = i(14 + a);
  return r;
}

absl::StatusOr<std::vector<EpisodeRow>> ReadEpisodeCsv(
    const std::filesystem::path& path, std::vector<std::string>* action_columns) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat(path.string(), ": cannot open"));
  std::string line;
  std::vector<EpisodeRow> rows;
  int line_no = 0;
  size_t fields = 0;
  size_t num_actions = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line_no == 1) {
      const std::vector<std::string> header = absl::StrSplit(line, ',');
      fields = header.size();
      const size_t fixed = kLeading.size() + kTrailing.size();
      num_actions = fields > fixed ? fields - fixed : 0;
      std::vector<std::string> columns;
      if (num_actions >= 3 && num_actions <= static_cast<size_t>(kMaxActions)) {
        columns.assign(header.begin() + kLeading.size(),
                       header.begin() + static_cast<std::ptrdiff_t>(kLeading.size() + num_actions));
      }
      if (columns.empty() || line != CsvHeader(columns)) {
        return absl::InvalidArgumentError(
            absl::StrCat(path.string(), ": unexpected header (", kLeading.size(),
                         " leading columns, 3 to ", kMaxActions, " action columns, ",
                         kTrailing.size(), " trailing ones)"));
      }
      if (action_columns != nullptr) *action_columns = std::move(columns);
      continue;
    }
    if (line.empty()) continue;
    std::vector<std::string> f = absl::StrSplit(line, ',');
    if (f.size() != fields) {
      return absl::InvalidArgumentError(absl::StrCat(path.string(), ":", line_no, ": ", f.size(),
                                                     " fields, expected ", fields));
    }
    auto i = [&](size_t k) { return std::atoi(f[k].c_str()); };
    auto d = [&](size_t k) { return f[k].empty() ? std::nan("") : std::atof(f[k].c_str()); };
    const size_t t = kLeading.size() + num_actions;  // first trailing column
    EpisodeRow r;
    r.episode = i(0);
    r.stage = i(1);
    r.agents = i(2);
    r.non_cooperative = i(3);
    r.reward = d(4);
    r.los_events = i(5);
    r.los_steps = i(6);
    r.nmac = i(7);
    for (size_t a = 0; a < num_actions; ++a) r.actions[a] = i(kLeading.size() + a);
    r.epsilon = d(t);
    r.loss = d(t + 1);
    r.unmitigated_los = i(t + 2);
    r.unmitigated_los_steps = i(t + 3);
    r.decisions = i(t + 4);
    r.wall_s = d(t + 5);
    rows.push_back(r);
  }
  if (line_no == 0) return absl::InvalidArgumentError(absl::StrCat(path.string(), ": empty"));
  return rows;
}

}  // namespace uavcr::trainer
