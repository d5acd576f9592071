// Short end-to-end training runs: learning beats `none`, a run is reproducible, --resume
// continues, and `eval` writes the JSON keys the README and scripts read, on generated
// scenarios or those of a scenario file.
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/action_set.h"
#include "core/mvp.h"
#include "core/resume.h"
#include "gtest/gtest.h"
#include "io/eval_set.h"
#include "io/message_json.h"
#include "io/scenario_file.h"
#include "io/text_file.h"
#include "model/model_store.h"
#include "trainer/episode_log.h"
#include "trainer/episode_mix.h"
#include "trainer/eval_command.h"
#include "trainer/evaluation.h"
#include "trainer/train.h"

namespace uavcr::trainer {
namespace {

std::filesystem::path TempDir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() /
             ("uavcr_train_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir;
}

TrainOptions Tiny(const std::filesystem::path& out, const std::string& curriculum) {
  TrainOptions o;
  o.curriculum = *ParseCurriculum(curriculum);
  o.seed = 3;
  o.out_dir = out;
  o.model_root = out / "models";
  o.env.separation.lookahead_s = 20.0;
  o.learner.config.hidden_dim = 32;
  o.learner.config.encoder_hidden_dim = 32;
  o.learner.config.heads = 4;
  o.learner.config.head_dim = 8;
  o.learner.lr = 5e-4;
  o.learner.seed = o.seed;
  o.learn_start = 200;
  o.batch = 32;
  o.train_every = 2;
  o.eps_decay_episodes = 100;
  o.stage_eval_episodes = 20;
  o.progress = false;
  return o;
}

// Rows without the wall-clock column.
std::vector<std::string> Rows(const std::filesystem::path& csv) {
  auto rows = ReadEpisodeCsv(csv);
  EXPECT_TRUE(rows.ok()) << rows.status();
  std::vector<std::string> out;
  for (EpisodeRow r : rows.value_or(std::vector<EpisodeRow>{})) {
    r.wall_s = 0;
    out.push_back(CsvRow(r, kMaxActions));
  }
  return out;
}

TEST(TrainRun, ShortTrainingBeatsNoResolutionOnHeldOutScenarios) {
  const auto dir = TempDir("improves");
  ASSERT_TRUE(RunTraining(Tiny(dir, "3:200")).ok());
  auto model = model::LoadModel(dir / "models" / "dgn" / "1");
  ASSERT_TRUE(model.ok()) << model.status();
  EXPECT_EQ(model->info.training().episodes(), 200);
  EXPECT_EQ(model->info.lookahead_s(), 20.0);
  EXPECT_EQ(model->info.feature_set(), "relative");
  io::EvalSetSpec setup;
  setup.agents = 3;
  setup.episodes = 200;
  setup.seed = 12;
  const auto scenarios =
      EvalScenarios(setup.agents, setup.episodes, setup.seed, setup.non_cooperative);
  SimOptions sim;
  sim.separation.lookahead_s = 20.0;
  const report::PolicyResult dgn = EvaluatePolicy(*model->policy, scenarios, sim);
  const report::PolicyResult none = EvaluatePolicy(NonePolicy(), scenarios, sim);
  EXPECT_GT(none.summary.los_per_episode, 1.0);
  EXPECT_LT(dgn.summary.los_per_episode, 0.5 * none.summary.los_per_episode);
  EXPECT_GT(dgn.summary.solved_rate, none.summary.solved_rate + 0.3);
  for (const char* png : {"reward.png", "los.png", "los_steps.png", "actions.png"}) {
    EXPECT_GT(std::filesystem::file_size(dir / png), 1000u) << png;
  }
  std::filesystem::remove_all(dir);
}

// Three-step returns (--n-step 3) learn too, and the option reaches the learner: the run
// flies as the one-step run until the first update and differs after it.
TEST(TrainRun, NStepReturnsLearnAndChangeTheLearning) {
  const auto one = TempDir("nstep_1");
  const auto three = TempDir("nstep_3");
  ASSERT_TRUE(RunTraining(Tiny(one, "3:200")).ok());
  TrainOptions o = Tiny(three, "3:200");
  o.learner.n_step = 0;
  EXPECT_EQ(RunTraining(o).code(), absl::StatusCode::kInvalidArgument);
  o.learner.n_step = 3;
  ASSERT_TRUE(RunTraining(o).ok());
  const auto r1 = Rows(one / "episodes.csv");
  const auto r3 = Rows(three / "episodes.csv");
  ASSERT_EQ(r1.size(), 200u);
  ASSERT_EQ(r3.size(), 200u);
  EXPECT_EQ(r1.front(), r3.front());
  EXPECT_NE(r1.back(), r3.back());
  auto model = model::LoadModel(three / "models" / "dgn" / "1");
  ASSERT_TRUE(model.ok()) << model.status();
  const auto scenarios = EvalScenarios(3, 200, 12, 0);
  SimOptions sim;
  sim.separation.lookahead_s = 20.0;
  const report::PolicyResult dgn = EvaluatePolicy(*model->policy, scenarios, sim);
  const report::PolicyResult none = EvaluatePolicy(NonePolicy(), scenarios, sim);
  EXPECT_LT(dgn.summary.los_per_episode, 0.5 * none.summary.los_per_episode);
  EXPECT_GT(dgn.summary.solved_rate, none.summary.solved_rate + 0.3);
  for (const auto& d : {one, three}) std::filesystem::remove_all(d);
}

TEST(TrainRun, SameSeedGivesTheSameEpisodes) {
  const auto a = TempDir("repro_a");
  const auto b = TempDir("repro_b");
  const auto c = TempDir("repro_c");
  ASSERT_TRUE(RunTraining(Tiny(a, "3:40")).ok());
  ASSERT_TRUE(RunTraining(Tiny(b, "3:40")).ok());
  TrainOptions other = Tiny(c, "3:40");
  other.seed = 4;
  other.learner.seed = 4;
  ASSERT_TRUE(RunTraining(other).ok());
  const auto ra = Rows(a / "episodes.csv");
  ASSERT_EQ(ra.size(), 40u);
  EXPECT_EQ(ra, Rows(b / "episodes.csv"));
  EXPECT_NE(ra, Rows(c / "episodes.csv"));
  // Training happened (losses recorded), so the equality covers the learner too.
  auto rows = ReadEpisodeCsv(a / "episodes.csv");
  EXPECT_FALSE(std::isnan(rows->back().loss));
  for (const auto& d : {a, b, c}) std::filesystem::remove_all(d);
}

// With the shield as teacher the exploring episodes (epsilon 1: random actions) are flown
// as the shield corrects them, on the same scenarios as without it.
TEST(TrainRun, TheShieldTeacherFliesTheExploringEpisodesSafely) {
  const auto alone = TempDir("untaught");
  const auto taught = TempDir("taught");
  TrainOptions a = Tiny(alone, "4:40");
  a.eps_decay_episodes = 1000;
  TrainOptions b = a;
  b.out_dir = taught;
  b.model_root = taught / "models";
  b.teacher = "shield";
  b.learner.margin_weight = 1.0;
  // The same teacher without the margin loss: the same first episodes, other losses.
  const auto unpulled = TempDir("taught_no_margin");
  TrainOptions c = b;
  c.out_dir = unpulled;
  c.model_root = unpulled / "models";
  c.learner.margin_weight = 0.0;
  ASSERT_TRUE(RunTraining(a).ok());
  ASSERT_TRUE(RunTraining(b).ok());
  ASSERT_TRUE(RunTraining(c).ok());
  const auto ra = ReadEpisodeCsv(alone / "episodes.csv");
  const auto rb = ReadEpisodeCsv(taught / "episodes.csv");
  const auto rc = ReadEpisodeCsv(unpulled / "episodes.csv");
  ASSERT_TRUE(ra.ok() && rb.ok() && rc.ok());
  ASSERT_EQ(rc->size(), 40u);
  int losses = 0, differing = 0;
  for (size_t e = 0; e < rb->size(); ++e) {
    if (std::isnan((*rb)[e].loss) || std::isnan((*rc)[e].loss)) continue;
    ++losses;
    differing += (*rb)[e].loss != (*rc)[e].loss;
  }
  EXPECT_GT(losses, 10);
  EXPECT_GT(differing, losses / 2) << "the margin loss changes no loss: no row was taught";
  ASSERT_EQ(ra->size(), 40u);
  ASSERT_EQ(rb->size(), 40u);
  int los_alone = 0, los_taught = 0, unmitigated = 0;
  for (size_t e = 0; e < ra->size(); ++e) {
    EXPECT_EQ((*ra)[e].unmitigated_los, (*rb)[e].unmitigated_los) << "episode " << e;
    los_alone += (*ra)[e].los_events;
    los_taught += (*rb)[e].los_events;
    unmitigated += (*ra)[e].unmitigated_los;
  }
  EXPECT_GT(los_alone, 0);
  EXPECT_LT(los_taught, 0.3 * los_alone)
      << "random actions: " << los_alone << " LoS, unmitigated " << unmitigated;
  EXPECT_TRUE(std::isfinite(rb->back().loss));
  for (const auto& d : {alone, taught, unpulled}) std::filesystem::remove_all(d);
}

// With --student-flies the network flies its own (here random) actions and the shield only
// labels them: the episodes lose separation as often as without the margin loss, which the
// labels still reach.
TEST(TrainRun, WithTheStudentFlyingTheTeacherOnlyLabels) {
  const auto labelled = TempDir("labelled");
  const auto unpulled = TempDir("labelled_no_margin");
  TrainOptions d = Tiny(labelled, "4:40");
  d.eps_decay_episodes = 1000;
  d.teacher = "shield";
  d.student_flies = true;
  d.learner.margin_weight = 1.0;
  TrainOptions e = d;
  e.out_dir = unpulled;
  e.model_root = unpulled / "models";
  e.learner.margin_weight = 0.0;
  // The same teacher flying its choices, as without --student-flies.
  const auto flown = TempDir("labelled_teacher_flies");
  TrainOptions f = d;
  f.out_dir = flown;
  f.model_root = flown / "models";
  f.student_flies = false;
  ASSERT_TRUE(RunTraining(d).ok());
  ASSERT_TRUE(RunTraining(e).ok());
  ASSERT_TRUE(RunTraining(f).ok());
  const auto rd = ReadEpisodeCsv(labelled / "episodes.csv");
  const auto re = ReadEpisodeCsv(unpulled / "episodes.csv");
  ASSERT_TRUE(rd.ok() && re.ok());
  ASSERT_EQ(rd->size(), 40u);
  ASSERT_EQ(re->size(), 40u);
  int los_d = 0, los_e = 0, losses = 0, differing = 0, before_updates = 0;
  for (size_t k = 0; k < rd->size(); ++k) {
    const EpisodeRow& x = (*rd)[k];
    const EpisodeRow& y = (*re)[k];
    los_d += x.los_events;
    los_e += y.los_events;
    if (std::isnan(x.loss) && std::isnan(y.loss)) {
      // No update yet: the same weights, so the same flight, the teacher's labels aside.
      ++before_updates;
      EXPECT_EQ(x.los_events, y.los_events) << "episode " << k;
      EXPECT_EQ(x.actions, y.actions) << "episode " << k;
    }
    if (std::isnan(x.loss) || std::isnan(y.loss)) continue;
    ++losses;
    differing += x.loss != y.loss;
  }
  EXPECT_GT(before_updates, 0);
  EXPECT_GT(losses, 10);
  EXPECT_GT(differing, losses / 2) << "the margin loss changes no loss: no row was labelled";
  EXPECT_GT(los_d, 0);
  EXPECT_GT(los_d, 0.7 * los_e) << "the teacher flew: " << los_d << " LoS against " << los_e;
  const auto rf = ReadEpisodeCsv(flown / "episodes.csv");
  ASSERT_TRUE(rf.ok());
  int los_f = 0;
  for (const EpisodeRow& x : *rf) los_f += x.los_events;
  EXPECT_LT(los_f, 0.5 * los_d) << "the network flew with the teacher flying too: " << los_f
                                << " LoS against " << los_d;
  for (const auto& dir : {labelled, unpulled, flown}) std::filesystem::remove_all(dir);
}

TEST(TrainRun, ResumeContinuesWhereTheCheckpointStopped) {
  const auto dir = TempDir("resume");
  TrainOptions first = Tiny(dir, "3:30,4:20");
  first.max_episodes = 40;
  ASSERT_TRUE(RunTraining(first).ok());
  const auto before = Rows(dir / "episodes.csv");
  ASSERT_EQ(before.size(), 40u);
  // The 3-UAV stage finished and was published; the 4-UAV stage is half done.
  EXPECT_TRUE(std::filesystem::exists(dir / "models" / "dgn" / "1"));
  EXPECT_FALSE(std::filesystem::exists(dir / "models" / "dgn" / "2"));
  TrainOptions second = Tiny(dir, "3:30,4:20");
  second.resume = dir;
  ASSERT_TRUE(RunTraining(second).ok());
  const auto after = Rows(dir / "episodes.csv");
  ASSERT_EQ(after.size(), 50u);
  for (size_t i = 0; i < before.size(); ++i) EXPECT_EQ(after[i], before[i]) << i;
  auto rows = ReadEpisodeCsv(dir / "episodes.csv");
  for (int i = 0; i < 50; ++i) EXPECT_EQ((*rows)[i].episode, i);
  EXPECT_EQ((*rows)[45].agents, 4);
  auto model = model::LoadModel(dir / "models" / "dgn" / "2");
  ASSERT_TRUE(model.ok()) << model.status();
  EXPECT_EQ(model->info.training().parent_version(), 1);
  EXPECT_EQ(model->info.training().episodes(), 50);
  std::filesystem::remove_all(dir);
}

// A richer set's every action has its column in the log and its bar in the action figure,
// and a resume with another set is refused (its counts would land in the wrong columns).
TEST(TrainRun, TheLogCountsEveryActionOfTheSet) {
  const auto dir = TempDir("actions5");
  TrainOptions o = Tiny(dir, "3:30");
  o.env.actions = *ActionSet::Builtin("turns15_45");
  EXPECT_EQ(RunTraining(o).code(), absl::StatusCode::kInvalidArgument)
      << "a 3-output network for a 5-action set";
  o.learner.config.num_actions = o.env.actions.size();
  o.max_episodes = 20;
  ASSERT_TRUE(RunTraining(o).ok());
  std::vector<std::string> columns;
  auto rows = ReadEpisodeCsv(dir / "episodes.csv", &columns);
  ASSERT_TRUE(rows.ok()) << rows.status();
  EXPECT_EQ(columns, (std::vector<std::string>{"left", "none", "right", "left_45", "right_45"}));
  // Exploration at epsilon near 1 draws every action, the 45-degree turns included.
  std::array<int, kMaxActions> total{};
  for (const EpisodeRow& r : *rows) {
    for (int a = 0; a < kMaxActions; ++a) total[a] += r.actions[a];
  }
  EXPECT_GT(total[3], 0);
  EXPECT_GT(total[4], 0);
  for (int a = 5; a < kMaxActions; ++a) EXPECT_EQ(total[a], 0) << a;

  TrainOptions other = Tiny(dir, "3:30");  // the paper's set
  other.resume = dir;
  const absl::Status refused = RunTraining(other);
  EXPECT_EQ(refused.code(), absl::StatusCode::kInvalidArgument) << refused;
  EXPECT_NE(refused.message().find("--action-set"), std::string::npos) << refused;

  o.max_episodes = 0;
  o.resume = dir;
  ASSERT_TRUE(RunTraining(o).ok());
  const std::string tsv = io::ReadTextFile(dir / "plot_actions.tsv").value_or("");
  EXPECT_NE(tsv.find("# stage_label left none right left_45 right_45"), std::string::npos) << tsv;
  EXPECT_NE(io::ReadTextFile(dir / "plots.gnuplot").value_or("").find("title 'RIGHT_45'"),
            std::string::npos);
  std::filesystem::remove_all(dir);
}

struct EvalRun {
  int code = -1;
  std::string out;
  std::string err;
};

// `uavcr-train eval` in process, with `args` as its flags.
EvalRun Eval(std::vector<std::string> args) {
  args.insert(args.begin(), "eval");
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  std::ostringstream out, err;
  EvalRun run;
  run.code = EvalCommand(static_cast<int>(argv.size()), argv.data(), out, err);
  run.out = out.str();
  run.err = err.str();
  return run;
}

// Issue 13: a mixed stage trains, flies its range and share, validates on its own mix in the
// validation domain, and its model.json says which seeds and domains it used.
TEST(TrainRun, AMixedStageTrainsAndRecordsItsSeedDomains) {
  const auto dir = TempDir("mixed");
  TrainOptions o = Tiny(dir, "3:20,2-6:40:nc-share=0.3:city=0.5");
  o.validation_seed = 7;
  ASSERT_TRUE(RunTraining(o).ok());

  auto rows = ReadEpisodeCsv(dir / "episodes.csv");
  ASSERT_TRUE(rows.ok()) << rows.status();
  ASSERT_EQ(rows->size(), 60u);
  std::set<int> sizes;
  int non_cooperative = 0;
  for (const EpisodeRow& r : *rows) {
    if (r.stage == 0) {
      EXPECT_EQ(r.agents, 3);
      EXPECT_EQ(r.non_cooperative, 0);
      continue;
    }
    EXPECT_GE(r.agents, 2);
    EXPECT_LE(r.agents, 6);
    EXPECT_LT(r.non_cooperative, r.agents);
    sizes.insert(r.agents);
    non_cooperative += r.non_cooperative;
  }
  EXPECT_GT(sizes.size(), 2u);
  EXPECT_GT(non_cooperative, 0);
  // The action figure labels the mixed stage with the range of UAVs it flew.
  const std::string label =
      absl::StrCat("\"stage 2 (", *sizes.begin(), "-", *sizes.rbegin(), " UAVs)\"");
  EXPECT_NE(io::ReadTextFile(dir / "plot_actions.tsv").value_or("").find(label), std::string::npos)
      << label;
  for (const char* png : {"reward.png", "los.png", "los_steps.png", "actions.png"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / png)) << png;
  }
  for (const char* stage : {"stage1_eval.txt", "stage2_eval.txt"}) {
    auto text = io::ReadTextFile(dir / stage);
    ASSERT_TRUE(text.ok()) << stage;
    EXPECT_NE(text->find("validation domain (seed 7)"), std::string::npos) << *text;
  }

  auto model = model::LoadModel(dir / "models" / "dgn" / "2");
  ASSERT_TRUE(model.ok()) << model.status();
  const auto& training = model->info.training();
  EXPECT_EQ(training.seed(), 3u);
  EXPECT_EQ(training.validation_seed(), 7u);
  ASSERT_EQ(training.curriculum_size(), 2);
  const auto& mixed = training.curriculum(1);
  EXPECT_EQ(mixed.agents(), 2);
  EXPECT_EQ(mixed.agents_max(), 6);
  EXPECT_EQ(mixed.non_cooperative_share(), 0.3);
  EXPECT_EQ(mixed.city_share(), 0.5);
  EXPECT_EQ(mixed.patch_density_per_km2(), kPatchDensityPerKm2);
  EXPECT_EQ(training.curriculum(0).agents_max(), 3);
  EXPECT_EQ(training.curriculum(0).city_share(), 0.0);

  // The stage-end figures are those of the stage's own mix in the validation domain: `none`
  // on StageScenarios(kValidate, 7) gives them exactly.
  ASSERT_EQ(model->info.evaluation_size(), 3);
  const Stage validated = *ParseCurriculum("2-6:20:nc-share=0.3:city=0.5")->begin();
  SimOptions sim;
  sim.separation.lookahead_s = 20.0;
  const report::PolicyResult none =
      EvaluatePolicy(NonePolicy(), StageScenarios(validated, SeedDomain::kValidate, 7, 20), sim);
  for (const auto& f : model->info.evaluation()) {
    EXPECT_EQ(f.domain(), "validate") << f.policy();
    EXPECT_EQ(f.seed(), 7u);
    EXPECT_EQ(f.episodes(), 20);
    EXPECT_EQ(f.agents(), 2);
    EXPECT_EQ(f.stage(), "2-6:20:nc-share=0.3:city=0.5");
    if (f.policy() == "none") {
      EXPECT_EQ(f.los_per_episode(), none.summary.los_per_episode);
      EXPECT_EQ(f.solved_rate(), none.summary.solved_rate);
    }
  }
  // `eval --stage` on the validation domain flies the same set: the recorded figures again.
  const std::string json = (dir / "stage.json").string();
  const EvalRun run = Eval({"--model", (dir / "models" / "dgn" / "2").string(), "--stage",
                            model->info.evaluation(0).stage(), "--seed", "7", "--domain",
                            "validate", "--resume", "off", "--json", json});
  ASSERT_EQ(run.code, 0) << run.err;
  google::protobuf::Struct doc;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(*io::ReadTextFile(json), &doc).ok());
  EXPECT_EQ(doc.fields().at("episodes").number_value(), 20);
  EXPECT_EQ(doc.fields().at("domain").string_value(), "validate");
  const auto& measured = doc.fields().at("policies").struct_value().fields();
  for (const auto& f : model->info.evaluation()) {
    const auto& m = measured.at(f.policy()).struct_value().fields();
    EXPECT_EQ(m.at("solved_rate").number_value(), f.solved_rate()) << f.policy();
    EXPECT_EQ(m.at("los_per_episode").number_value(), f.los_per_episode()) << f.policy();
  }
  const EvalRun both = Eval(
      {"--model", (dir / "models" / "dgn" / "2").string(), "--stage", "3:10", "--scenarios", json});
  EXPECT_NE(both.code, 0);
  EXPECT_NE(both.err.find("give one of them"), std::string::npos) << both.err;
  const EvalRun bad =
      Eval({"--model", (dir / "models" / "dgn" / "2").string(), "--stage", "3:10,4:10"});
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.err.find("one stage, not 2"), std::string::npos) << bad.err;

  auto first = model::LoadModel(dir / "models" / "dgn" / "1");
  ASSERT_TRUE(first.ok()) << first.status();
  for (const auto& f : first->info.evaluation()) {
    EXPECT_EQ(f.domain(), "validate");
    EXPECT_EQ(f.stage(), "");  // an Algorithm 1 set of 3 UAVs
    EXPECT_EQ(f.agents(), 3);
  }
  std::filesystem::remove_all(dir);
}

// The checks of selection.csv, as read back.
struct CheckRow {
  int stage = 0;
  int stage_episode = 0;
  double solved = 0.0;
  double los = 0.0;
  bool best = false;
};

std::vector<CheckRow> Checks(const std::filesystem::path& csv) {
  std::vector<CheckRow> out;
  std::istringstream in(io::ReadTextFile(csv).value_or(""));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "stage,stage_episode,episode,solved_rate,los_per_episode,best");
  while (std::getline(in, line)) {
    CheckRow r;
    int episode = 0;
    int best = 0;
    EXPECT_EQ(std::sscanf(line.c_str(), "%d,%d,%d,%lf,%lf,%d", &r.stage, &r.stage_episode, &episode,
                          &r.solved, &r.los, &best),
              6)
        << line;
    r.best = best != 0;
    out.push_back(r);
  }
  return out;
}

// Issue 13: the stage publishes its best check on the validation domain (the loader's model
// flies that check's figures again), and ends after `patience` checks without a better one.
TEST(TrainRun, SelectionPublishesTheBestCheckAndStopsAfterItsPatience) {
  const auto dir = TempDir("select");
  TrainOptions o = Tiny(dir, "4:400");
  o.select = {.every = 25, .episodes = 30, .patience = 3};
  ASSERT_TRUE(RunTraining(o).ok());
  const std::vector<CheckRow> checks = Checks(dir / "selection.csv");
  ASSERT_GE(checks.size(), 2u);
  // The rule, replayed on the log: the best so far, and where the patience ran out.
  const CheckRow* best = nullptr;
  int stale = 0;
  int expected_stop = 400;
  for (const CheckRow& c : checks) {
    const bool better = best == nullptr || c.solved > best->solved ||
                        (c.solved == best->solved && c.los < best->los);
    EXPECT_EQ(c.best, better) << c.stage_episode;
    stale = better ? 0 : stale + 1;
    if (better) best = &c;
    if (stale == 3) {
      expected_stop = c.stage_episode;
      break;
    }
  }
  EXPECT_EQ(checks.back().stage_episode, expected_stop);
  ASSERT_NE(best, nullptr);
  EXPECT_EQ(Rows(dir / "episodes.csv").size(), static_cast<size_t>(expected_stop));
  auto model = model::LoadModel(dir / "models" / "dgn" / "1");
  ASSERT_TRUE(model.ok()) << model.status();
  EXPECT_EQ(model->info.training().episodes(), expected_stop);
  EXPECT_NE(model->info.description().find(
                absl::StrCat("weights of episode ", best->stage_episode, " of the stage")),
            std::string::npos)
      << model->info.description();
  // The published weights are the best check's: flown again through the loader on the
  // check's own validation episodes, they give its figures exactly.
  const std::string json = (dir / "check.json").string();
  const EvalRun run =
      Eval({"--model", (dir / "models" / "dgn" / "1").string(), "--agents", "4", "--episodes", "30",
            "--seed", "1", "--domain", "validate", "--json", json, "--resume", "off"});
  ASSERT_EQ(run.code, 0) << run.err;
  google::protobuf::Struct doc;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(*io::ReadTextFile(json), &doc).ok());
  const auto& dgn =
      doc.fields().at("policies").struct_value().fields().at("dgn").struct_value().fields();
  EXPECT_EQ(dgn.at("solved_rate").number_value(), best->solved);
  EXPECT_EQ(dgn.at("los_per_episode").number_value(), best->los);
  // Figures can tie between checks, weights cannot: checks do not touch training, so the
  // published weights are bit for bit those of the same run without selection stopped at
  // the best check's episode, and differ from those at the stop.
  auto weights_at = [&](int episodes) {
    const auto plain = TempDir(absl::StrCat("select_plain_", episodes));
    EXPECT_TRUE(RunTraining(Tiny(plain, absl::StrCat("4:", episodes))).ok());
    const std::string bytes =
        io::ReadTextFile(plain / "models" / "dgn" / "1" / "weights.bin").value_or("");
    std::filesystem::remove_all(plain);
    return bytes;
  };
  const std::string published =
      io::ReadTextFile(dir / "models" / "dgn" / "1" / "weights.bin").value_or("a");
  EXPECT_TRUE(published == weights_at(best->stage_episode));
  if (best->stage_episode != expected_stop) {
    EXPECT_FALSE(published == weights_at(expected_stop));
  }
  std::filesystem::remove_all(dir);
}

// The selection is part of the checkpoint: the best weights, the checks and how many of them
// found nothing better. Without learning (the replay restarts empty on --resume, so a
// learning run cannot repeat itself exactly) every check ties with the first; a run stopped
// between two checks and resumed stops at the same check as one run in one go, and
// publishes the first check's weights, read back from the checkpoint.
TEST(TrainRun, SelectionCarriesOverAResume) {
  auto run = [](const std::filesystem::path& dir, int stop_after) {
    TrainOptions o = Tiny(dir, "3:200");
    o.learn_start = 1000000;
    o.select = {.every = 20, .episodes = 10, .patience = 3};
    o.max_episodes = stop_after;
    EXPECT_TRUE(RunTraining(o).ok());
    if (stop_after > 0) {
      o.max_episodes = 0;
      o.resume = dir;
      const absl::Status resumed = RunTraining(o);
      EXPECT_TRUE(resumed.ok()) << resumed;
    }
  };
  const auto whole = TempDir("select_whole");
  const auto parts = TempDir("select_parts");
  run(whole, 0);
  run(parts, 70);
  const std::vector<CheckRow> checks = Checks(parts / "selection.csv");
  ASSERT_EQ(checks.size(), 4u);
  EXPECT_TRUE(checks[0].best);
  EXPECT_EQ(checks.back().stage_episode, 80);
  EXPECT_EQ(Rows(whole / "episodes.csv"), Rows(parts / "episodes.csv"));
  EXPECT_EQ(io::ReadTextFile(whole / "selection.csv").value_or("a"),
            io::ReadTextFile(parts / "selection.csv").value_or("b"));
  const auto w = std::filesystem::path("models") / "dgn" / "1" / "weights.bin";
  EXPECT_EQ(io::ReadTextFile(whole / w).value_or("a"), io::ReadTextFile(parts / w).value_or("b"));
  std::filesystem::remove_all(whole);
  std::filesystem::remove_all(parts);
}

TEST(StageSelection, StateRoundTripsAndTiesKeepTheEarlierCheck) {
  const SelectionState s{.checks = 7,
                         .best_episode = 120,
                         .best = {0.1 + 0.2, 1.0 / 3.0},
                         .stale = 2,
                         .last_check = 160};
  auto back = SelectionStateFromString(SelectionStateToString(s));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(*back, s);
  EXPECT_FALSE(SelectionStateFromString("7 120").ok());
  const SelectionScore a{.solved_rate = 0.9, .los_per_episode = 0.2};
  EXPECT_FALSE(a.BetterThan(a));
  EXPECT_TRUE((SelectionScore{0.9, 0.1}).BetterThan(a));
  EXPECT_TRUE((SelectionScore{0.95, 0.5}).BetterThan(a));
  EXPECT_FALSE((SelectionScore{0.85, 0.0}).BetterThan(a));
}

TEST(TrainRun, EvalWritesTheJsonKeys) {
  const auto dir = TempDir("eval");
  ASSERT_TRUE(RunTraining(Tiny(dir, "3:20")).ok());
  const std::string model = (dir / "models" / "dgn" / "1").string();
  const std::string json = (dir / "eval.json").string();
  const EvalRun run =
      Eval({"--model", model, "--agents", "4", "--episodes", "30", "--seed", "5", "--json", json});
  ASSERT_EQ(run.code, 0) << run.err;
  std::ifstream in(json);
  std::stringstream text;
  text << in.rdbuf();
  google::protobuf::Struct doc;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(text.str(), &doc).ok()) << text.str();
  const auto& f = doc.fields();
  EXPECT_EQ(f.at("agents").number_value(), 4);
  EXPECT_EQ(f.at("episodes").number_value(), 30);
  EXPECT_EQ(f.at("seed").number_value(), 5);
  EXPECT_EQ(f.at("domain").string_value(), "evaluate");
  const auto& policies = f.at("policies").struct_value().fields();
  for (const char* p : {"dgn", "mvp", "mvp_continuous", "none"}) {
    ASSERT_TRUE(policies.count(p)) << p;
    const auto& m = policies.at(p).struct_value().fields();
    for (const char* key : {"solved_rate", "los_per_episode", "los_steps_per_episode",
                            "nmac_episodes", "mean_abs_deviation_deg"}) {
      EXPECT_TRUE(m.count(key)) << p << "." << key;
    }
  }
  EXPECT_EQ(policies.at("none").struct_value().fields().at("solved_rate").number_value(), 0.0);
  std::filesystem::remove_all(dir);
}

// --domain validate: the same command on the validation domain's scenarios, for choices that
// must not read the figures to be reported.
TEST(TrainRun, EvalFliesTheValidationDomainWhenAsked) {
  const auto dir = TempDir("eval_domain");
  ASSERT_TRUE(RunTraining(Tiny(dir, "3:20")).ok());
  const std::string model = (dir / "models" / "dgn" / "1").string();
  google::protobuf::Struct docs[2];
  const char* domains[2] = {"evaluate", "validate"};
  for (int d = 0; d < 2; ++d) {
    const std::string json = (dir / (std::string(domains[d]) + ".json")).string();
    const EvalRun run = Eval({"--model", model, "--agents", "4", "--episodes", "30", "--seed", "5",
                              "--domain", domains[d], "--json", json, "--resume", "off"});
    ASSERT_EQ(run.code, 0) << run.err;
    EXPECT_NE(run.out.find(std::string(domains[d]) + " domain"), std::string::npos) << run.out;
    ASSERT_TRUE(
        google::protobuf::util::JsonStringToMessage(*io::ReadTextFile(json), &docs[d]).ok());
    EXPECT_EQ(docs[d].fields().at("domain").string_value(), domains[d]);
  }
  // `none` on the validation domain's scenarios, exactly.
  SimOptions sim;
  sim.separation.lookahead_s = 20.0;
  const report::PolicyResult none =
      EvaluatePolicy(NonePolicy(), EvalScenarios(4, 30, 5, 0, SeedDomain::kValidate), sim);
  const auto& validated =
      docs[1].fields().at("policies").struct_value().fields().at("none").struct_value().fields();
  EXPECT_EQ(validated.at("los_steps_per_episode").number_value(),
            none.summary.los_steps_per_episode);
  const auto& evaluated =
      docs[0].fields().at("policies").struct_value().fields().at("none").struct_value().fields();
  EXPECT_NE(evaluated.at("los_steps_per_episode").number_value(),
            none.summary.los_steps_per_episode);
  const EvalRun train = Eval({"--model", model, "--domain", "train"});
  EXPECT_NE(train.code, 0);
  std::filesystem::remove_all(dir);
}

TEST(TrainRun, EvalDrawsTheRequestedEpisodes) {
  const auto dir = TempDir("eval_svg");
  ASSERT_TRUE(RunTraining(Tiny(dir, "3:20")).ok());
  const std::string model = (dir / "models" / "dgn" / "1").string();
  const std::string svg = (dir / "svg").string();
  const EvalRun run = Eval(
      {"--model", model, "--agents", "3", "--episodes", "5", "--svg", svg, "--svg-episodes", "2"});
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.out.find("wrote 2 SVG files"), std::string::npos) << run.out;
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(svg)) {
    std::ifstream in(entry.path());
    std::stringstream text;
    text << in.rdbuf();
    EXPECT_NE(text.str().find("<svg"), std::string::npos) << entry.path();
    EXPECT_NE(text.str().find("(dgn)"), std::string::npos) << entry.path();
    ++files;
  }
  EXPECT_EQ(files, 2);
  std::filesystem::remove_all(dir);
}

TEST(TrainRun, EvalFliesTheScenariosOfAFile) {
  const auto dir = TempDir("eval_file");
  ASSERT_TRUE(RunTraining(Tiny(dir, "3:20")).ok());
  const std::string model = (dir / "models" / "dgn" / "1").string();
  // Sizes a generated set never mixes: 3 UAVs, then 5 with two non-cooperative.
  std::vector<Scenario> set = {EvalScenarios(3, 1, 7, 0)[0], EvalScenarios(5, 1, 7, 2)[0],
                               EvalScenarios(4, 1, 7, 0)[0]};
  set[1].name = "five";
  const std::string file = (dir / "set.json").string();
  ASSERT_TRUE(io::WriteScenarioFile(file, set).ok());
  const std::string json = (dir / "eval.json").string();
  const EvalRun run =
      Eval({"--model", model, "--scenarios", file, "--episodes", "2", "--json", json});
  ASSERT_EQ(run.code, 0) << run.err;
  google::protobuf::Struct doc;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(*io::ReadTextFile(json), &doc).ok());
  const auto& f = doc.fields();
  EXPECT_EQ(f.at("episodes").number_value(), 2);  // --episodes caps the file's three
  EXPECT_EQ(f.at("agents").number_value(), 5);
  EXPECT_EQ(f.at("non_cooperative").number_value(), 2);
  EXPECT_EQ(f.at("scenarios").string_value(), file);
  // The figures are those of the file's first two scenarios flown in process.
  auto loaded = model::LoadModel(model);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  SimOptions sim;
  sim.separation.radius_m = loaded->info.radius_m();
  sim.separation.half_height_m = loaded->info.half_height_m();
  sim.separation.lookahead_s = loaded->info.lookahead_s();
  auto read = io::ReadScenarioFile(file);
  ASSERT_TRUE(read.ok()) << read.status();
  read->resize(2);
  // eval follows every policy with resumption unless --resume off.
  EXPECT_TRUE(f.at("resume").bool_value());
  const report::PolicyResult mvp =
      EvaluatePolicy(ResumePolicy(std::make_shared<MvpPolicy>()), *read, sim);
  const auto& m = f.at("policies").struct_value().fields().at("mvp").struct_value().fields();
  EXPECT_EQ(m.at("los_steps_per_episode").number_value(), mvp.summary.los_steps_per_episode);
  EXPECT_EQ(m.at("solved").number_value(), mvp.summary.solved);

  // A bad file is refused with the file, scenario, UAV and field in the message.
  v1::Scenario bad = io::ScenarioToProto(set[1]);
  bad.mutable_uavs(3)->set_ground_speed_mps(-1.0);
  const std::string bad_file = (dir / "bad.json").string();
  ASSERT_TRUE(io::WriteTextFile(bad_file, io::MessageToJson(bad)).ok());
  const EvalRun refused = Eval({"--model", model, "--scenarios", bad_file});
  EXPECT_EQ(refused.code, 1);
  EXPECT_NE(refused.err.find("INVALID_ARGUMENT"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find(bad_file), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("scenario \"five\" uav[3]"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("ground_speed_mps"), std::string::npos) << refused.err;
  const EvalRun missing = Eval({"--model", model, "--scenarios", (dir / "missing.json").string()});
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.err.find("NOT_FOUND"), std::string::npos) << missing.err;
  // Flags a scenario file makes meaningless are refused, not dropped.
  const EvalRun ignored = Eval({"--model", model, "--scenarios", file, "--seed", "3"});
  EXPECT_EQ(ignored.code, 2) << ignored.err;
  EXPECT_NE(ignored.err.find("--seed does not apply with --scenarios"), std::string::npos)
      << ignored.err;
  std::filesystem::remove_all(dir);
}

// Regression (acceptance): `--stage 2-6:30:... --episodes 10` flew 30 episodes, `--stage ...
// --agents 4` and `--scenarios set.json --domain validate` flew as if the flag were absent.
// A flag the set does not use is a usage error saying why; its default is no error.
TEST(TrainRun, EvalRefusesFlagsTheSetDoesNotUse) {
  const std::string model = "/nonexistent/models/dgn/1";  // refused before it is read
  struct Case {
    std::vector<std::string> args;
    const char* message;
  };
  const Case cases[] = {
      {{"--stage", "2-6:30:nc-share=0.3", "--episodes", "10"},
       "--episodes does not apply with --stage 2-6:30:nc-share=0.3: the stage's EPISODES is "
       "the set's size"},
      {{"--stage", "2-6:30", "--agents", "4"},
       "--agents does not apply with --stage 2-6:30: the stage's AGENTS (N or LO-HI) gives "
       "each episode's UAVs"},
      {{"--non-cooperative=1", "--stage", "4:30"},
       "--non-cooperative does not apply with --stage 4:30: the stage's fields"},
      {{"--scenarios", "set.json", "--domain", "validate"},
       "--domain does not apply with --scenarios: the file's scenarios are not drawn from a "
       "seed domain"},
      {{"--scenarios", "set.json", "--seed", "3"}, "--seed does not apply with --scenarios"},
      {{"--scenarios", "set.json", "--agents", "4"},
       "--agents does not apply with --scenarios: each scenario of the file has its own UAVs"},
      {{"--scenarios", "set.json", "--non-cooperative", "1"},
       "--non-cooperative does not apply with --scenarios"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = {"--model", model};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const EvalRun run = Eval(args);
    EXPECT_EQ(run.code, 2) << c.args[0] << " " << c.args[1] << ": " << run.err;
    EXPECT_EQ(run.err.rfind(std::string("uavcr-train eval: ") + c.message, 0), 0u) << run.err;
  }
  // What applies still runs into the model (which is missing here): no usage error.
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"--stage", "2-6:3", "--seed", "2", "--domain", "validate"},
           {"--scenarios", "set.json", "--episodes", "2"}}) {
    std::vector<std::string> full = {"--model", model};
    full.insert(full.end(), args.begin(), args.end());
    const EvalRun run = Eval(full);
    EXPECT_EQ(run.code, 1) << args[0] << ": " << run.err;
    EXPECT_EQ(run.err.find("does not apply"), std::string::npos) << run.err;
  }
}

}  // namespace
}  // namespace uavcr::trainer
