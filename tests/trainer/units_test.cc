#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "trainer/curriculum.h"
#include "trainer/episode_log.h"
#include "trainer/replay_buffer.h"

namespace uavcr::trainer {
namespace {

TEST(Curriculum, ParsesThePapersDefault) {
  auto stages = ParseCurriculum(kPaperCurriculum);
  ASSERT_TRUE(stages.ok()) << stages.status();
  ASSERT_EQ(stages->size(), 2u);
  EXPECT_EQ((*stages)[0].agents, 3);
  EXPECT_EQ((*stages)[0].episodes, 10000);
  EXPECT_EQ((*stages)[1].agents, 4);
  EXPECT_EQ(CurriculumToString(*stages), "3:10000,4:10000");
}

TEST(Curriculum, ParsesNonCooperativeAndRefusesBadStages) {
  auto stages = ParseCurriculum("5:100:2");
  ASSERT_TRUE(stages.ok());
  EXPECT_EQ((*stages)[0].non_cooperative, 2);
  EXPECT_FALSE(ParseCurriculum("1:100").ok());
  EXPECT_FALSE(ParseCurriculum("3:0").ok());
  EXPECT_FALSE(ParseCurriculum("3:x").ok());
  EXPECT_FALSE(ParseCurriculum("3:10:3").ok());
  EXPECT_FALSE(ParseCurriculum("").ok());
}

TEST(Curriculum, ReadsAFile) {
  const auto path = std::filesystem::temp_directory_path() / "uavcr_curriculum_test.txt";
  std::ofstream(path) << "# agents episodes\n3 50\n\n4 60  # fine-tune\n";
  auto stages = CurriculumFromArg(path.string());
  ASSERT_TRUE(stages.ok()) << stages.status();
  EXPECT_EQ(CurriculumToString(*stages), "3:50,4:60");
  std::filesystem::remove(path);
}

Transition MakeTransition(int n, int d, float value) {
  Transition t;
  t.num_agents = n;
  t.obs.assign(n * d, value);
  t.next_obs.assign(n * d, -value);
  t.adjacency.assign(n * n, 0);
  for (int i = 0; i < n; ++i) t.adjacency[i * n + i] = 1;
  t.adjacency[1] = 1;  // 0 -> 1
  t.actions.assign(n, 2);
  t.rewards.assign(n, value);
  t.mask.assign(n, 1);
  t.next_mask.assign(n, 0);
  t.done = n == 2;
  return t;
}

TEST(ReplayBuffer, PadsToTheLargestAgentCountWithSelfLoopsAndZeroMask) {
  ReplayBuffer replay(10, 2);
  replay.Add(MakeTransition(2, 2, 1.0f));
  replay.Add(MakeTransition(4, 2, 2.0f));
  std::mt19937_64 rng(3);
  Batch batch;
  bool saw_small = false;
  for (int trial = 0; trial < 20 && !saw_small; ++trial) {
    replay.Sample(8, rng, &batch);
    for (int b = 0; b < batch.size; ++b) {
      if (batch.max_agents != 4 || batch.obs[b * 4 * 2] != 1.0f) continue;
      saw_small = true;
      const float* adj = &batch.adjacency[b * 16];
      EXPECT_EQ(adj[0 * 4 + 1], 1.0f);
      EXPECT_EQ(adj[2 * 4 + 2], 1.0f);  // padding: self loop
      EXPECT_EQ(adj[3 * 4 + 3], 1.0f);
      EXPECT_EQ(adj[2 * 4 + 0], 0.0f);
      EXPECT_EQ(batch.mask[b * 4 + 1], 1.0f);
      EXPECT_EQ(batch.mask[b * 4 + 2], 0.0f);
      EXPECT_EQ(batch.mask[b * 4 + 3], 0.0f);
      EXPECT_EQ(batch.obs[b * 8 + 2 * 2], 0.0f);  // padded observation
      EXPECT_EQ(batch.not_done[b], 0.0f);
    }
  }
  EXPECT_TRUE(saw_small);
}

TEST(ReplayBuffer, RingKeepsTheNewestAndSamplingIsSeeded) {
  ReplayBuffer replay(3, 1);
  for (int i = 0; i < 5; ++i) replay.Add(MakeTransition(2, 1, static_cast<float>(i)));
  EXPECT_EQ(replay.size(), 3);
  std::mt19937_64 a(9), b(9);
  Batch ba, bb;
  replay.Sample(16, a, &ba);
  replay.Sample(16, b, &bb);
  EXPECT_EQ(ba.obs, bb.obs);
  for (int k = 0; k < 16; ++k) EXPECT_GE(ba.obs[k * 2], 2.0f);  // 0 and 1 were overwritten
}

TEST(EpisodeLog, RoundTrips) {
  EpisodeRow r;
  r.episode = 7;
  r.stage = 1;
  r.agents = 4;
  r.reward = -12.5;
  r.los_events = 2;
  r.actions = {3, 4, 5};
  r.epsilon = 0.25;
  r.loss = std::nan("");
  r.unmitigated_los = 6;
  r.wall_s = 9.5;
  const std::vector<std::string> columns = ActionColumns(ActionSet::Paper());
  // The paper's set keeps the columns the log always had.
  EXPECT_EQ(CsvHeader(columns),
            "episode,stage,agents,non_cooperative,reward,los_events,los_steps,nmac,left,none,"
            "right,epsilon,loss,unmitigated_los,unmitigated_los_steps,decisions,wall_s");
  const auto path = std::filesystem::temp_directory_path() / "uavcr_episode_log_test.csv";
  std::ofstream(path) << CsvHeader(columns) << "\n" << CsvRow(r, 3) << "\n";
  std::vector<std::string> read_columns;
  auto rows = ReadEpisodeCsv(path, &read_columns);
  ASSERT_TRUE(rows.ok()) << rows.status();
  EXPECT_EQ(read_columns, columns);
  ASSERT_EQ(rows->size(), 1u);
  EXPECT_EQ((*rows)[0].episode, 7);
  EXPECT_EQ((*rows)[0].actions[2], 5);
  EXPECT_TRUE(std::isnan((*rows)[0].loss));
  EXPECT_EQ(CsvRow((*rows)[0], 3), CsvRow(r, 3));
  std::filesystem::remove(path);
}

// Every action of a richer set has its column: the fourth and fifth counts survive the file
// and the ranks' exchange as numbers.
TEST(EpisodeLog, CountsEveryActionOfTheSet) {
  const ActionSet& set = *ActionSet::Builtin("turns15_45");
  const std::vector<std::string> columns = ActionColumns(set);
  ASSERT_EQ(columns.size(), 5u);
  EpisodeRow r;
  r.episode = 3;
  r.actions = {1, 2, 3, 4, 5};
  r.loss = 0.5;
  const auto path = std::filesystem::temp_directory_path() / "uavcr_episode_log_test5.csv";
  std::ofstream(path) << CsvHeader(columns) << "\n" << CsvRow(r, 5) << "\n";
  std::vector<std::string> read_columns;
  auto rows = ReadEpisodeCsv(path, &read_columns);
  ASSERT_TRUE(rows.ok()) << rows.status();
  EXPECT_EQ(read_columns, columns);
  ASSERT_EQ(rows->size(), 1u);
  EXPECT_EQ((*rows)[0].actions, r.actions);
  EXPECT_EQ((*rows)[0].loss, 0.5);
  const std::vector<double> v = RowToDoubles(r);
  EXPECT_EQ(RowFromDoubles(v.data(), v.size()).actions, r.actions);
  std::filesystem::remove(path);
}

TEST(EpisodeLog, AHeaderOfAnotherShapeIsRefused) {
  const auto path = std::filesystem::temp_directory_path() / "uavcr_episode_log_bad.csv";
  std::ofstream(path) << "episode,stage,agents,left,right\n1,0,3,4,5\n";
  auto rows = ReadEpisodeCsv(path);
  ASSERT_FALSE(rows.ok());
  EXPECT_NE(rows.status().message().find("unexpected header"), std::string::npos)
      << rows.status();
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace uavcr::trainer
