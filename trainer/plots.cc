#include "trainer/plots.h"

#include <algorithm>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <map>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"

namespace uavcr::trainer {
namespace {

// Trailing moving average, restarted at each stage so one stage's tail does not smear into
// the next.
std::vector<double> MovingAverage(const std::vector<EpisodeRow>& rows, int window,
                                  double (*get)(const EpisodeRow&)) {
  std::vector<double> out(rows.size());
  std::deque<double> win;
  double sum = 0.0;
  for (size_t i = 0; i < rows.size(); ++i) {
    if (i > 0 && rows[i].stage != rows[i - 1].stage) {
      win.clear();
      sum = 0.0;
    }
    win.push_back(get(rows[i]));
    sum += win.back();
    if (static_cast<int>(win.size()) > window) {
      sum -= win.front();
      win.pop_front();
    }
    out[i] = sum / win.size();
  }
  return out;
}

}  // namespace

absl::Status WritePlots(const std::vector<EpisodeRow>& rows,
                        const std::vector<std::string>& action_columns,
                        const std::filesystem::path& out_dir, int moving_average) {
  if (rows.empty()) return absl::FailedPreconditionError("no episodes to plot");
  const int num_actions = static_cast<int>(action_columns.size());
  if (num_actions < 1 || num_actions > kMaxActions) {
    return absl::InvalidArgumentError(
        absl::StrCat(num_actions, " action columns, expected 1 to ", kMaxActions));
  }
  std::filesystem::create_directories(out_dir);
  const auto ma_reward =
      MovingAverage(rows, moving_average, [](const EpisodeRow& r) { return r.reward; });
  const auto ma_los = MovingAverage(
      rows, moving_average, [](const EpisodeRow& r) { return static_cast<double>(r.los_events); });
  const auto ma_steps = MovingAverage(
      rows, moving_average, [](const EpisodeRow& r) { return static_cast<double>(r.los_steps); });
  // Unmitigated average per stage: the dashed reference line of the paper's LoS figure.
  std::map<int, std::pair<double, int>> unmitigated;
  std::map<int, std::pair<double, int>> unmitigated_steps;
  for (const EpisodeRow& r : rows) {
    unmitigated[r.stage].first += r.unmitigated_los;
    unmitigated[r.stage].second += 1;
    unmitigated_steps[r.stage].first += r.unmitigated_los_steps;
    unmitigated_steps[r.stage].second += 1;
  }
  const std::filesystem::path data = out_dir / "plot_episodes.tsv";
  {
    std::ofstream f(data);
    f << "# episode reward reward_ma los los_ma unmitigated_avg los_steps los_steps_ma "
         "unmitigated_steps_avg stage\n";
    for (size_t i = 0; i < rows.size(); ++i) {
      const EpisodeRow& r = rows[i];
      const auto& u = unmitigated[r.stage];
      const auto& us = unmitigated_steps[r.stage];
      f << absl::StrFormat("%d %.6g %.6g %d %.6g %.6g %d %.6g %.6g %d\n", r.episode, r.reward,
                           ma_reward[i], r.los_events, ma_los[i], u.first / u.second, r.los_steps,
                           ma_steps[i], us.first / us.second, r.stage);
    }
  }
  // Action shares over the last 200 episodes of each stage.
  const std::filesystem::path actions = out_dir / "plot_actions.tsv";
  {
    std::ofstream f(actions);
    f << "# stage_label " << absl::StrJoin(action_columns, " ") << "\n";
    std::map<int, std::vector<const EpisodeRow*>> by_stage;
    for (const EpisodeRow& r : rows) by_stage[r.stage].push_back(&r);
    for (const auto& [stage, list] : by_stage) {
      std::vector<double> c(static_cast<size_t>(num_actions), 0.0);
      const size_t first = list.size() > 200 ? list.size() - 200 : 0;
      for (size_t i = first; i < list.size(); ++i) {
        for (int a = 0; a < num_actions; ++a) c[a] += list[i]->actions[a];
      }
      double total = 0.0;
      for (double v : c) total += v;
      total = std::max(1.0, total);
      // A mixed stage draws its UAV count per episode: its label gives the range flown.
      int fewest = list.front()->agents;
      int most = fewest;
      for (const EpisodeRow* r : list) {
        fewest = std::min(fewest, r->agents);
        most = std::max(most, r->agents);
      }
      const std::string uavs =
          fewest == most ? absl::StrCat(fewest) : absl::StrCat(fewest, "-", most);
      f << absl::StrFormat("\"stage %d (%s UAVs)\"", stage + 1, uavs);
      for (double v : c) f << absl::StrFormat(" %.4f", v / total);
      f << "\n";
    }
  }
  const std::filesystem::path script = out_dir / "plots.gnuplot";
  {
    std::ofstream g(script);
    g << "set terminal pngcairo size 1000,600 noenhanced\n"
         "set grid\nset key outside bottom center horizontal\n"
         "set xlabel 'episode'\n";
    const std::string d = absl::StrCat("'", data.string(), "'");
    g << absl::StrFormat(
        "set output '%s'\nset title 'Cumulative reward per episode'\nset ylabel 'reward'\n"
        "plot %s using 1:2 with points pt 7 ps 0.2 lc rgb '#9ecae1' title 'episode', "
        "%s using 1:3 with lines lw 2 lc rgb '#08519c' title 'moving average (%d)'\n",
        (out_dir / "reward.png").string(), d, d, moving_average);
    g << absl::StrFormat(
        "set output '%s'\nset title 'Losses of separation per episode'\nset ylabel 'LoS'\n"
        "plot %s using 1:4 with points pt 7 ps 0.2 lc rgb '#fcbba1' title 'episode', "
        "%s using 1:5 with lines lw 2 lc rgb '#a50f15' title 'moving average (%d)', "
        "%s using 1:6 with lines lw 2 dt 2 lc rgb 'black' title 'unmitigated average'\n",
        (out_dir / "los.png").string(), d, d, moving_average, d);
    g << absl::StrFormat(
        "set output '%s'\nset title 'Time steps in LoS per episode (1 s steps)'\n"
        "set ylabel 'steps in LoS'\n"
        "plot %s using 1:7 with points pt 7 ps 0.2 lc rgb '#c7e9c0' title 'episode', "
        "%s using 1:8 with lines lw 2 lc rgb '#006d2c' title 'moving average (%d)', "
        "%s using 1:9 with lines lw 2 dt 2 lc rgb 'black' title 'unmitigated average'\n",
        (out_dir / "los_steps.png").string(), d, d, moving_average, d);
    g << absl::StrFormat(
        "set output '%s'\nset title 'Action frequencies over the last 200 episodes of each "
        "stage'\nset ylabel 'share of advised actions'\nset xlabel ''\nset yrange [0:1]\n"
        "set style data histograms\nset style histogram clustered gap 1\n"
        "set style fill solid 0.8 border -1\nset boxwidth 0.9\n"
        "plot '%s' using 2:xtic(1) title '%s'",
        (out_dir / "actions.png").string(), actions.string(),
        absl::AsciiStrToUpper(action_columns[0]));
    for (int a = 1; a < num_actions; ++a) {
      g << absl::StrFormat(", '' using %d title '%s'", a + 2,
                           absl::AsciiStrToUpper(action_columns[static_cast<size_t>(a)]));
    }
    g << "\n";
  }
  const std::string cmd =
      absl::StrCat("gnuplot '", script.string(), "' 2>'", (out_dir / "plots.log").string(), "'");
  if (int rc = std::system(cmd.c_str()); rc != 0) {
    return absl::InternalError(
        absl::StrCat("gnuplot failed (exit ", rc, "), see ", (out_dir / "plots.log").string()));
  }
  return absl::OkStatus();
}

}  // namespace uavcr::trainer
