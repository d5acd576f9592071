#include "report/summary.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "tests/support/json_lite.h"

namespace uavcr::report {
namespace {

using test_support::Json;

Summary SomeSummary() {
  Summary s;
  s.episodes = 3;
  s.solved = 1;
  s.solved_rate = 1.0 / 3.0;
  s.los_per_episode = 2.0 / 3.0;
  s.los_steps_per_episode = 11.666666666666666;
  s.nmac_episodes = 1;
  s.nmac_events = 2;
  s.mean_abs_deviation_deg = 51.49999999999999;
  s.min_separation_m = 176.6;
  s.action_frequency = {0.1, 0.6, 0.3};
  s.total_actions = 29;
  s.shield_overrides = 4;
  s.unresolvable_components = 1;
  s.resumes = 5;
  s.advised_uavs = 6;
  s.back_on_route_rate = 5.0 / 6.0;
  s.time_to_route_s = 4.25;
  s.extra_path_fraction = 0.1337;
  s.final_abs_deviation_deg = 7.125;
  return s;
}

// Every key of a summary, with its value read back exactly.
void ExpectSummary(const Json& j, const Summary& s) {
  EXPECT_EQ(j["episodes"].AsNumber(), s.episodes);
  EXPECT_EQ(j["solved"].AsNumber(), s.solved);
  EXPECT_EQ(j["solved_rate"].AsNumber(), s.solved_rate);
  EXPECT_EQ(j["los_per_episode"].AsNumber(), s.los_per_episode);
  EXPECT_EQ(j["los_steps_per_episode"].AsNumber(), s.los_steps_per_episode);
  EXPECT_EQ(j["nmac_episodes"].AsNumber(), s.nmac_episodes);
  EXPECT_EQ(j["nmac_events"].AsNumber(), s.nmac_events);
  EXPECT_EQ(j["mean_abs_deviation_deg"].AsNumber(), s.mean_abs_deviation_deg);
  if (std::isfinite(s.min_separation_m)) {
    EXPECT_EQ(j["min_separation_m"].AsNumber(), s.min_separation_m);
  } else {
    EXPECT_TRUE(j["min_separation_m"].is_null());
  }
  EXPECT_EQ(j["action_frequency"]["LEFT"].AsNumber(), s.action_frequency[0]);
  EXPECT_EQ(j["action_frequency"]["NONE"].AsNumber(), s.action_frequency[1]);
  EXPECT_EQ(j["action_frequency"]["RIGHT"].AsNumber(), s.action_frequency[2]);
  EXPECT_EQ(j["total_actions"].AsNumber(), s.total_actions);
  EXPECT_EQ(j["shield_overrides"].AsNumber(), s.shield_overrides);
  EXPECT_EQ(j["unresolvable_components"].AsNumber(), s.unresolvable_components);
  EXPECT_EQ(j["resumes"].AsNumber(), s.resumes);
  EXPECT_EQ(j["advised_uavs"].AsNumber(), s.advised_uavs);
  // Undefined route figures (no UAV advised) are null.
  const auto expect_number_or_null = [&j](const char* key, double v) {
    if (std::isfinite(v)) {
      EXPECT_EQ(j[key].AsNumber(), v) << key;
    } else {
      EXPECT_TRUE(j[key].is_null()) << key;
    }
  };
  expect_number_or_null("back_on_route_rate", s.back_on_route_rate);
  expect_number_or_null("time_to_route_s", s.time_to_route_s);
  expect_number_or_null("extra_path_fraction", s.extra_path_fraction);
  expect_number_or_null("final_abs_deviation_deg", s.final_abs_deviation_deg);
  EXPECT_EQ(j.AsObject().size(), 19u);
}

TEST(SummaryJsonTest, SummaryFieldsRoundTripExactly) {
  const Summary s = SomeSummary();
  JsonWriter w;
  w.BeginObject();
  WriteSummaryFields(s, &w);
  w.EndObject();
  ExpectSummary(Json::Parse(w.str()), s);
}

TEST(SummaryJsonTest, NoMinimumSeparationIsNull) {
  Summary s = SomeSummary();
  s.min_separation_m = std::numeric_limits<double>::infinity();
  JsonWriter w;
  w.BeginObject();
  WriteSummaryFields(s, &w);
  w.EndObject();
  EXPECT_NE(w.str().find("\"min_separation_m\": null"), std::string::npos) << w.str();
  EXPECT_TRUE(Json::Parse(w.str())["min_separation_m"].is_null());
  // An empty summary has none either.
  EXPECT_NE(EvalReportsJson({EvalReport{.policies = {{"none", Summarize({})}}}})
                .find("\"min_separation_m\": null"),
            std::string::npos);
}

TEST(SummaryJsonTest, OneReportIsAnObjectAndSeveralAnArray) {
  EvalReport a;
  a.agents = 4;
  a.episodes = 3;
  a.seed = 18446744073709551615ULL;  // the whole uint64 range
  a.non_cooperative = 1;
  a.scenarios = "set \"x\".json";
  a.episode_length_s = 180.0;
  a.policies = {{"dgn", SomeSummary()}, {"none", Summary{}}};
  const Json one = Json::Parse(EvalReportsJson({a}));
  EXPECT_EQ(one["agents"].AsNumber(), 4);
  EXPECT_EQ(one["episodes"].AsNumber(), 3);
  EXPECT_EQ(one["seed"].AsNumber(), 18446744073709551615.0);
  EXPECT_EQ(one["non_cooperative"].AsNumber(), 1);
  EXPECT_FALSE(one["resume"].AsBool());
  EXPECT_EQ(one["episode_length_s"].AsNumber(), 180.0);
  EXPECT_EQ(one["scenarios"].AsString(), "set \"x\".json");
  ASSERT_EQ(one["policies"].AsObject().size(), 2u);
  EXPECT_EQ(one["policies"].AsObject()[0].first, "dgn");  // in the order given
  ExpectSummary(one["policies"]["dgn"], SomeSummary());
  ExpectSummary(one["policies"]["none"], Summary{});
  EXPECT_NE(EvalReportsJson({a}).find("\"seed\": 18446744073709551615,"), std::string::npos);

  EvalReport b = a;
  b.agents = 5;
  const Json two = Json::Parse(EvalReportsJson({a, b}));
  ASSERT_EQ(two.AsArray().size(), 2u);
  EXPECT_EQ(two.AsArray()[1]["agents"].AsNumber(), 5);
  EXPECT_EQ(EvalReportsJson({a, b}).back(), '\n');
}

// The table has a column per action of the set, named as the set names it.
TEST(EvalTableTest, HasAColumnPerActionOfTheSet) {
  EvalReport paper;
  paper.agents = 4;
  paper.policies.push_back({"mvp", SomeSummary()});
  const std::string three = FormatEvalTable({paper});
  const std::string header = three.substr(0, three.find('\n'));
  EXPECT_NE(header.find("   LEFT   NONE  RIGHT shield_ch"), std::string::npos) << header;
  EXPECT_NE(three.find("  0.100  0.600  0.300 "), std::string::npos) << three;

  EvalReport five = paper;
  Summary s = SomeSummary();
  s.action_names = {"LEFT", "NONE", "RIGHT", "LEFT_45", "RIGHT_45"};
  s.action_frequency = {0.1, 0.2, 0.3, 0.15, 0.25};
  five.policies = {{"dgn", s}};
  const std::string table = FormatEvalTable({five});
  const std::string head = table.substr(0, table.find('\n'));
  EXPECT_NE(head.find("   LEFT   NONE  RIGHT LEFT_45 RIGHT_45 shield_ch"), std::string::npos)
      << head;
  EXPECT_NE(table.find("  0.100  0.200  0.300   0.150    0.250 "), std::string::npos) << table;
}

}  // namespace
}  // namespace uavcr::report
