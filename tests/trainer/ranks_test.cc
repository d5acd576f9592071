// Data-parallel training on loopback: two ranks in two threads of this process (Gloo, the
// ranks meeting through a c10d TCPStore on 127.0.0.1:0). Averaged gradients keep the weights
// of both ranks the same bits, a whole training run leaves both ranks with the same
// checkpoint, the same with either way of running the collectives, ranks of different runs
// are refused, and a rank whose peer never comes gives up after its timeout saying so.
#include <gtest/gtest.h>

#include <condition_variable>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/temp_dir.h"
#include "trainer/curriculum.h"
#include "trainer/episode_log.h"
#include "trainer/learner.h"
#include "trainer/rank_group.h"
#include "trainer/train.h"

namespace uavcr::trainer {
namespace {

// Runs body(rank, group) for the ranks 0..n-1 of one group, each on its own thread.
void OnRanks(int n, const std::function<void(int, RankGroup*)>& body,
             RankCollectives collectives = RankCollectives::kGloo) {
  std::mutex mu;
  std::condition_variable cv;
  int port = -1;
  auto join = [&](int rank) {
    RankOptions o;
    o.ranks = n;
    o.rank = rank;
    o.timeout = absl::Seconds(30);
    o.collectives = collectives;
    if (rank > 0) {
      std::unique_lock<std::mutex> lock(mu);
      cv.wait(lock, [&] { return port >= 0; });
      o.store_port = port;
    }
    auto group = JoinRanks(o, [&](int p) {
      std::lock_guard<std::mutex> lock(mu);
      port = p;
      cv.notify_all();
      return absl::OkStatus();
    });
    if (!group.ok()) {
      // Release the other ranks should rank 0 fail before the store exists.
      std::lock_guard<std::mutex> lock(mu);
      if (port < 0) port = 1;
      cv.notify_all();
    }
    ASSERT_TRUE(group.ok()) << group.status();
    body(rank, group->get());
  };
  std::vector<std::thread> others;
  for (int r = 1; r < n; ++r) others.emplace_back(join, r);
  join(0);
  for (std::thread& t : others) t.join();
}

void OnTwoRanks(const std::function<void(int, RankGroup*)>& body,
                RankCollectives collectives = RankCollectives::kGloo) {
  OnRanks(2, body, collectives);
}

std::string Bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

Transition RandomTransition(std::mt19937_64& rng, int n, int obs_dim) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  Transition t;
  t.num_agents = n;
  for (int i = 0; i < n * obs_dim; ++i) t.obs.push_back(u(rng));
  for (int i = 0; i < n * obs_dim; ++i) t.next_obs.push_back(u(rng));
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) t.adjacency.push_back(i == j || u(rng) > 0.0f);
    t.actions.push_back(static_cast<uint8_t>(rng() % 3));
    t.rewards.push_back(u(rng));
    t.mask.push_back(1);
    t.next_mask.push_back(u(rng) > 0.0f);
  }
  return t;
}

LearnerOptions SmallNet() {
  LearnerOptions o;
  o.config.obs_dim = 5;
  o.config.hidden_dim = 16;
  o.config.encoder_hidden_dim = 0;
  o.config.heads = 2;
  o.config.head_dim = 8;
  o.lr = 1e-3;
  o.seed = 7;
  return o;
}

class RanksCollectives : public ::testing::TestWithParam<RankCollectives> {};

TEST_P(RanksCollectives, AverageIsTheMeanWithTheSameBitsOnBothRanks) {
  std::vector<float> got[2];
  OnTwoRanks(
      [&](int rank, RankGroup* group) {
        EXPECT_EQ(group->rank(), rank);
        EXPECT_EQ(group->size(), 2);
        std::vector<float> v{1.0f + rank, 0.1f * (rank + 1), -3.0f * rank, 1e-7f};
        ASSERT_TRUE(group->Average(v.data(), v.size()).ok());
        got[rank] = v;
      },
      GetParam());
  EXPECT_EQ(got[0], (std::vector<float>{1.5f, (0.1f + 0.2f) / 2, -1.5f, 1e-7f}));
  ASSERT_EQ(got[0].size(), got[1].size());
  EXPECT_EQ(std::memcmp(got[0].data(), got[1].data(), sizeof(float) * got[0].size()), 0);
}

// Longer than one of the pieces the synchronous collectives send at a time (32,768 floats),
// and of lengths that change from call to call.
TEST_P(RanksCollectives, LongAndVaryingAveragesAreExact) {
  std::vector<float> got[2];
  OnTwoRanks(
      [&](int rank, RankGroup* group) {
        for (size_t n : {size_t{70001}, size_t{5}, size_t{70001}, size_t{32768}}) {
          std::vector<float> v(n);
          for (size_t i = 0; i < n; ++i) v[i] = static_cast<float>(i % 1000) * (rank + 1);
          ASSERT_TRUE(group->Average(v.data(), v.size()).ok());
          for (size_t i = 0; i < n; ++i) {
            ASSERT_EQ(v[i], static_cast<float>(i % 1000) * 1.5f) << "length " << n << " at " << i;
          }
          got[rank].insert(got[rank].end(), v.begin(), v.end());
        }
      },
      GetParam());
  EXPECT_EQ(got[0], got[1]);
}

TEST_P(RanksCollectives, AllGatherReturnsEveryRanksValuesInRankOrder) {
  std::vector<std::vector<double>> got[2];
  OnTwoRanks(
      [&](int rank, RankGroup* group) {
        auto all = group->AllGather({10.0 * rank, 1.0 + rank});
        ASSERT_TRUE(all.ok()) << all.status();
        got[rank] = *all;
        auto longer = group->AllGather({-1.0 * rank, 2.0, 3.0});
        ASSERT_TRUE(longer.ok()) << longer.status();
        EXPECT_EQ(*longer, (std::vector<std::vector<double>>{{0.0, 2.0, 3.0}, {-1.0, 2.0, 3.0}}));
      },
      GetParam());
  const std::vector<std::vector<double>> want{{0.0, 1.0}, {10.0, 2.0}};
  EXPECT_EQ(got[0], want);
  EXPECT_EQ(got[1], want);
}

// More ranks than two: Gloo's halving-doubling takes its path for groups that are not a
// power of two at 3, and Gloo's full-mesh connect needs rank 0's store until every rank has
// met every other (joined again and again, as a join that lost the store failed only now and
// then).
TEST_P(RanksCollectives, ThreeAndFourRanksJoinAndAverageToTheSameBits) {
  for (int n : {3, 4}) {
    for (int join = 0; join < 5; ++join) {
      std::vector<std::vector<float>> got(n);
      OnRanks(
          n,
          [&](int rank, RankGroup* group) {
            std::vector<float> v(40001);
            for (size_t i = 0; i < v.size(); ++i) {
              v[i] = static_cast<float>(rank) + 0.1f * static_cast<float>(i % 7);
            }
            ASSERT_TRUE(group->Average(v.data(), v.size()).ok()) << group->status();
            auto all = group->AllGather({static_cast<double>(rank)});
            ASSERT_TRUE(all.ok()) << all.status();
            ASSERT_EQ(all->size(), static_cast<size_t>(n));
            for (int r = 0; r < n; ++r) EXPECT_EQ((*all)[r], std::vector<double>{1.0 * r});
            got[rank] = v;
          },
          GetParam());
      for (int r = 1; r < n; ++r) {
        ASSERT_EQ(got[r].size(), got[0].size());
        EXPECT_EQ(std::memcmp(got[r].data(), got[0].data(), sizeof(float) * got[0].size()), 0)
            << n << " ranks, rank " << r;
      }
      // The mean of 0..n-1 plus the same offset, to float rounding.
      for (size_t i = 0; i < got[0].size(); i += 997) {
        EXPECT_NEAR(got[0][i], 0.5f * (n - 1) + 0.1f * static_cast<float>(i % 7), 1e-5) << i;
      }
    }
  }
}

TEST_P(RanksCollectives, RowsLongerThanTheGatherLimitAreRefused) {
  OnTwoRanks(
      [&](int, RankGroup* group) {
        auto all = group->AllGather(std::vector<double>(kMaxGatherLength + 1, 1.0));
        EXPECT_EQ(all.status().code(), absl::StatusCode::kInvalidArgument) << all.status();
        // Refused before any message: the group goes on.
        EXPECT_TRUE(group->AllGather({1.0}).ok());
      },
      GetParam());
}

TEST_P(RanksCollectives, RankZeroWithoutItsPeerTimesOutSayingSo) {
  RankOptions o;
  o.ranks = 2;
  o.rank = 0;
  o.timeout = absl::Seconds(1);
  o.collectives = GetParam();
  auto group = JoinRanks(o);
  ASSERT_FALSE(group.ok());
  EXPECT_NE(group.status().message().find("did not all join"), std::string::npos) << group.status();
  EXPECT_NE(group.status().message().find("1s"), std::string::npos) << group.status();
}

INSTANTIATE_TEST_SUITE_P(Both, RanksCollectives,
                         ::testing::Values(RankCollectives::kGloo, RankCollectives::kProcessGroup),
                         [](const auto& info) {
                           return info.param == RankCollectives::kGloo ? "Gloo" : "ProcessGroup";
                         });

TEST(Ranks, DueRoundsAreSharedWithoutRoundingUp) {
  EXPECT_EQ(
      [] {
        long long c = 0;
        return TakeDueRounds(7, 1, &c);
      }(),
      7);
  std::mt19937_64 rng(3);
  for (int ranks : {2, 3, 5}) {
    long long carry = 0, taken = 0, due = 0;
    for (int round = 0; round < 200; ++round) {
      const long long d = static_cast<long long>(rng() % 9);
      due += d;
      taken += TakeDueRounds(d, ranks, &carry);
      ASSERT_GE(carry, 0);
      ASSERT_LT(carry, ranks);
      ASSERT_EQ(taken, due / ranks) << "ranks " << ranks << " round " << round;
    }
  }
}

// Each rank steps on its own minibatches; with the averaged gradients the two learners end
// equal, and unlike a learner that stepped alone on rank 0's batches. Both backends.
class RanksLearner : public ::testing::TestWithParam<std::string> {};

TEST_P(RanksLearner, OnDifferentBatchesStayBitForBitEqual) {
  NamedTensors weights[2];
  NamedTensors alone;
  OnTwoRanks([&](int rank, RankGroup* group) {
    auto learner = CreateLearner(GetParam(), SmallNet());
    ASSERT_TRUE(learner.ok()) << learner.status();
    auto solo = CreateLearner(GetParam(), SmallNet());
    ASSERT_TRUE(solo.ok());
    (*learner)->set_rank_group(group);
    ReplayBuffer replay(100, 5);
    std::mt19937_64 rng(100 + rank);
    for (int i = 0; i < 40; ++i) replay.Add(RandomTransition(rng, 2 + i % 3, 5));
    Batch batch;
    for (int step = 0; step < 12; ++step) {
      replay.Sample(8, rng, &batch);
      (*learner)->Update(batch);
      if (rank == 0) (*solo)->Update(batch);
    }
    ASSERT_TRUE(group->status().ok()) << group->status();
    weights[rank] = (*learner)->Export();
    if (rank == 0) alone = (*solo)->Export();
  });
  ASSERT_EQ(weights[0].size(), weights[1].size());
  bool differs_from_alone = false;
  for (const auto& [name, m] : weights[0]) {
    const FeatureMatrix& other = weights[1].at(name);
    ASSERT_EQ(m.size(), other.size()) << name;
    EXPECT_EQ(std::memcmp(m.data(), other.data(), sizeof(float) * m.size()), 0) << name;
    differs_from_alone = differs_from_alone || !(m.array() == alone.at(name).array()).all();
  }
  EXPECT_TRUE(differs_from_alone);
}

INSTANTIATE_TEST_SUITE_P(Backends, RanksLearner, ::testing::Values("eigen", "torch"));

TrainOptions SmallRun(const std::filesystem::path& out) {
  TrainOptions o;
  o.curriculum = *ParseCurriculum("3:12,4:9");  // 9: the last round has one rank flying
  o.seed = 5;
  o.out_dir = out;
  o.env.separation.lookahead_s = 20.0;
  o.learner = SmallNet();
  o.learner.config.obs_dim = FeatureDim(o.env.features);
  o.learn_start = 60;
  o.batch = 16;
  o.stage_eval_episodes = 2;
  o.progress = false;
  return o;
}

void TrainOnTwoRanks(const TrainOptions& o, RankCollectives collectives) {
  OnTwoRanks(
      [&](int, RankGroup* group) {
        const absl::Status st = RunTraining(o, group);
        EXPECT_TRUE(st.ok()) << st;
      },
      collectives);
}

TEST(Ranks, BothWaysOfRunningTheCollectivesTrainTheSameBits) {
  test_support::ScopedTempDir dir("uavcr-ranks");
  const TrainOptions gloo = SmallRun(dir.path() / "gloo");
  const TrainOptions process_group = SmallRun(dir.path() / "process_group");
  TrainOnTwoRanks(gloo, RankCollectives::kGloo);
  TrainOnTwoRanks(process_group, RankCollectives::kProcessGroup);
  const std::string a = Bytes(gloo.out_dir / "checkpoint" / "learner.bin");
  ASSERT_FALSE(a.empty());
  EXPECT_TRUE(a == Bytes(process_group.out_dir / "checkpoint" / "learner.bin"));
}

TEST(Ranks, TwoRanksOfATrainingRunEndWithTheSameCheckpoint) {
  test_support::ScopedTempDir dir("uavcr-ranks");
  const TrainOptions o = SmallRun(dir.path() / "out");
  TrainOnTwoRanks(o, RankCollectives::kGloo);
  const std::string rank0 = Bytes(o.out_dir / "checkpoint" / "learner.bin");
  const std::string rank1 = Bytes(o.out_dir / "rank1" / "checkpoint" / "learner.bin");
  ASSERT_FALSE(rank0.empty());
  EXPECT_TRUE(rank0 == rank1) << "the ranks' weights, targets or Adam moments differ";
  // Rank 0 logged both ranks' episodes, each once, in order, of different scenarios.
  auto rows = ReadEpisodeCsv(o.out_dir / "episodes.csv");
  ASSERT_TRUE(rows.ok()) << rows.status();
  ASSERT_EQ(rows->size(), 21u);
  for (size_t i = 0; i < rows->size(); ++i) EXPECT_EQ((*rows)[i].episode, static_cast<int>(i));
  EXPECT_EQ((*rows)[20].stage, 1);
  EXPECT_FALSE(std::filesystem::exists(o.out_dir / "rank1" / "episodes.csv"));
  // The updates happened (the run is not a trivially equal no-op).
  EXPECT_FALSE(std::isnan((*rows)[20].loss));
}

// Issue 13: an episode's scenario depends on its index alone (trainer/episode_mix.h), so two
// ranks of a mixed stage fly between them exactly the episodes one process flies, each once.
TEST(Ranks, TwoRanksOfAMixedStageFlyTheEpisodesOfOneProcess) {
  test_support::ScopedTempDir dir("uavcr-ranks-mix");
  TrainOptions o;
  o.curriculum = *ParseCurriculum("2-6:11:nc-share=0.3:city=0.5");
  o.seed = 6;
  o.env.separation.lookahead_s = 20.0;
  o.learner = SmallNet();
  o.learner.config.obs_dim = FeatureDim(o.env.features);
  o.learn_start = 60;
  o.batch = 16;
  o.stage_eval_episodes = 0;
  o.progress = false;
  TrainOptions single = o;
  single.out_dir = dir.path() / "single";
  ASSERT_TRUE(RunTraining(single).ok());
  o.out_dir = dir.path() / "ranks";
  OnTwoRanks([&](int, RankGroup* group) {
    const absl::Status st = RunTraining(o, group);
    EXPECT_TRUE(st.ok()) << st;
  });
  auto one = ReadEpisodeCsv(single.out_dir / "episodes.csv");
  auto two = ReadEpisodeCsv(o.out_dir / "episodes.csv");
  ASSERT_TRUE(one.ok()) << one.status();
  ASSERT_TRUE(two.ok()) << two.status();
  ASSERT_EQ(one->size(), 11u);
  ASSERT_EQ(two->size(), 11u);
  std::set<int> sizes;
  for (size_t i = 0; i < one->size(); ++i) {
    EXPECT_EQ((*two)[i].episode, static_cast<int>(i));
    EXPECT_EQ((*two)[i].agents, (*one)[i].agents) << i;
    EXPECT_EQ((*two)[i].non_cooperative, (*one)[i].non_cooperative) << i;
    EXPECT_EQ((*two)[i].unmitigated_los_steps, (*one)[i].unmitigated_los_steps) << i;
    sizes.insert((*one)[i].agents);
  }
  EXPECT_GT(sizes.size(), 1u);
}

TEST(Ranks, RanksOfDifferentRunsAreRefusedAtTheStart) {
  test_support::ScopedTempDir dir("uavcr-ranks");
  absl::Status got[2];
  OnTwoRanks([&](int rank, RankGroup* group) {
    TrainOptions o;
    o.curriculum = *ParseCurriculum("3:4");
    o.seed = 5 + rank;  // another seed: other initial weights
    o.out_dir = dir.path() / "out";
    o.learner = SmallNet();
    o.learner.config.obs_dim = FeatureDim(o.env.features);
    o.learner.seed = o.seed;
    o.progress = false;
    got[rank] = RunTraining(o, group);
  });
  for (const absl::Status& st : got) {
    EXPECT_EQ(st.code(), absl::StatusCode::kFailedPrecondition) << st;
    EXPECT_NE(st.message().find("rank 1's run differs from rank 0's"), std::string::npos) << st;
  }
}

// Ranks started with different --collectives wait for each other's addresses under different
// keys of the store: both give up after their timeout, naming the flag.
TEST(Ranks, RanksWithDifferentCollectivesDoNotMeetAndSaySo) {
  absl::Status got[2];
  std::mutex mu;
  std::condition_variable cv;
  int port = -1;
  auto join = [&](int rank) {
    RankOptions o;
    o.ranks = 2;
    o.rank = rank;
    o.timeout = absl::Seconds(1);
    o.collectives = rank == 0 ? RankCollectives::kGloo : RankCollectives::kProcessGroup;
    if (rank == 1) {
      std::unique_lock<std::mutex> lock(mu);
      cv.wait(lock, [&] { return port >= 0; });
      o.store_port = port;
    }
    got[rank] = JoinRanks(o, [&](int p) {
                  std::lock_guard<std::mutex> lock(mu);
                  port = p;
                  cv.notify_all();
                  return absl::OkStatus();
                }).status();
  };
  std::thread one(join, 1);
  join(0);
  one.join();
  for (const absl::Status& st : got) {
    EXPECT_FALSE(st.ok());
    EXPECT_NE(st.message().find("--collectives"), std::string::npos) << st;
  }
}

TEST(Ranks, ARankWithoutAStoreTimesOutSayingSo) {
  RankOptions o;
  o.ranks = 2;
  o.rank = 1;
  o.store_port = 1;  // nothing listens there
  o.timeout = absl::Seconds(1);
  auto group = JoinRanks(o);
  ASSERT_FALSE(group.ok());
  EXPECT_NE(group.status().message().find("no store at 127.0.0.1:1"), std::string::npos)
      << group.status();
}

TEST(Ranks, StoreAddressesParseOrSayWhatIsWrong) {
  std::string host;
  int port = -1;
  ASSERT_TRUE(ParseStoreAddress("node-a.example:29500", &host, &port).ok());
  EXPECT_EQ(host, "node-a.example");
  EXPECT_EQ(port, 29500);
  for (const char* bad : {"node-a", ":29500", "node-a:", "node-a:65536", "node-a:x"}) {
    EXPECT_FALSE(ParseStoreAddress(bad, &host, &port).ok()) << bad;
  }
}

}  // namespace
}  // namespace uavcr::trainer
