#include "trainer/episode_log.h"

#include <cmath>
#include <cstdlib>
#include <fstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"

namespace uavcr::trainer {

std::string CsvHeader() {
  return "episode,stage,agents,non_cooperative,reward,los_events,los_steps,nmac,left,none,right,"
         "epsilon,loss,unmitigated_los,unmitigated_los_steps,decisions,wall_s";
}

std::string CsvRow(const EpisodeRow& r) {
  return absl::StrFormat("%d,%d,%d,%d,%.6g,%d,%d,%d,%d,%d,%d,%.5f,%s,%d,%d,%d,%.3f", r.episode,
                         r.stage, r.agents, r.non_cooperative, r.reward, r.los_events, r.los_steps,
                         r.nmac, r.actions[0], r.actions[1], r.actions[2], r.epsilon,
                         std::isnan(r.loss) ? "" : absl::StrFormat("%.6g", r.loss),
                         r.unmitigated_los, r.unmitigated_los_steps, r.decisions, r.wall_s);
}

std::vector<double> RowToDoubles(const EpisodeRow& r) {
  return {static_cast<double>(r.episode),
          static_cast<double>(r.stage),
          static_cast<double>(r.agents),
          static_cast<double>(r.non_cooperative),
          r.reward,
          static_cast<double>(r.los_events),
          static_cast<double>(r.los_steps),
          static_cast<double>(r.nmac),
          static_cast<double>(r.actions[0]),
          static_cast<double>(r.actions[1]),
          static_cast<double>(r.actions[2]),
          r.epsilon,
          r.loss,
          static_cast<double>(r.unmitigated_los),
          static_cast<double>(r.unmitigated_los_steps),
          static_cast<double>(r.decisions),
          r.wall_s};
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
  r.actions = {i(8), i(9), i(10)};
  r.epsilon = v[11];
  r.loss = v[12];
  r.unmitigated_los = i(13);
  r.unmitigated_los_steps = i(14);
  r.decisions = i(15);
  r.wall_s = v[16];
  return r;
}

absl::StatusOr<std::vector<EpisodeRow>> ReadEpisodeCsv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat(path.string(), ": cannot open"));
  std::string line;
  std::vector<EpisodeRow> rows;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line_no == 1) {
      if (line != CsvHeader()) {
        return absl::InvalidArgumentError(absl::StrCat(path.string(), ": unexpected header"));
      }
      continue;
    }
    if (line.empty()) continue;
    std::vector<std::string> f = absl::StrSplit(line, ',');
    if (f.size() != 17) {
      return absl::InvalidArgumentError(
          absl::StrCat(path.string(), ":", line_no, ": ", f.size(), " fields, expected 17"));
    }
    auto i = [&](int k) { return std::atoi(f[k].c_str()); };
    auto d = [&](int k) { return f[k].empty() ? std::nan("") : std::atof(f[k].c_str()); };
    EpisodeRow r;
    r.episode = i(0);
    r.stage = i(1);
    r.agents = i(2);
    r.non_cooperative = i(3);
    r.reward = d(4);
    r.los_events = i(5);
    r.los_steps = i(6);
    r.nmac = i(7);
    r.actions = {i(8), i(9), i(10)};
    r.epsilon = d(11);
    r.loss = d(12);
    r.unmitigated_los = i(13);
    r.unmitigated_los_steps = i(14);
    r.decisions = i(15);
    r.wall_s = d(16);
    rows.push_back(r);
  }
  return rows;
}

}  // namespace uavcr::trainer
