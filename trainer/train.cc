#include "trainer/train.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_replace.h"
#include "cli/revision.h"
#include "core/dgn_eigen.h"
#include "core/episode.h"
#include "core/mvp.h"
#include "core/params.h"
#include "core/random.h"
#include "core/scenario.h"
#include "core/shield.h"
#include "model/model_store.h"
#include "model/model_writer.h"
#include "model/weights_file.h"
#include "trainer/episode_log.h"
#include "trainer/episode_mix.h"
#include "trainer/evaluation.h"
#include "trainer/n_step.h"
#include "trainer/plots.h"
#include "trainer/replay_buffer.h"
#include "trainer/stage_selection.h"

namespace uavcr::trainer {
namespace {

using Clock = std::chrono::steady_clock;

// Where a run is, saved with each checkpoint so --resume continues from it.
struct Progress {
  int stage = 0;
  int stage_episode = 0;
  int global_episode = 0;
  double wall_s = 0.0;
  std::vector<int64_t> versions;  // published per finished stage
  std::string rng_state;
  long long decisions = 0;
  long long updates = 0;
  long long due_carry = 0;  // of a run on several ranks: TakeDueRounds' carry
  std::string selection;    // the stage's SelectionState; empty without selection
};

absl::Status SaveProgress(const std::filesystem::path& path, const Progress& p) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp);
    f << "stage " << p.stage << "\nstage_episode " << p.stage_episode << "\nglobal_episode "
      << p.global_episode << "\nwall_s " << absl::StrFormat("%.3f", p.wall_s) << "\ndecisions "
      << p.decisions << "\nupdates " << p.updates << "\ndue_carry " << p.due_carry << "\nversions";
    for (int64_t v : p.versions) f << " " << v;
    f << "\nrng " << p.rng_state << "\n";
    if (!p.selection.empty()) f << "selection " << p.selection << "\n";
    if (!f) return absl::InternalError(absl::StrCat(tmp.string(), ": write failed"));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) return absl::InternalError(absl::StrCat(path.string(), ": ", ec.message()));
  return absl::OkStatus();
}

absl::StatusOr<Progress> LoadProgress(const std::filesystem::path& path) {
  std::ifstream f(path);
  if (!f) return absl::NotFoundError(absl::StrCat(path.string(), ": cannot open"));
  Progress p;
  std::string line;
  while (std::getline(f, line)) {
    std::istringstream is(line);
    std::string key;
    is >> key;
    if (key == "stage") {
      is >> p.stage;
    } else if (key == "stage_episode") {
      is >> p.stage_episode;
    } else if (key == "global_episode") {
      is >> p.global_episode;
    } else if (key == "wall_s") {
      is >> p.wall_s;
    } else if (key == "decisions") {
      is >> p.decisions;
    } else if (key == "updates") {
      is >> p.updates;
    } else if (key == "due_carry") {
      is >> p.due_carry;
    } else if (key == "versions") {
      int64_t v;
      while (is >> v) p.versions.push_back(v);
    } else if (key == "rng") {
      std::getline(is, p.rng_state);
    } else if (key == "selection") {
      std::getline(is >> std::ws, p.selection);
    }
  }
  if (p.rng_state.empty()) {
    return absl::DataLossError(absl::StrCat(path.string(), ": no generator state"));
  }
  return p;
}

std::string NowRfc3339() {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string FormatDuration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = static_cast<long>(s + 0.5);
  return absl::StrFormat("%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
}

double Epsilon(const TrainOptions& o, int stage, int stage_episode) {
  const double start = stage == 0 ? o.eps_start : o.eps_start_finetune;
  if (o.eps_decay_episodes <= 0) return o.eps_end;
  const double f = std::min(1.0, static_cast<double>(stage_episode) / o.eps_decay_episodes);
  return std::max(o.eps_end, start + (o.eps_end - start) * f);
}

// The validation set of a stage's end: episodes 0..stage.episodes-1 of the stage's mix in the
// validation domain.
struct StageValidation {
  Stage stage;  // its episodes: the set's size
  uint64_t seed = 0;
};

uavcr::v1::EvaluationFigures Figures(const report::PolicyResult& r, const StageValidation& setup) {
  uavcr::v1::EvaluationFigures f;
  f.set_policy(r.policy);
  f.set_agents(setup.stage.agents);
  f.set_episodes(setup.stage.episodes);
  f.set_seed(setup.seed);
  f.set_domain(SeedDomainName(SeedDomain::kValidate));
  if (setup.stage.Mixed()) f.set_stage(StageToString(setup.stage));
  f.set_solved_rate(r.summary.solved_rate);
  f.set_los_per_episode(r.summary.los_per_episode);
  f.set_los_steps_per_episode(r.summary.los_steps_per_episode);
  f.set_nmac_episodes(r.summary.nmac_episodes);
  f.set_mean_abs_deviation_deg(r.summary.mean_abs_deviation_deg);
  f.set_non_cooperative(setup.stage.non_cooperative);
  return f;
}

// FNV-1a over `n` bytes, continuing from `h`.
uint64_t Fnv(const void* data, size_t n, uint64_t h = 0xcbf29ce484222325ULL) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 0x100000001b3ULL;
  return h;
}

constexpr char kSelectionCsvHeader[] =
    "stage,stage_episode,episode,solved_rate,los_per_episode,best";

// <out>/selection.csv holding the checks before a run's position (stage, stage episode), open
// for the next ones: a resumed run repeats the checks after its checkpoint.
absl::Status OpenSelectionCsv(const std::filesystem::path& path, int stage, int stage_episode,
                              std::ofstream* out) {
  std::vector<std::string> keep;
  if (std::ifstream in(path); in) {
    std::string line;
    while (std::getline(in, line)) {
      int row_stage = 0;
      int row_episode = 0;
      if (std::sscanf(line.c_str(), "%d,%d,", &row_stage, &row_episode) != 2) continue;
      if (row_stage < stage || (row_stage == stage && row_episode <= stage_episode)) {
        keep.push_back(line);
      }
    }
  }
  out->open(path, std::ios::trunc);
  *out << kSelectionCsvHeader << "\n";
  for (const std::string& line : keep) *out << line << "\n";
  out->flush();
  if (!*out) return absl::InternalError(absl::StrCat(path.string(), ": write failed"));
  return absl::OkStatus();
}

class Trainer {
 public:
  Trainer(const TrainOptions& o, RankGroup* ranks)
      : o_(o), env_(o.env), ranks_(ranks), selection_(o.select, o.validation_seed) {}

  absl::Status Run();

 private:
  // Updates of one episode, for its mean loss and the train_every cadence.
  struct EpisodeUpdates {
    double loss_sum = 0.0;
    int count = 0;
    int since_update = 0;  // stored transitions since the last update round
    int due = 0;           // update rounds deferred to the end of the episode (ranks)
  };

  // A single process: one episode, learning as it flies.
  absl::Status RunEpisode(int stage_index);
  // A rank of a group: one episode per rank, then the gradient steps of all, together.
  absl::Status RunRound(int stage_index);
  absl::Status CheckSameRun();
  // The episode of this process, `offset` episodes after the next one of the run (its rank).
  // learn_inline: update as due (else count the due rounds in `updates`).
  void FlyEpisode(int stage_index, int offset, bool learn_inline, EpisodeUpdates* updates,
                  EpisodeRow* row);
  // FlyEpisode's steps, in order.
  Scenario DrawScenario(const Stage& stage, int offset, int* non_cooperative);
  EpisodeRow StartRow(int stage_index, int offset, double eps, const Scenario& scenario,
                      int non_cooperative);
  bool ChooseActions(const Observation& obs, double eps, std::vector<int>* actions, Transition* t);
  // The teacher's verdict on the advised UAVs' `actions`: its own where it overrides them,
  // marked in t->taught.
  void Teach(const Observation& obs, std::vector<int>* actions, Transition* t);
  void StoreAndLearn(Transition t, bool learn_inline, EpisodeUpdates* updates);
  void Learn(EpisodeUpdates* updates);
  // The flown episode's figures into its row.
  void FinishRow(EpisodeRow* row, const EpisodeUpdates& updates) const;
  // The row into the log and the progress line; the run moves on by one episode.
  void EndEpisode(EpisodeRow row);

  // A validation check of the acting network within stage `s` (trainer/stage_selection.h);
  // sets `stop` when the stage has had its patience.
  absl::Status Check(int stage_index, bool* stop);
  // The stage's last check if it is not yet done, then its best weights into the learner.
  absl::Status EndSelection(int stage_index);
  absl::Status ResumeSelection(const std::filesystem::path& checkpoint);
  // The stage's flown episodes (an early stop flies fewer than the curriculum's).
  int FlownInStage(int stage_index) const;
  // Which weights the stage keeps and why, one line ("" without selection).
  std::string SelectionSummary(int flown, int planned) const;

  absl::Status FinishStage(int stage_index);
  // FinishStage's steps, in order.
  StageValidation StageEvalSetup(int stage_index) const;
  std::vector<report::PolicyResult> EvaluateStage(const StageValidation& setup);
  int SolvedInTraining(int stage_index) const;
  void ReportStage(int stage_index, const StageValidation& setup,
                   const std::vector<report::PolicyResult>& results, int solved_in_training);
  absl::Status PublishStage(int stage_index, const StageValidation& setup,
                            const std::vector<report::PolicyResult>& results,
                            int solved_in_training);
  void SetProvenance(int stage_index, uavcr::v1::ModelInfo* info) const;

  absl::Status Checkpoint();
  void PrintProgress(bool force);

  const TrainOptions& o_;
  TrainEnv env_;
  RankGroup* ranks_;               // null: a single process
  std::filesystem::path out_dir_;  // o_.out_dir, or its rank<r>/ for rank r > 0
  bool progress_ = false;          // o_.progress on rank 0
  // A rank's updates after the last round: the loss of the rows of the next round.
  EpisodeUpdates round_updates_;
  std::unique_ptr<Learner> learner_;
  std::shared_ptr<const DgnEigen> acting_;
  std::unique_ptr<ReplayBuffer> replay_;
  std::mt19937_64 rng_;
  Progress p_;
  std::vector<EpisodeRow> rows_;
  std::ofstream csv_;
  Batch batch_;
  FeatureMatrix q_;  // Q values of the last forward (its storage reused)
  NonePolicy none_;
  std::shared_ptr<const ShieldPolicy> teacher_;  // null without o_.teacher
  bool teaching_ = false;                        // the teacher watches this episode
  long long taught_ = 0;                         // advisories the teacher replaced
  Clock::time_point start_;
  double wall_offset_s_ = 0.0;
  Clock::time_point last_print_{};
  int obs_dim_ = 0;
  // Figures of the progress line, over the last episodes.
  double recent_reward_ = 0.0;
  double recent_los_ = 0.0;
  int64_t last_published_ = 0;
  StageSelection selection_;
  NamedTensors best_;            // the weights of the stage's best check
  std::ofstream selection_csv_;  // rank 0: every check, <out>/selection.csv
  int session_first_episode_ = 0;
  long long session_first_decisions_ = 0;

  int rank() const { return ranks_ != nullptr ? ranks_->rank() : 0; }
  bool lead() const { return rank() == 0; }

  double Wall() const {
    return wall_offset_s_ + std::chrono::duration<double>(Clock::now() - start_).count();
  }
};

absl::Status Trainer::Run() {
  obs_dim_ = FeatureDim(o_.env.features);
  LearnerOptions lo = o_.learner;
  lo.config.obs_dim = obs_dim_;
  auto learner = CreateLearner(o_.backend, lo);
  if (!learner.ok()) return learner.status();
  learner_ = std::move(*learner);
  learner_->set_rank_group(ranks_);
  replay_ = std::make_unique<ReplayBuffer>(o_.replay_capacity, obs_dim_);
  if (o_.teacher == "shield") {
    teacher_ = MakeShielded(std::make_shared<NonePolicy>(o_.env.actions));
  } else if (!o_.teacher.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("no teacher \"", o_.teacher, "\": shield or none"));
  } else if (o_.learner.margin_weight > 0.0) {
    return absl::InvalidArgumentError("a margin weight needs a teacher to pull toward");
  }
  // Rank 0 draws the single process's stream; every other rank a stream of its own.
  rng_.seed(o_.seed ^ 0x5eed5eedULL ^ (static_cast<uint64_t>(rank()) * 0x9e3779b97f4a7c15ULL));
  const std::string rank_dir = lead() ? "" : absl::StrCat("rank", rank());
  out_dir_ = lead() ? o_.out_dir : o_.out_dir / rank_dir;
  progress_ = o_.progress && lead();
  std::filesystem::create_directories(out_dir_);
  const std::filesystem::path csv_path = out_dir_ / "episodes.csv";

  if (!o_.resume.empty()) {
    const std::filesystem::path resume = lead() ? o_.resume : o_.resume / rank_dir;
    auto progress = LoadProgress(resume / "checkpoint" / "state.txt");
    if (!progress.ok()) return progress.status();
    p_ = *progress;
    std::istringstream rs(p_.rng_state);
    rs >> rng_;
    if (lead()) {
      std::vector<std::string> columns;
      auto rows = ReadEpisodeCsv(resume / "episodes.csv", &columns);
      if (!rows.ok()) return rows.status();
      if (columns != ActionColumns(o_.env.actions)) {
        return absl::InvalidArgumentError(absl::StrCat(
            (resume / "episodes.csv").string(), " counts the actions ", absl::StrJoin(columns, ","),
            ", not this run's ", absl::StrJoin(ActionColumns(o_.env.actions), ","),
            ": resume with the run's own --action-set"));
      }
      for (const EpisodeRow& r : *rows) {
        if (r.episode < p_.global_episode) rows_.push_back(r);
      }
      if (static_cast<int>(rows_.size()) != p_.global_episode) {
        return absl::DataLossError(absl::StrCat((resume / "episodes.csv").string(), " has ",
                                                rows_.size(), " episodes before ",
                                                p_.global_episode, ", the checkpoint's position"));
      }
    }
    // After the log, whose action columns say more plainly than the weights' shapes that
    // the run had another action set.
    if (auto st = learner_->LoadCheckpoint(resume / "checkpoint"); !st.ok()) return st;
    if (auto st = ResumeSelection(resume / "checkpoint"); !st.ok()) return st;
    wall_offset_s_ = p_.wall_s;
    if (!p_.versions.empty()) last_published_ = p_.versions.back();
    if (lead()) {
      std::fprintf(stderr,
                   "resuming %s at stage %d, episode %d (the replay buffer restarts empty)\n",
                   o_.resume.string().c_str(), p_.stage + 1, p_.global_episode);
    }
  }
  if (lead()) {
    // Rewrite the log so that it holds exactly the episodes before the current position.
    csv_.open(csv_path, std::ios::trunc);
    csv_ << CsvHeader(ActionColumns(o_.env.actions)) << "\n";
    for (const EpisodeRow& r : rows_) csv_ << CsvRow(r, o_.env.actions.size()) << "\n";
    csv_.flush();
    if (selection_.enabled()) {
      if (auto st = OpenSelectionCsv(out_dir_ / "selection.csv", p_.stage, p_.stage_episode,
                                     &selection_csv_);
          !st.ok()) {
        return st;
      }
    }
  }
  if (ranks_ != nullptr) {
    if (auto st = CheckSameRun(); !st.ok()) return st;
  }

  acting_ = learner_->ActingNet();
  start_ = Clock::now();
  session_first_episode_ = p_.global_episode;
  session_first_decisions_ = p_.decisions;
  for (int s = p_.stage; s < static_cast<int>(o_.curriculum.size()); ++s) {
    // A run resumed from a checkpoint taken at its early stop stops again at once.
    bool stop = selection_.Exhausted();
    while (p_.stage_episode < o_.curriculum[s].episodes && !stop) {
      if (o_.max_episodes > 0 && p_.global_episode - session_first_episode_ >= o_.max_episodes) {
        if (progress_)
          std::fprintf(stderr, "\nstopping after %d episodes (--max-episodes)\n", o_.max_episodes);
        return Checkpoint();
      }
      const int before = p_.global_episode;
      const int stage_before = p_.stage_episode;
      if (auto st = ranks_ != nullptr ? RunRound(s) : RunEpisode(s); !st.ok()) return st;
      if (selection_.Due(stage_before, p_.stage_episode)) {
        if (auto st = Check(s, &stop); !st.ok()) return st;
      }
      // A round moves on by several episodes: checkpoint when it passes a multiple.
      if (o_.checkpoint_every > 0 &&
          before / o_.checkpoint_every != p_.global_episode / o_.checkpoint_every) {
        if (auto st = Checkpoint(); !st.ok()) return st;
      }
    }
    if (progress_) PrintProgress(true);
    if (progress_) std::fprintf(stderr, "\n");
    if (auto st = EndSelection(s); !st.ok()) return st;
    if (lead()) {
      if (auto st = FinishStage(s); !st.ok()) return st;
    }
    p_.stage = s + 1;
    p_.stage_episode = 0;
    selection_.Reset();
    if (auto st = Checkpoint(); !st.ok()) return st;
  }
  if (!lead()) return absl::OkStatus();
  csv_.close();
  const double wall = Wall();
  const std::string speed = absl::StrFormat(
      "trained %d episodes in %s with %d rank(s): %.2f episodes/s, %.1f decisions/s (%.1f "
      "simulation steps/s), %lld updates\n",
      p_.global_episode, FormatDuration(wall), ranks_ != nullptr ? ranks_->size() : 1,
      p_.global_episode / wall, p_.decisions / wall,
      p_.decisions * (kDecisionIntervalS / kSimStepS) / wall, p_.updates);
  std::fputs(speed.c_str(), stderr);
  if (teacher_ != nullptr) {
    // Rank 0's own episodes: the ranks do not gather this count.
    std::fprintf(stderr, "the %s teacher %s %lld advisories in this session's episodes%s\n",
                 o_.teacher.c_str(), o_.student_flies ? "labelled" : "replaced", taught_,
                 ranks_ != nullptr ? " of rank 0" : "");
  }
  std::ofstream(out_dir_ / "speed.txt") << speed;
  if (auto st = WritePlots(rows_, ActionColumns(o_.env.actions), out_dir_); !st.ok()) {
    std::fprintf(stderr, "plots: %s\n", std::string(st.message()).c_str());
  }
  return absl::OkStatus();
}

absl::Status Trainer::RunEpisode(int s) {
  EpisodeUpdates updates;
  EpisodeRow row;
  FlyEpisode(s, 0, /*learn_inline=*/true, &updates, &row);
  FinishRow(&row, updates);
  EndEpisode(std::move(row));
  return absl::OkStatus();
}

absl::Status Trainer::RunRound(int s) {
  const int n = ranks_->size();
  const int r = ranks_->rank();
  // The stage's last round may need fewer ranks than there are; the others only learn.
  const bool flies = p_.stage_episode + r < o_.curriculum[s].episodes;
  EpisodeUpdates updates;
  EpisodeRow row;
  if (flies) {
    FlyEpisode(s, r, /*learn_inline=*/false, &updates, &row);
    FinishRow(&row, round_updates_);
  }
  // One collective a round (each costs a wake-up of every rank): the rows, and what the
  // ranks must agree on before they learn.
  const bool ready = replay_->size() >= std::max(o_.learn_start, o_.batch);
  std::vector<double> mine = RowToDoubles(row);
  mine.insert(mine.begin(),
              {flies ? 1.0 : 0.0, static_cast<double>(updates.due), ready ? 1.0 : 0.0});
  auto all = ranks_->AllGather(mine);
  if (!all.ok()) return all.status();
  long long due = 0;
  int all_ready = 0;
  const long long own_decisions = row.decisions;
  for (const std::vector<double>& v : *all) {
    due += std::llround(v[1]);
    all_ready += v[2] != 0.0;
    // Flying ranks are 0..k: their rows come in episode order.
    if (v[0] != 0.0) EndEpisode(RowFromDoubles(v.data() + 3, v.size() - 3));
  }
  // EndEpisode counted every rank's decisions; FlyEpisode had counted this rank's already.
  p_.decisions -= own_decisions;
  // Every rank must be able to sample. The mean of the due rounds gives each rank as many
  // steps per episode it flies as a single process takes (each step on N minibatches).
  const long long rounds = all_ready == n ? TakeDueRounds(due, n, &p_.due_carry) : 0;
  round_updates_ = EpisodeUpdates{};
  for (long long k = 0; k < rounds; ++k) Learn(&round_updates_);
  if (!ranks_->status().ok()) return ranks_->status();
  if (rounds > 0) acting_ = learner_->ActingNet();
  return absl::OkStatus();
}

// Ranks started with different flags, seeds or checkpoints would average the gradients of
// different networks: a fingerprint of what must agree, compared with rank 0's.
absl::Status Trainer::CheckSameRun() {
  const std::string run =
      absl::StrCat(CurriculumToString(o_.curriculum), "|", absl::StrJoin(o_.hyperparameters, ","),
                   "|", o_.seed, "|", p_.global_episode, "|", p_.updates);
  uint64_t h = Fnv(run.data(), run.size());
  for (const auto& [name, m] : learner_->Export()) {
    h = Fnv(name.data(), name.size(), h);
    h = Fnv(m.data(), sizeof(float) * m.size(), h);
  }
  auto all =
      ranks_->AllGather({static_cast<double>(h >> 32), static_cast<double>(h & 0xffffffffu)});
  if (!all.ok()) return all.status();
  for (size_t r = 1; r < all->size(); ++r) {
    if ((*all)[r] != (*all)[0]) {
      return absl::FailedPreconditionError(
          absl::StrCat("rank ", r,
                       "'s run differs from rank 0's (curriculum, hyper-parameters, --seed or "
                       "--resume point): start every rank with the same training flags"));
    }
  }
  return absl::OkStatus();
}

void Trainer::FlyEpisode(int s, int offset, bool learn_inline, EpisodeUpdates* updates,
                         EpisodeRow* row_out) {
  const Stage& stage = o_.curriculum[s];
  const double eps = Epsilon(o_, s, p_.stage_episode + offset);
  int non_cooperative = 0;
  const Scenario scenario = DrawScenario(stage, offset, &non_cooperative);
  EpisodeRow& row = *row_out;
  row = StartRow(s, offset, eps, scenario, non_cooperative);
  env_.Reset(scenario.traffic);
  // Drawn only with a teacher, so that runs without one keep their stream.
  teaching_ = teacher_ != nullptr && UniformReal(rng_, 0.0, 1.0) < o_.teacher_share;
  // Entries of UAVs that are not advised are ignored by the environment.
  std::vector<int> actions(scenario.traffic.size(), static_cast<int>(Action::kNone));
  NStepWindow window(o_.learner.n_step, o_.learner.gamma, o_.learner.bootstrap_unadvised);
  std::vector<Transition> complete;
  while (!env_.Done()) {
    Transition t;
    const bool any = ChooseActions(env_.observation(), eps, &actions, &t);
    const std::vector<double>& rewards = env_.Step(actions);
    ++p_.decisions;
    ++row.decisions;
    double team = 0.0;
    for (double r : rewards) team += r;
    row.reward += team / o_.env.reward_scale;
    if (any) window.Push(std::move(t));
    if (window.pending() == 0) continue;
    const Observation& next = env_.observation();
    complete.clear();
    window.Step(rewards, {next.features.data(), static_cast<size_t>(next.features.size())},
                next.advised, env_.Done(), &complete);
    for (Transition& c : complete) StoreAndLearn(std::move(c), learn_inline, updates);
  }
}

// The stage's scenario for episode p_.global_episode + offset (trainer/episode_mix.h), with
// o_.non_cooperative UAVs in a share of the episodes when the stage has none of its own.
Scenario Trainer::DrawScenario(const Stage& stage, int offset, int* non_cooperative) {
  Scenario scenario =
      StageScenario(stage, SeedDomain::kTrain, o_.seed,
                    static_cast<uint64_t>(p_.global_episode) + static_cast<uint64_t>(offset));
  // The draw from rng_ as it always was: only for stages without non-cooperative UAVs.
  if (stage.non_cooperative == 0 && stage.non_cooperative_share == 0.0 && o_.non_cooperative > 0 &&
      UniformReal(rng_, 0.0, 1.0) < o_.non_cooperative_share) {
    SetNonCooperative(std::min(o_.non_cooperative, scenario.traffic.size() - 1), &scenario.traffic);
  }
  *non_cooperative = scenario.traffic.non_cooperative();
  return scenario;
}

EpisodeRow Trainer::StartRow(int s, int offset, double eps, const Scenario& scenario,
                             int non_cooperative) {
  // The same scenario unmitigated: the reference line of the paper's LoS figure.
  const EpisodeStats unmitigated =
      uavcr::RunEpisode(scenario.traffic, none_, env_.sim_options()).stats;
  EpisodeRow row;
  row.episode = p_.global_episode + offset;
  row.stage = s;
  row.agents = scenario.traffic.size();
  row.non_cooperative = non_cooperative;
  row.epsilon = eps;
  row.unmitigated_los = unmitigated.los_events;
  row.unmitigated_los_steps = unmitigated.los_steps;
  return row;
}

// Epsilon-greedy on the acting network's Q values, for the advised UAVs only. When any UAV
// is advised, sets every entry of `actions` and fills the observation half of `t`; else
// leaves both alone and returns false.
bool Trainer::ChooseActions(const Observation& obs, double eps, std::vector<int>* actions,
                            Transition* t) {
  bool any = false;
  for (uint8_t a : obs.advised) any = any || a;
  if (!any) return false;
  const int n = static_cast<int>(actions->size());
  acting_->ForwardInto(obs.features, obs.adjacency, &q_);
  for (int i = 0; i < n; ++i) {
    (*actions)[i] = static_cast<int>(Action::kNone);
    if (!obs.advised[i]) continue;
    if (UniformReal(rng_, 0.0, 1.0) < eps) {
      (*actions)[i] = UniformIndex(rng_, o_.env.actions.size());
    } else {
      (*actions)[i] = ArgmaxAction(q_.row(i).data(), o_.env.actions.size());
    }
  }
  if (teaching_) Teach(obs, actions, t);
  t->num_agents = n;
  t->obs.assign(obs.features.data(), obs.features.data() + obs.features.size());
  t->adjacency.resize(static_cast<size_t>(n) * n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) t->adjacency[i * n + j] = obs.adjacency(i, j) != 0.0f;
  }
  t->actions.assign(actions->begin(), actions->end());
  t->mask = obs.advised;
  return true;
}

void Trainer::Teach(const Observation& obs, std::vector<int>* actions, Transition* t) {
  const Traffic& traffic = env_.traffic();
  const int n = static_cast<int>(actions->size());
  Decision proposal = HoldAll(traffic, o_.env.actions.size());
  for (int i = 0; i < n; ++i) {
    if (!obs.advised[i]) continue;
    proposal.uavs[i].advised = true;
    SetAction(o_.env.actions, traffic.uavs[i], (*actions)[i], &proposal.uavs[i]);
  }
  const Decision verdict = teacher_->Verify(obs.graph, traffic, std::move(proposal));
  t->taught.assign(n, 0);
  if (o_.student_flies) t->labels.assign(actions->begin(), actions->end());
  for (int i = 0; i < n; ++i) {
    if (!obs.advised[i] || !verdict.uavs[i].shield_changed) continue;
    const int chosen = ActionIndex(verdict.uavs[i].action);
    if (o_.student_flies) {
      t->labels[i] = static_cast<uint8_t>(chosen);
    } else {
      (*actions)[i] = chosen;
    }
    t->taught[i] = 1;
    ++taught_;
  }
}

// Stores the complete `t`, and every train_every stored transitions (once the buffer holds
// learn_start and a batch) runs updates_per_step updates, or with !learn_inline counts them
// as due.
void Trainer::StoreAndLearn(Transition t, bool learn_inline, EpisodeUpdates* updates) {
  replay_->Add(std::move(t));
  if (replay_->size() < std::max(o_.learn_start, o_.batch) ||
      ++updates->since_update < o_.train_every) {
    return;
  }
  updates->since_update = 0;
  if (!learn_inline) {
    ++updates->due;
    return;
  }
  Learn(updates);
  acting_ = learner_->ActingNet();
}

// One update round: updates_per_step gradient steps on minibatches of this process's replay.
void Trainer::Learn(EpisodeUpdates* updates) {
  for (int u = 0; u < o_.updates_per_step; ++u) {
    replay_->Sample(o_.batch, rng_, &batch_);
    updates->loss_sum += learner_->Update(batch_);
    ++updates->count;
    ++p_.updates;
  }
}

void Trainer::FinishRow(EpisodeRow* row, const EpisodeUpdates& updates) const {
  const EpisodeStats& st = env_.stats();
  row->los_events = st.los_events;
  row->los_steps = st.los_steps;
  row->nmac = st.nmac_events;
  row->actions = st.action_counts;
  row->loss = updates.count > 0 ? updates.loss_sum / updates.count : std::nan("");
  row->wall_s = Wall();
}

void Trainer::EndEpisode(EpisodeRow row) {
  if (ranks_ != nullptr) p_.decisions += row.decisions;
  if (lead()) {
    csv_ << CsvRow(row, o_.env.actions.size()) << "\n";
    if (p_.global_episode % 50 == 0) csv_.flush();
  }
  rows_.push_back(row);
  const double k = 0.02;  // progress line: exponential average over ~50 episodes
  recent_reward_ = rows_.size() == 1 ? row.reward : (1 - k) * recent_reward_ + k * row.reward;
  recent_los_ = rows_.size() == 1 ? row.los_events : (1 - k) * recent_los_ + k * row.los_events;
  ++p_.global_episode;
  ++p_.stage_episode;
  if (progress_) PrintProgress(false);
}

void Trainer::PrintProgress(bool force) {
  const auto now = Clock::now();
  if (!force && now - last_print_ < std::chrono::milliseconds(250)) return;
  last_print_ = now;
  int total = 0;
  for (const Stage& s : o_.curriculum) total += s.episodes;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double eps_rate =
      elapsed > 0 ? (p_.global_episode - session_first_episode_) / elapsed : 0.0;
  const double eta = eps_rate > 0 ? (total - p_.global_episode) / eps_rate : NAN;
  const EpisodeRow* last = rows_.empty() ? nullptr : &rows_.back();
  std::fprintf(stderr,
               "\rstage %d/%zu  episode %d/%d  eps %.3f  reward %.2f  LoS %.2f  "
               "%.1f ep/s  %.0f dec/s  elapsed %s  ETA %s   ",
               p_.stage + 1, o_.curriculum.size(), p_.global_episode, total,
               last ? last->epsilon : 0.0, recent_reward_, recent_los_, eps_rate,
               (p_.decisions - session_first_decisions_) / std::max(1e-9, elapsed),
               FormatDuration(Wall()).c_str(), FormatDuration(eta).c_str());
  std::fflush(stderr);
}

absl::Status Trainer::Checkpoint() {
  csv_.flush();
  const std::filesystem::path dir = out_dir_ / "checkpoint";
  if (auto st = learner_->SaveCheckpoint(dir); !st.ok()) return st;
  std::ostringstream rs;
  rs << rng_;
  p_.rng_state = rs.str();
  p_.wall_s = Wall();
  if (selection_.enabled()) {
    p_.selection = SelectionStateToString(selection_.state());
    if (selection_.state().best_episode >= 0) {
      if (auto st = model::WriteWeightsFile(dir / "best.bin", best_); !st.ok()) return st;
    }
  }
  return SaveProgress(dir / "state.txt", p_);
}

absl::Status Trainer::Check(int s, bool* stop) {
  std::vector<double> outcome = {0.0, 0.0};  // rank 0's: improved, exhausted
  if (lead()) {
    const SelectionScore score =
        selection_.Score(s, o_.curriculum[s], acting_, o_.env.features, o_.env.separation,
                         o_.env.actions, env_.sim_options());
    const bool improved = selection_.Record(p_.stage_episode, score);
    outcome = {improved ? 1.0 : 0.0, selection_.Exhausted() ? 1.0 : 0.0};
    const bool early = outcome[1] != 0.0 && p_.stage_episode < o_.curriculum[s].episodes;
    selection_csv_ << absl::StrFormat("%d,%d,%d,%.17g,%.17g,%d\n", s, p_.stage_episode,
                                      p_.global_episode, score.solved_rate, score.los_per_episode,
                                      improved ? 1 : 0);
    selection_csv_.flush();
    const SelectionState& st = selection_.state();
    std::fprintf(stderr,
                 "%sstage %d episode %d: validation solved %.3f, LoS/ep %.3f on %d episodes; "
                 "best %.3f at episode %d%s\n",
                 progress_ ? "\n" : "", s + 1, p_.stage_episode, score.solved_rate,
                 score.los_per_episode, selection_.options().episodes, st.best.solved_rate,
                 st.best_episode, early ? "; no better check in a row: stopping the stage" : "");
  }
  if (ranks_ != nullptr) {
    auto all = ranks_->AllGather(outcome);
    if (!all.ok()) return all.status();
    outcome = (*all)[0];
    if (!lead()) selection_.RecordOutcome(p_.stage_episode, outcome[0] != 0.0);
  }
  // The ranks hold the same weights: each keeps its own copy of the best.
  if (outcome[0] != 0.0) best_ = learner_->Export();
  *stop = outcome[1] != 0.0;
  return absl::OkStatus();
}

absl::Status Trainer::EndSelection(int s) {
  if (!selection_.enabled()) return absl::OkStatus();
  if (selection_.state().last_check != p_.stage_episode) {
    bool stop = false;
    if (auto st = Check(s, &stop); !st.ok()) return st;
  }
  if (selection_.state().best_episode == p_.stage_episode) return absl::OkStatus();
  // Import restarts the target network and Adam from these weights, as a version loaded
  // from disk would.
  if (auto st = learner_->Import(best_); !st.ok()) return st;
  acting_ = learner_->ActingNet();
  return absl::OkStatus();
}

absl::Status Trainer::ResumeSelection(const std::filesystem::path& checkpoint) {
  if (!selection_.enabled() || p_.selection.empty()) return absl::OkStatus();
  auto state = SelectionStateFromString(p_.selection);
  if (!state.ok()) return state.status();
  selection_.set_state(*state);
  if (state->best_episode < 0) return absl::OkStatus();
  auto best = model::ReadWeightsFile(checkpoint / "best.bin");
  if (!best.ok()) return best.status();
  best_ = *std::move(best);
  return absl::OkStatus();
}

std::string Trainer::SelectionSummary(int flown, int planned) const {
  if (!selection_.enabled()) return "";
  const SelectionState& st = selection_.state();
  std::string line = absl::StrFormat(
      "  weights of episode %d of the stage, the best of %d validation checks (solved %.3f, "
      "LoS/ep %.3f on %d episodes)",
      st.best_episode, st.checks, st.best.solved_rate, st.best.los_per_episode,
      selection_.options().episodes);
  if (flown < planned)
    absl::StrAppendFormat(&line, "; stopped early after %d of %d", flown, planned);
  return line + "\n";
}

int Trainer::FlownInStage(int s) const {
  int flown = 0;
  for (const EpisodeRow& r : rows_) flown += r.stage == s;
  return flown;
}

absl::Status Trainer::FinishStage(int s) {
  const StageValidation setup = StageEvalSetup(s);
  const std::vector<report::PolicyResult> results = EvaluateStage(setup);
  const int solved_in_training = SolvedInTraining(s);
  ReportStage(s, setup, results, solved_in_training);
  if (o_.model_root.empty()) return absl::OkStatus();
  return PublishStage(s, setup, results, solved_in_training);
}

StageValidation Trainer::StageEvalSetup(int s) const {
  StageValidation setup;
  setup.stage = o_.curriculum[s];
  setup.stage.episodes = o_.stage_eval_episodes;
  setup.seed = o_.validation_seed;
  return setup;
}

// Quick greedy validation (the same DgnPolicy the loader builds), beside mvp and none, on the
// stage's mix in the validation domain; nothing with no episodes.
std::vector<report::PolicyResult> Trainer::EvaluateStage(const StageValidation& setup) {
  SimOptions sim = env_.sim_options();
  const std::vector<Scenario> scenarios =
      StageScenarios(setup.stage, SeedDomain::kValidate, setup.seed, setup.stage.episodes);
  DgnPolicy dgn(acting_, o_.env.features, o_.env.separation, o_.env.actions);
  const MvpPolicy mvp(MvpOptions{.actions = o_.env.actions});
  std::vector<report::PolicyResult> results;
  if (setup.stage.episodes > 0) {
    results.push_back(EvaluatePolicy(dgn, scenarios, sim));
    results.push_back(EvaluatePolicy(mvp, scenarios, sim));
    results.push_back(EvaluatePolicy(none_, scenarios, sim));
  }
  return results;
}

// Training episodes of stage `s` without a loss of separation.
int Trainer::SolvedInTraining(int s) const {
  int solved = 0;
  for (const EpisodeRow& r : rows_) {
    if (r.stage == s && r.los_events == 0) ++solved;
  }
  return solved;
}

// The stage's summary on stderr and in <out>/stage<k>_eval.txt.
void Trainer::ReportStage(int s, const StageValidation& setup,
                          const std::vector<report::PolicyResult>& results,
                          int solved_in_training) {
  const Stage& stage = o_.curriculum[s];
  std::string summary = absl::StrFormat(
      "stage %d (%s) greedy validation on %d scenarios of the validation domain (seed %d):\n",
      s + 1, StageToString(stage), setup.stage.episodes, setup.seed);
  for (const report::PolicyResult& r : results) {
    absl::StrAppendFormat(&summary,
                          "  %-5s solved %.3f  LoS/ep %.3f  LoS steps/ep %.2f  NMAC eps %d  "
                          "|dev| %.1f deg\n",
                          r.policy, r.summary.solved_rate, r.summary.los_per_episode,
                          r.summary.los_steps_per_episode, r.summary.nmac_episodes,
                          r.summary.mean_abs_deviation_deg);
  }
  const int flown = FlownInStage(s);
  absl::StrAppendFormat(&summary, "  episodes without LoS during training: %d / %d\n",
                        solved_in_training, flown);
  absl::StrAppend(&summary, SelectionSummary(flown, stage.episodes));
  std::fputs(summary.c_str(), stderr);
  std::ofstream(out_dir_ / absl::StrCat("stage", s + 1, "_eval.txt")) << summary;
}

// The stage's model as the next version under the model root: architecture, features,
// action set and separation of the acting network, provenance, the stage's evaluation.
absl::Status Trainer::PublishStage(int s, const StageValidation& setup,
                                   const std::vector<report::PolicyResult>& results,
                                   int solved_in_training) {
  const Stage& stage = o_.curriculum[s];
  const int64_t version =
      o_.first_version > 0 ? o_.first_version + s : model::NextFreeVersion(o_.model_root, o_.name);
  uavcr::v1::ModelInfo info;
  info.set_name(o_.name);
  info.set_version(version);
  info.set_kind("dgn");
  const DgnConfig& c = acting_->config();
  auto* arch = info.mutable_architecture();
  arch->set_obs_dim(c.obs_dim);
  arch->set_hidden_dim(c.hidden_dim);
  arch->set_heads(c.heads);
  arch->set_head_dim(c.head_dim);
  arch->set_relation_layers(c.relation_layers);
  arch->set_num_actions(c.num_actions);
  arch->set_encoder_hidden_dim(c.encoder_hidden_dim);
  info.set_feature_set(std::string(FeatureSetName(o_.env.features)));
  model::SetActionSet(o_.env.actions, &info);
  info.set_turn_step_deg(kTurnStepDeg);
  info.set_radius_m(o_.env.separation.radius_m);
  info.set_half_height_m(o_.env.separation.half_height_m);
  info.set_lookahead_s(o_.env.separation.lookahead_s);
  SetProvenance(s, &info);
  for (const report::PolicyResult& r : results) *info.add_evaluation() = Figures(r, setup);
  const int flown = FlownInStage(s);
  info.set_description(absl::StrFormat(
      "DGN trained by uavcr-train: stage %d of %d (%s), %d episodes in total; %d / %d "
      "training episodes of this stage without LoS",
      s + 1, o_.curriculum.size(), StageToString(stage), info.training().episodes(),
      solved_in_training, flown));
  if (selection_.enabled()) {
    std::string chosen = SelectionSummary(flown, stage.episodes);
    absl::StrReplaceAll({{"\n", ""}, {"  ", " "}}, &chosen);
    info.set_description(absl::StrCat(info.description(), ";", chosen));
  }
  model::WriteModelOptions wo;
  wo.overwrite = o_.first_version > 0;
  auto dir = model::WriteModelVersion(o_.model_root, info, learner_->Export(), wo);
  if (!dir.ok()) return dir.status();
  std::fprintf(stderr, "published %s\n", dir->string().c_str());
  last_published_ = version;
  p_.versions.push_back(version);
  return absl::OkStatus();
}

// How the model of stage `s` was trained: the training and validation seeds, curriculum up
// to it, revision, command, hyperparameters, parent version.
void Trainer::SetProvenance(int s, uavcr::v1::ModelInfo* info) const {
  auto* tr = info->mutable_training();
  tr->set_seed(o_.seed);
  tr->set_validation_seed(o_.validation_seed);
  int episodes = 0;
  for (int k = 0; k <= s; ++k) {
    auto* cs = tr->add_curriculum();
    cs->set_agents(o_.curriculum[k].agents);
    cs->set_episodes(FlownInStage(k));  // fewer than planned after an early stop
    cs->set_non_cooperative(o_.curriculum[k].non_cooperative);
    cs->set_agents_max(o_.curriculum[k].agents_max);
    cs->set_non_cooperative_share(o_.curriculum[k].non_cooperative_share);
    cs->set_city_share(o_.curriculum[k].city_share);
    if (o_.curriculum[k].city_share > 0.0) {
      cs->set_patch_density_per_km2(o_.curriculum[k].density_per_km2);
    }
    episodes += FlownInStage(k);
  }
  tr->set_episodes(episodes);
  tr->set_git_revision(cli::BuildRevision());
  tr->set_trained_at(NowRfc3339());
  tr->set_command(o_.command_line);
  tr->set_wall_time_s(Wall());
  for (const std::string& h : o_.hyperparameters) tr->add_hyperparameters(h);
  tr->set_parent_version(static_cast<int32_t>(s > 0 ? last_published_ : 0));
}

}  // namespace

absl::Status RunTraining(const TrainOptions& options, RankGroup* ranks) {
  if (options.curriculum.empty()) return absl::InvalidArgumentError("empty curriculum");
  if (options.learner.n_step < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("n-step returns need n >= 1, not ", options.learner.n_step));
  }
  // The network has one output per action: a mismatch would read scores past its end.
  if (options.learner.config.num_actions != options.env.actions.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat("the network has ", options.learner.config.num_actions,
                     " outputs but the action set has ", options.env.actions.size(), " actions"));
  }
  Trainer trainer(options, ranks);
  return trainer.Run();
}

}  // namespace uavcr::trainer
