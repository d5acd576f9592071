// `uavcr-train train`'s flag table: the hyper-parameters recorded in model.json come from the
// flags tagged as provenance, with the names, order and "name=value" form models have always
// carried; the trainer's old boolean forms (`--double-dqn true`) still parse.
#include "trainer/train_command.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "core/action_set.h"

namespace uavcr::trainer {
namespace {

absl::StatusOr<TrainCommandOptions> Parse(std::vector<std::string> args,
                                          std::map<std::string, std::string> env = {}) {
  args.insert(args.begin(), "train");
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  auto parsed = TrainFlags().Parse(static_cast<int>(argv.size()), argv.data(), 1,
                                   [env](const char* name) -> const char* {
                                     auto it = env.find(name);
                                     return it == env.end() ? nullptr : it->second.c_str();
                                   });
  if (!parsed.ok()) return parsed.status();
  return parsed->options;
}

std::vector<std::string> Names(const std::vector<std::string>& hyperparameters) {
  std::vector<std::string> names;
  for (const std::string& h : hyperparameters) names.push_back(h.substr(0, h.find('=')));
  return names;
}

TEST(TrainCommand, ProvenanceNamesTheHyperParametersModelsHaveAlwaysRecorded) {
  const auto o = Parse({});
  ASSERT_TRUE(o.ok()) << o.status();
  // The list of deploy/models/dgn/*/model.json, in its order; later flags after it.
  EXPECT_EQ(Names(o->train.hyperparameters), (std::vector<std::string>{"gamma",
                                                                       "lr",
                                                                       "batch",
                                                                       "replay",
                                                                       "learn-start",
                                                                       "beta",
                                                                       "eps-start",
                                                                       "eps-end",
                                                                       "eps-decay-episodes",
                                                                       "eps-start-finetune",
                                                                       "train-every",
                                                                       "updates-per-step",
                                                                       "double-dqn",
                                                                       "bootstrap-unadvised",
                                                                       "huber",
                                                                       "grad-clip",
                                                                       "reward-scale",
                                                                       "w-conflicts",
                                                                       "w-deviation",
                                                                       "w-severity",
                                                                       "lookahead",
                                                                       "non-cooperative",
                                                                       "non-cooperative-share",
                                                                       "threads",
                                                                       "backend",
                                                                       "hidden",
                                                                       "encoder-hidden",
                                                                       "heads",
                                                                       "head-dim",
                                                                       "relation-layers",
                                                                       "features",
                                                                       "ranks",
                                                                       "preset",
                                                                       "action-set",
                                                                       "select-every",
                                                                       "select-episodes",
                                                                       "patience",
                                                                       "teacher",
                                                                       "teacher-share",
                                                                       "margin-weight",
                                                                       "margin-gap",
                                                                       "n-step",
                                                                       "student-flies"}));
  EXPECT_EQ(o->train.hyperparameters[0], "gamma=0.96");
  EXPECT_EQ(o->train.hyperparameters[12], "double-dqn=false");
  EXPECT_EQ(o->train.hyperparameters[30], "features=relative");
}

TEST(TrainCommand, ProvenanceKeepsValuesAsGiven) {
  const auto o = Parse({"--lr", "5e-4", "--lookahead=20", "--hidden", "64", "--double-dqn"});
  ASSERT_TRUE(o.ok()) << o.status();
  const auto& h = o->train.hyperparameters;
  EXPECT_EQ(h[1], "lr=5e-4");
  EXPECT_EQ(h[12], "double-dqn=true");
  EXPECT_EQ(h[20], "lookahead=20");
  EXPECT_EQ(h[25], "hidden=64");
  EXPECT_DOUBLE_EQ(o->train.learner.lr, 5e-4);
  EXPECT_TRUE(o->train.learner.double_dqn);
  EXPECT_EQ(o->train.learner.config.hidden_dim, 64);
}

TEST(TrainCommand, NStepReachesTheLearnerAndIsBounded) {
  const auto o = Parse({"--n-step", "3"});
  ASSERT_TRUE(o.ok()) << o.status();
  EXPECT_EQ(o->train.learner.n_step, 3);
  EXPECT_EQ(o->train.hyperparameters.end()[-2], "n-step=3");  // student-flies comes after it
  EXPECT_EQ(Parse({})->train.learner.n_step, 1);
  for (const char* bad : {"0", "21", "x"}) {
    const auto r = Parse({"--n-step", bad});
    EXPECT_FALSE(r.ok()) << bad;
    EXPECT_NE(r.status().message().find("n-step"), std::string::npos) << r.status();
  }
}

TEST(TrainCommand, DefaultsAreThePapersRun) {
  const auto o = Parse({});
  ASSERT_TRUE(o.ok()) << o.status();
  EXPECT_EQ(CurriculumToString(o->train.curriculum), "3:10000,4:10000");
  EXPECT_EQ(o->train.learner.config.obs_dim, FeatureDim(FeatureSet::kRelative));
  EXPECT_TRUE(o->train.progress);
  EXPECT_EQ(o->threads, 1);
}

TEST(TrainCommand, BooleansTakeEveryFormTheyEverTook) {
  for (const auto& [args, value] :
       std::vector<std::pair<std::vector<std::string>, bool>>{{{"--huber"}, true},
                                                              {{"--huber", "true"}, true},
                                                              {{"--huber", "1"}, true},
                                                              {{"--huber=yes"}, true},
                                                              {{"--huber", "false"}, false},
                                                              {{"--huber=0"}, false}}) {
    const auto o = Parse(args);
    ASSERT_TRUE(o.ok()) << o.status();
    EXPECT_EQ(o->train.learner.huber, value) << args.back();
  }
  const auto quiet = Parse({"--progress", "false", "--seed", "3"});
  ASSERT_TRUE(quiet.ok()) << quiet.status();
  EXPECT_FALSE(quiet->train.progress);
  EXPECT_EQ(quiet->train.seed, 3u);
  EXPECT_EQ(quiet->train.learner.seed, 3u);
}

TEST(TrainCommand, BadValuesAreNamed) {
  EXPECT_EQ(Parse({"--batch=0"}).status().message(), "--batch: \"0\" is below 1");
  EXPECT_EQ(Parse({"--features=raw"}).status().message(),
            "--features: \"raw\" is not one of relative, paper");
  EXPECT_EQ(Parse({"--lookahead=0"}).status().message(), "--lookahead must be positive");
  EXPECT_EQ(Parse({"--patience=2"}).status().message(),
            "--patience needs --select-every N (the checks it counts)");
  EXPECT_EQ(Parse({"--teacher=oracle"}).status().message(),
            "--teacher: \"oracle\" is not one of none, shield");
  EXPECT_EQ(Parse({"--teacher=shield", "--teacher-share=1.5"}).status().message(),
            "--teacher-share: \"1.5\" is outside [0, 1]");
  EXPECT_EQ(Parse({"--teacher=shield", "--margin-gap=-1"}).status().message(),
            "--margin-gap: \"-1\" is below 0");
  EXPECT_EQ(Parse({"--margin-weight=1"}).status().message(),
            "--margin-weight tunes the teacher's episodes: give --teacher shield");
  EXPECT_EQ(Parse({"--teacher-share=0.5"}).status().message(),
            "--teacher-share tunes the teacher's episodes: give --teacher shield");
  EXPECT_EQ(Parse({"--margin-gap=0.5", "--teacher=none"}).status().message(),
            "--margin-gap tunes the teacher's episodes: give --teacher shield");
  EXPECT_EQ(Parse({"--student-flies"}).status().message(),
            "--student-flies tunes the teacher's episodes: give --teacher shield");
  EXPECT_TRUE(Parse({"--student-flies=false"}).ok());  // off, as by default
  EXPECT_TRUE(Parse({"--teacher=shield", "--student-flies"})->train.student_flies);
  EXPECT_TRUE(Parse({"--margin-weight=0"}).ok());  // off, as by default
  EXPECT_EQ(Parse({"--margin-weight=0", "--margin-gap=1"}).status().message(),
            "--margin-gap tunes the teacher's episodes: give --teacher shield");
  const auto taught = Parse({"--teacher=shield", "--margin-weight=0.5"});
  ASSERT_TRUE(taught.ok()) << taught.status();
  EXPECT_EQ(taught->train.teacher, "shield");
  EXPECT_EQ(taught->train.learner.margin_weight, 0.5);
  EXPECT_EQ(Parse({"--teacher=none"})->train.teacher, "");
  const auto o = Parse({"--select-every=500", "--select-episodes=300", "--patience=4"});
  ASSERT_TRUE(o.ok()) << o.status();
  EXPECT_EQ(o->train.select.every, 500);
  EXPECT_EQ(o->train.select.episodes, 300);
  EXPECT_EQ(o->train.select.patience, 4);
}

TEST(TrainCommand, MixedStagesAndTheValidationSeedParse) {
  const auto o = Parse({"--curriculum", "3:100,2-10:50:nc-share=0.3:city=0.5", "--validation-seed",
                        "9", "--stage-eval-episodes", "40"});
  ASSERT_TRUE(o.ok()) << o.status();
  EXPECT_EQ(CurriculumToString(o->train.curriculum), "3:100,2-10:50:nc-share=0.3:city=0.5");
  EXPECT_EQ(o->train.validation_seed, 9u);
  EXPECT_EQ(o->train.stage_eval_episodes, 40);
  // A curriculum's error reaches the user with the stage and the field named.
  const auto bad = Parse({"--curriculum", "3:100,2-10:50:city=2"});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("curriculum stage 1"), std::string::npos) << bad.status();
  EXPECT_NE(bad.status().message().find("city=2 must be a share in [0, 1]"), std::string::npos)
      << bad.status();
  // The stage-end figures come from the validation domain: the evaluation seed is no flag of
  // training.
  EXPECT_FALSE(Parse({"--eval-seed", "1"}).ok());
}

// Regression (acceptance): a mistyped file name was read as a stage list, and empty stages
// were dropped.
TEST(TrainCommand, AMissingCurriculumFileAndAnEmptyStageAreNamed) {
  EXPECT_EQ(Parse({"--curriculum", "./nonexist.txt", "--out", "/tmp/x"}).status().message(),
            "--curriculum: ./nonexist.txt: no such file");
  EXPECT_EQ(Parse({}, {{"UAVCR_TRAIN_TRAIN_CURRICULUM", "runs/c.txt"}}).status().message(),
            "UAVCR_TRAIN_TRAIN_CURRICULUM: runs/c.txt: no such file");
  EXPECT_EQ(Parse({"--curriculum", "3:20,,4:20"}).status().message(),
            "--curriculum: curriculum stage 1 of \"3:20,,4:20\" is empty (a comma at an end, or "
            "two in a row)");
}

std::string Recorded(const TrainCommandOptions& o, const std::string& name) {
  for (const std::string& h : o.train.hyperparameters) {
    if (h.rfind(name + "=", 0) == 0) return h.substr(name.size() + 1);
  }
  return "(absent)";
}

TEST(TrainCommand, RanksAloneLaunchLocallyAndRankWithStoreJoinsAGroup) {
  const auto local = Parse({"--ranks", "4"});
  ASSERT_TRUE(local.ok()) << local.status();
  EXPECT_EQ(local->ranks.ranks, 4);
  EXPECT_FALSE(local->joins);
  EXPECT_EQ(local->argv, (std::vector<std::string>{"train", "--ranks", "4"}));
  const auto one = Parse({"--ranks=3", "--rank=2", "--store=node-a:29500", "--rank-timeout=2m"});
  ASSERT_TRUE(one.ok()) << one.status();
  EXPECT_TRUE(one->joins);
  EXPECT_EQ(one->ranks.rank, 2);
  EXPECT_EQ(one->ranks.store_host, "node-a");
  EXPECT_EQ(one->ranks.store_port, 29500);
  EXPECT_EQ(one->ranks.timeout, absl::Minutes(2));
  EXPECT_EQ(one->ranks.collectives, RankCollectives::kGloo);
  const auto pg = Parse({"--ranks=2", "--collectives=process-group"});
  ASSERT_TRUE(pg.ok()) << pg.status();
  EXPECT_EQ(pg->ranks.collectives, RankCollectives::kProcessGroup);
  EXPECT_EQ(Recorded(*one, "ranks"), "3");
  // Rank 0 may listen on any free port; it prints the one it got.
  EXPECT_TRUE(Parse({"--ranks=2", "--rank=0", "--store=0.0.0.0:0"}).ok());
}

TEST(TrainCommand, ThePaperPresetSetsThePapersRecipeAndRecordsIt) {
  const auto o = Parse({"--preset", "paper", "--seed=4"});
  ASSERT_TRUE(o.ok()) << o.status();
  EXPECT_EQ(o->train.env.separation.lookahead_s, 8.0);
  EXPECT_EQ(o->train.env.features, FeatureSet::kPaper);
  EXPECT_EQ(o->train.learner.config.obs_dim, FeatureDim(FeatureSet::kPaper));
  EXPECT_EQ(CurriculumToString(o->train.curriculum), "3:10000,4:10000");
  EXPECT_TRUE(o->train.learner.bootstrap_unadvised);
  EXPECT_EQ(o->train.learner.config.hidden_dim, 128);
  EXPECT_EQ(o->train.learner.config.heads, 8);
  EXPECT_EQ(o->train.learner.config.head_dim, 16);
  EXPECT_EQ(o->train.learner.config.relation_layers, 2);
  EXPECT_EQ(o->train.seed, 4u);
  EXPECT_EQ(Recorded(*o, "preset"), "paper");
  EXPECT_EQ(Recorded(*o, "features"), "paper");
  EXPECT_EQ(Recorded(*o, "lookahead"), "8");
  EXPECT_EQ(Recorded(*o, "bootstrap-unadvised"), "true");
  // What launched ranks are given: the command as typed.
  EXPECT_EQ(o->argv, (std::vector<std::string>{"train", "--preset", "paper", "--seed=4"}));
}

TEST(TrainCommand, FlagsGivenWinOverThePresetWhereverTheyStand) {
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"--lookahead=20", "--preset=paper"}, {"--preset=paper", "--lookahead=20"}}) {
    const auto o = Parse(args);
    ASSERT_TRUE(o.ok()) << o.status();
    EXPECT_EQ(o->train.env.separation.lookahead_s, 20.0) << args[0];
    EXPECT_EQ(Recorded(*o, "lookahead"), "20") << args[0];
    EXPECT_EQ(o->train.env.features, FeatureSet::kPaper) << args[0];
  }
  EXPECT_EQ(Parse({"--preset=bluesky"}).status().message(),
            "--preset: \"bluesky\" is not a preset (known: paper)");
}

// Regression (acceptance): UAVCR_TRAIN_TRAIN_LOOKAHEAD=20 with --preset paper trained at the
// preset's 8 s. A preset is a set of defaults: flag > variable > preset > default.
TEST(TrainCommand, AVariableWinsOverThePresetAndAFlagOverBoth) {
  const std::map<std::string, std::string> env = {{"UAVCR_TRAIN_TRAIN_LOOKAHEAD", "20"},
                                                  {"UAVCR_TRAIN_TRAIN_HIDDEN", "64"}};
  const auto o = Parse({"--preset", "paper"}, env);
  ASSERT_TRUE(o.ok()) << o.status();
  EXPECT_EQ(o->train.env.separation.lookahead_s, 20.0);
  EXPECT_EQ(Recorded(*o, "lookahead"), "20");
  EXPECT_EQ(o->train.learner.config.hidden_dim, 64);
  EXPECT_EQ(Recorded(*o, "hidden"), "64");
  // The preset's other flags still over the defaults.
  EXPECT_EQ(o->train.env.features, FeatureSet::kPaper);
  EXPECT_EQ(o->train.learner.config.heads, 8);
  EXPECT_EQ(Recorded(*o, "preset"), "paper");
  // The flag over its variable, wherever the preset stands.
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"--preset=paper", "--lookahead=30"}, {"--lookahead=30", "--preset=paper"}}) {
    const auto flagged = Parse(args, env);
    ASSERT_TRUE(flagged.ok()) << flagged.status();
    EXPECT_EQ(flagged->train.env.separation.lookahead_s, 30.0) << args[0];
    EXPECT_EQ(Recorded(*flagged, "lookahead"), "30") << args[0];
    EXPECT_EQ(flagged->train.learner.config.hidden_dim, 64) << args[0];
  }
  // The preset named by its own variable, the same.
  const auto by_variable =
      Parse({}, {{"UAVCR_TRAIN_TRAIN_PRESET", "paper"}, {"UAVCR_TRAIN_TRAIN_LOOKAHEAD", "20"}});
  ASSERT_TRUE(by_variable.ok()) << by_variable.status();
  EXPECT_EQ(by_variable->train.env.separation.lookahead_s, 20.0);
  EXPECT_EQ(by_variable->train.env.features, FeatureSet::kPaper);
  EXPECT_EQ(Recorded(*by_variable, "preset"), "paper");
}

TEST(TrainCommand, BadRankCombinationsAreUsageErrors) {
  EXPECT_EQ(Parse({"--ranks=2", "--rank=1"}).status().message(),
            "--rank needs --store HOST:PORT (where rank 0 of the group hosts the store)");
  EXPECT_EQ(Parse({"--ranks=2", "--store=a:1"}).status().message(),
            "--store needs --rank R (this rank)");
  EXPECT_EQ(Parse({"--ranks=2", "--rank=2", "--store=a:1"}).status().message(),
            "--rank 2 is not in [0, 2) (--ranks 2)");
  EXPECT_EQ(Parse({"--ranks=2", "--rank=-1", "--store=a:1"}).status().message(),
            "--rank -1 is not in [0, 2) (--ranks 2)");
  EXPECT_EQ(Parse({"--rank=0", "--store=a:1"}).status().message(),
            "--rank and --store need --ranks N with N >= 2");
  EXPECT_EQ(Parse({"--ranks=0"}).status().message(), "--ranks: \"0\" is below 1");
  EXPECT_EQ(Parse({"--ranks=2", "--rank=1", "--store=a:0"}).status().message(),
            "--store port 0 (any free port) is for rank 0 alone; the other ranks need its port");
  EXPECT_EQ(Parse({"--ranks=2", "--rank=1", "--store=a"}).status().message(),
            "--store: \"a\" is not HOST:PORT with a port in [0, 65535]");
  EXPECT_EQ(Parse({"--ranks=2", "--rank-timeout=0s"}).status().message(),
            "--rank-timeout must be positive");
  EXPECT_EQ(Parse({"--ranks=2", "--collectives=mpi"}).status().message(),
            "--collectives: \"mpi\" is not one of gloo, process-group");
}

TEST(TrainCommand, ActionSetChoosesTheActionsAndTheNetworksOutputs) {
  const auto paper = Parse({});
  ASSERT_TRUE(paper.ok()) << paper.status();
  EXPECT_EQ(paper->train.env.actions, ActionSet::Paper());
  EXPECT_EQ(paper->train.learner.config.num_actions, 3);
  auto recorded = [](const TrainCommandOptions& o, const std::string& entry) {
    return std::count(o.train.hyperparameters.begin(), o.train.hyperparameters.end(), entry);
  };
  EXPECT_EQ(recorded(*paper, "action-set=paper"), 1);
  const auto climb = Parse({"--action-set", "paper_climb"});
  ASSERT_TRUE(climb.ok()) << climb.status();
  EXPECT_EQ(climb->train.env.actions, *ActionSet::Builtin("paper_climb"));
  EXPECT_EQ(climb->train.learner.config.num_actions, 5);
  EXPECT_EQ(recorded(*climb, "action-set=paper_climb"), 1);
  const auto bad = Parse({"--action-set", "loops"});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("--action-set=loops is not one of paper, turns15_45"),
            std::string::npos)
      << bad.status();
}

}  // namespace
}  // namespace uavcr::trainer
