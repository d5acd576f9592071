#include "report/episode_svg.h"

#include <gtest/gtest.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/angles.h"
#include "core/episode.h"
#include "core/mvp.h"
#include "core/resume.h"
#include "core/scenario.h"

namespace uavcr {
namespace {

int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + 1)) ++n;
  return n;
}

// The first of the evaluation scenarios for which `policy` gives an episode with (or
// without) a loss of separation.
EpisodeResult FirstEpisode(const Policy& policy, bool with_los) {
  for (const Scenario& s : EvalScenarios(4, 40, 9, 0)) {
    EpisodeResult r = RunEpisode(s.traffic, policy, SimOptions{}, /*keep_trace=*/true);
    if ((r.stats.los_events > 0) == with_los) return r;
  }
  ADD_FAILURE() << "no such episode among 40";
  return {};
}

TEST(EpisodeSvgTest, DrawsEveryTrackRouteAdvisoryAndLoss) {
  const NonePolicy none;
  const EpisodeResult r = FirstEpisode(none, /*with_los=*/true);
  ASSERT_FALSE(r.trace.empty());
  report::EpisodeSvgOptions options;
  options.title = "test <episode> & more";
  const std::string svg = report::RenderEpisodeSvg(r, options);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_EQ(svg.substr(svg.size() - 7), "</svg>\n");
  EXPECT_EQ(Count(svg, "<polyline"), 8);  // 4 flown tracks, 4 routes
  EXPECT_EQ(Count(svg, "stroke-dasharray=\"7 5\""), 2);  // the routes' group and the legend key
  EXPECT_GE(Count(svg, "<title>LoS "), 1);
  EXPECT_EQ(Count(svg, "<g"), Count(svg, "</g>"));
  EXPECT_NE(svg.find("test &lt;episode&gt; &amp; more"), std::string::npos);
  EXPECT_NE(svg.find("NOT solved"), std::string::npos);
  EXPECT_NE(svg.find(" m</text>"), std::string::npos);  // scale bar label
}

TEST(EpisodeSvgTest, MarksEachTurnAdvisoryWhereItWasGiven) {
  const MvpPolicy mvp;
  const EpisodeResult r = FirstEpisode(mvp, /*with_los=*/false);
  int turns = 0;
  for (const DecisionRecord& d : r.trace) {
    for (const UavDecision& u : d.decision.uavs) {
      if (u.advised && u.action != Action::kNone) ++turns;
    }
  }
  ASSERT_GT(turns, 0);
  const std::string svg = report::RenderEpisodeSvg(r);
  // One titled triangle per turn advisory, plus the three of the legend's key (L, R and
  // the resume diamond).
  EXPECT_EQ(Count(svg, "<polygon points=") - 3, turns);
  EXPECT_EQ(Count(svg, "<title>LoS "), 0);
  EXPECT_NE(svg.find("solved (no loss of separation)"), std::string::npos);
  // The legend counts the advised actions by name.
  const std::array<int, kMaxActions>& counts = r.stats.action_counts;
  const std::string paper = std::string("advised: LEFT ") + std::to_string(counts[0]) +
                            ", NONE " + std::to_string(counts[1]) + ", RIGHT " +
                            std::to_string(counts[2]) + "<";
  EXPECT_NE(svg.find(paper), std::string::npos) << paper;
  report::EpisodeSvgOptions named;
  named.action_names = {"L15", "HOLD", "R15", "L45"};
  const std::string four = std::string("advised: L15 ") + std::to_string(counts[0]) + ", HOLD " +
                           std::to_string(counts[1]) + ", R15 " + std::to_string(counts[2]) +
                           ", L45 0<";
  EXPECT_NE(report::RenderEpisodeSvg(r, named).find(four), std::string::npos) << four;
}

TEST(EpisodeSvgTest, RenderEpisodeSvgsNamesAndTitlesOneFilePerEpisode) {
  const NonePolicy none;
  std::vector<EpisodeResult> episodes;
  for (const Scenario& s : EvalScenarios(3, 3, 2, 0)) {
    episodes.push_back(RunEpisode(s.traffic, none, SimOptions{}, /*keep_trace=*/true));
  }
  report::EpisodeSvgOptions common;
  common.notes = {"a note"};
  const auto files =
      report::RenderEpisodeSvgs(episodes, {"first", "second", "third"}, common, " (none)");
  ASSERT_EQ(files.size(), 3u);
  for (size_t i = 0; i < files.size(); ++i) {
    report::EpisodeSvgOptions one = common;
    one.title = std::string(i == 0 ? "first" : i == 1 ? "second" : "third") + " - episode " +
                std::to_string(i) + " (none)";
    EXPECT_EQ(files[i].first, "episode_000" + std::to_string(i) + ".svg");
    EXPECT_EQ(files[i].second, report::RenderEpisodeSvg(episodes[i], one)) << i;
  }
  // As many as the shorter list.
  EXPECT_EQ(report::RenderEpisodeSvgs(episodes, {"only"}, common).size(), 1u);
}

// Past its last waypoint the dashed route goes on along the last leg, as the UAV flies it:
// a route east, then north, drawn further north at its end (not back along the first leg).
TEST(EpisodeSvgTest, TheRouteGoesOnAlongItsLastLeg) {
  Traffic t;
  UavState u;
  u.id = "L";
  u.alt_m = 100.0;
  u.track_deg = 90.0;
  u.intended_track_deg = 90.0;
  u.speed_mps = 10.0;
  u.route = {Waypoint{200.0, 0.0, 100.0}, Waypoint{200.0, 200.0, 100.0}};
  t.uavs.push_back(u);
  const EpisodeResult r = RunEpisode(t, MvpPolicy(), SimOptions{}, /*keep_trace=*/true);
  const std::string svg = report::RenderEpisodeSvg(r);
  const size_t dashed = svg.find("stroke-dasharray");
  ASSERT_NE(dashed, std::string::npos);
  const size_t at = svg.find("points=\"", dashed);
  ASSERT_NE(at, std::string::npos);
  const std::string points = svg.substr(at + 8, svg.find('"', at + 8) - at - 8);
  std::vector<std::array<double, 2>> xy;
  for (size_t p = 0; p < points.size();) {
    const size_t end = points.find(' ', p);
    const std::string pair = points.substr(p, end - p);
    if (!pair.empty()) {
      const size_t comma = pair.find(',');
      xy.push_back({std::stod(pair.substr(0, comma)), std::stod(pair.substr(comma + 1))});
    }
    if (end == std::string::npos) break;
    p = end + 1;
  }
  ASSERT_EQ(xy.size(), 4u);  // start, two waypoints, the end 200 m past the last
  // North is up (smaller y); the last piece keeps the x of the second leg and goes up.
  EXPECT_NEAR(xy[3][0], xy[2][0], 0.15);
  EXPECT_LT(xy[3][1], xy[2][1] - 1.0);
  EXPECT_NEAR(xy[3][1] - xy[2][1], xy[2][1] - xy[1][1], 0.15);  // 200 m, as the second leg
}

TEST(EpisodeSvgTest, DrawsWaypointsAndMarksEachResumeWhereItWasGiven) {
  const ResumePolicy resumed(std::make_shared<MvpPolicy>());
  for (Scenario s : EvalScenarios(4, 40, 9, 0)) {
    // A turning route for U0: a waypoint 300 m ahead, then 90 degrees right.
    UavState& u = s.traffic.uavs[0];
    const Eigen::Vector2d w1 = u.position() + VelocityFromTrack(u.intended_track_deg, 300.0);
    const Eigen::Vector2d w2 = w1 + VelocityFromTrack(u.intended_track_deg + 90.0, 5000.0);
    u.route = {Waypoint{w1.x(), w1.y(), u.alt_m}, Waypoint{w2.x(), w2.y(), u.alt_m}};
    const EpisodeResult r = RunEpisode(s.traffic, resumed, SimOptions{}, /*keep_trace=*/true);
    if (r.stats.resumes == 0) continue;
    const std::string svg = report::RenderEpisodeSvg(r);
    // Every resume given is drawn, also one sent while U0 turned at w1 (which the episode's
    // count leaves out: it handed back no held UAV).
    int given = 0;
    for (const DecisionRecord& d : r.trace) given += CountResumes(d.decision);
    EXPECT_GE(given, r.stats.resumes);
    EXPECT_EQ(Count(svg, "class=\"resume\""), given);
    EXPECT_EQ(Count(svg, "class=\"waypoint\""), 1);  // w2 lies beyond the episode's reach
    EXPECT_NE(svg.find("resume: back to the route"), std::string::npos);
    return;
  }
  ADD_FAILURE() << "no episode with a resume among 40";
}

}  // namespace
}  // namespace uavcr
