#include "trainer/train_command.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/action_set.h"
#include "trainer/curriculum.h"
#include "trainer/dqn_learner.h"
#include "trainer/presets.h"
#include "trainer/rank_launcher.h"

namespace uavcr::trainer {
namespace {

using O = TrainCommandOptions;

constexpr char kAbout[] =
    "uavcr-train train: DQN training of the DGN over a curriculum. Each stage starts from the\n"
    "previous stage's weights and is published as the next version under --model-root. The\n"
    "flags marked (provenance) are the hyper-parameters every model records, as name=value.\n";

// Accessors of the nested fields of TrainOptions, for the table.
template <typename M>
auto Train(M TrainOptions::*m) {
  return [m](O& o) -> M& { return o.train.*m; };
}
template <typename M>
auto Learner(M LearnerOptions::*m) {
  return [m](O& o) -> M& { return o.train.learner.*m; };
}
template <typename M>
auto Net(M DgnConfig::*m) {
  return [m](O& o) -> M& { return o.train.learner.config.*m; };
}
template <typename M>
auto Env(M EnvOptions::*m) {
  return [m](O& o) -> M& { return o.train.env.*m; };
}
template <typename M>
auto Separation(M SeparationParams::*m) {
  return [m](O& o) -> M& { return o.train.env.separation.*m; };
}
template <typename M>
auto Reward(M RewardWeights::*m) {
  return [m](O& o) -> M& { return o.train.env.reward_weights.*m; };
}

// --ranks, --rank and --store together: a launcher (--ranks alone) or one rank of a group.
absl::Status FinishRanks(const cli::ParseContext& context, O& o) {
  const bool rank = context.given.count("rank") > 0;
  const bool store = context.given.count("store") > 0;
  if (rank && !store) {
    return absl::InvalidArgumentError(
        "--rank needs --store HOST:PORT (where rank 0 of the group hosts the store)");
  }
  if (store && !rank) return absl::InvalidArgumentError("--store needs --rank R (this rank)");
  if (rank && o.ranks.ranks < 2) {
    return absl::InvalidArgumentError("--rank and --store need --ranks N with N >= 2");
  }
  if (o.ranks.rank < 0 || o.ranks.rank >= o.ranks.ranks) {
    return absl::InvalidArgumentError(absl::StrCat("--rank ", o.ranks.rank, " is not in [0, ",
                                                   o.ranks.ranks, ") (--ranks ", o.ranks.ranks,
                                                   ")"));
  }
  if (rank && o.ranks.rank > 0 && o.ranks.store_port == 0) {
    return absl::InvalidArgumentError(
        "--store port 0 (any free port) is for rank 0 alone; the other ranks need its port");
  }
  if (o.ranks.timeout <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError("--rank-timeout must be positive");
  }
  o.joins = rank;
  o.argv = context.argv;
  return absl::OkStatus();
}

const cli::FlagTable<O>& Table();

// --preset: the command parsed again with the preset's flags first, so that the user's own
// flags (later on the line) win and the provenance records the values used. A preset is a
// set of defaults: its flags that the user set by their variable are left out, so that the
// order is flag > variable > preset > default.
absl::Status ApplyPreset(const cli::ParseContext& context, O& o) {
  auto flags = PresetFlags(o.preset);
  if (!flags.ok())
    return absl::InvalidArgumentError(absl::StrCat("--preset: ", flags.status().message()));
  const std::string preset = o.preset;
  std::vector<std::string> args{context.argv.empty() ? "train" : context.argv[0]};
  for (const std::string& flag : *flags) {  // "--name=value"
    const std::string name = flag.substr(2, flag.find('=') - 2);
    if (context.given.count(name) == 0) args.push_back(flag);
  }
  args.insert(args.end(), context.argv.begin() + (context.argv.empty() ? 0 : 1),
              context.argv.end());
  args.push_back("--preset=");  // the last one wins: no second expansion
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  auto parsed = Table().Parse(static_cast<int>(argv.size()), argv.data(), 1, context.env);
  if (!parsed.ok()) return parsed.status();
  o = std::move(parsed->options);
  o.preset = preset;
  // Launched ranks expand the preset themselves, so that every rank records the same flags.
  o.argv = context.argv;
  for (std::string& h : o.train.hyperparameters) {
    if (h == "preset=") h = absl::StrCat("preset=", preset);
  }
  return absl::OkStatus();
}

// Checks across flags, the fields derived from others, and the provenance.
absl::Status Finish(const cli::ParseContext& context, O& o) {
  if (!o.preset.empty()) return ApplyPreset(context, o);
  if (o.train.env.reward_scale <= 0)
    return absl::InvalidArgumentError("--reward-scale must be > 0");
  if (o.train.env.separation.lookahead_s <= 0) {
    return absl::InvalidArgumentError("--lookahead must be positive");
  }
  if (o.train.teacher.empty()) {
    std::vector<std::string> orphans =
        context.GivenAmong({"teacher-share", "margin-weight", "margin-gap", "student-flies"});
    // A margin weight of 0 is the default's "off", which needs no teacher.
    if (o.train.learner.margin_weight == 0) std::erase(orphans, "margin-weight");
    if (!o.train.student_flies) std::erase(orphans, "student-flies");
    if (!orphans.empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat("--", orphans[0], " tunes the teacher's episodes: give --teacher shield"));
    }
  }
  if (absl::Status s = FinishRanks(context, o); !s.ok()) return s;
  if (o.train.select.patience > 0 && o.train.select.every == 0) {
    return absl::InvalidArgumentError("--patience needs --select-every N (the checks it counts)");
  }
  o.train.learner.config.obs_dim = FeatureDim(o.train.env.features);
  o.train.learner.config.num_actions = o.train.env.actions.size();
  o.train.learner.seed = o.train.seed;
  o.train.hyperparameters = context.provenance;
  return absl::OkStatus();
}

O Defaults() {
  O o;
  o.train.curriculum = *ParseCurriculum(kPaperCurriculum);
  return o;
}

// Declared in the order the hyper-parameters have always been recorded in model.json.
cli::FlagTable<O> MakeTable() {
  cli::FlagTable<O> t("uavcr-train train", kAbout, "", Defaults());
  t.Custom(
       "curriculum", "STAGES",
       "stages AGENTS:EPISODES[:FIELD]... joined by commas, or a file of such lines; AGENTS N "
       "or LO-HI (drawn per episode); FIELD K or nc=K (non-cooperative UAVs), nc-share=P "
       "(drawn per episode), city=P (share of city patches), density=D (their UAVs/km^2); "
       "e.g. 3:10000,2-10:5000:nc-share=0.3:city=0.5",
       [](absl::string_view v, O& o) -> absl::Status {
         auto stages = CurriculumFromArg(std::string(v));
         if (!stages.ok()) return stages.status();
         o.train.curriculum = *std::move(stages);
         return absl::OkStatus();
       },
       [](const O& o) { return CurriculumToString(o.train.curriculum); })
      .Int("seed", "S",
           "seed of the training scenarios (training seed domain), initial weights, "
           "exploration and replay sampling",
           Train(&TrainOptions::seed))
      .String("out", "DIR", "directory for episodes.csv, plots, checkpoints",
              Train(&TrainOptions::out_dir))
      .String("model-root", "DIR", "publish each stage's model under DIR/<name>/<version>",
              Train(&TrainOptions::model_root))
      .DefaultMeans("(do not publish)")
      .String("name", "NAME", "model name", Train(&TrainOptions::name))
      .Int("first-version", "V", "version of the first stage", Train(&TrainOptions::first_version))
      .DefaultMeans("(next free)")
      .Double("gamma", "G", "discount", Learner(&LearnerOptions::gamma))
      .Provenance()
      .Double("lr", "LR", "Adam learning rate", Learner(&LearnerOptions::lr))
      .Provenance()
      .Int("batch", "N", "minibatch size", Train(&TrainOptions::batch), {.lo = 1})
      .Provenance()
      .Int("replay", "N", "replay capacity, transitions", Train(&TrainOptions::replay_capacity))
      .Provenance()
      .Int("learn-start", "N", "transitions before the first update",
           Train(&TrainOptions::learn_start))
      .Provenance()
      .Double("beta", "B", "soft target update rate", Learner(&LearnerOptions::beta))
      .Provenance()
      .Double("eps-start", "E", "epsilon at the start of the first stage",
              Train(&TrainOptions::eps_start))
      .Provenance()
      .Double("eps-end", "E", "epsilon floor", Train(&TrainOptions::eps_end))
      .Provenance()
      .Int("eps-decay-episodes", "N", "episodes of the linear decay, per stage",
           Train(&TrainOptions::eps_decay_episodes))
      .Provenance()
      .Double("eps-start-finetune", "E", "epsilon at the start of later stages",
              Train(&TrainOptions::eps_start_finetune))
      .Provenance()
      .Int("train-every", "N", "decisions with an advised UAV between update rounds",
           Train(&TrainOptions::train_every), {.lo = 1})
      .Provenance()
      .Int("updates-per-step", "N", "gradient steps per update round",
           Train(&TrainOptions::updates_per_step), {.lo = 1})
      .Provenance()
      .Switch("double-dqn", "online net picks the next action, target net values it",
              Learner(&LearnerOptions::double_dqn))
      .Provenance()
      .Switch("bootstrap-unadvised",
              "bootstrap from O' also for agents no longer in conflict (the paper)",
              Learner(&LearnerOptions::bootstrap_unadvised))
      .Provenance()
      .Switch("huber", "Huber instead of squared TD error", Learner(&LearnerOptions::huber))
      .Provenance()
      .Double("grad-clip", "NORM", "global gradient norm clip (0: off)",
              Learner(&LearnerOptions::grad_clip))
      .Provenance()
      .Double("reward-scale", "F", "factor on every reward seen by the loss (> 0)",
              Env(&EnvOptions::reward_scale))
      .Provenance()
      .Double("w-conflicts", "W", "reward weight w1 (degree)", Reward(&RewardWeights::conflicts))
      .Provenance()
      .Double("w-deviation", "W", "reward weight w2 (deviation)", Reward(&RewardWeights::deviation))
      .Provenance()
      .Double("w-severity", "W", "reward weight w3 (severity)", Reward(&RewardWeights::severity))
      .Provenance()
      .Double("lookahead", "SECONDS", "look-ahead of the conflict graph, seconds (> 0)",
              Separation(&SeparationParams::lookahead_s))
      .Provenance()
      .Int("non-cooperative", "K",
           "mix in K non-cooperative UAVs (stages with no non-cooperative UAVs of their own)",
           Train(&TrainOptions::non_cooperative))
      .Provenance()
      .Double("non-cooperative-share", "P", "share of episodes with the K non-cooperative UAVs",
              Train(&TrainOptions::non_cooperative_share))
      .Provenance()
      .Int("threads", "N", "LibTorch intra-op threads (torch backend)", &O::threads)
      .Provenance()
      .String("backend", "eigen|torch", "learner: eigen (hand-written backward) | torch (autograd)",
              Train(&TrainOptions::backend))
      .Provenance()
      .Int("hidden", "N", "encoder output / relation layer width", Net(&DgnConfig::hidden_dim))
      .Provenance()
      .Int("encoder-hidden", "N", "encoder hidden layer width (0: one layer)",
           Net(&DgnConfig::encoder_hidden_dim))
      .Provenance()
      .Int("heads", "N", "attention heads per relation layer", Net(&DgnConfig::heads))
      .Provenance()
      .Int("head-dim", "N", "width of each head", Net(&DgnConfig::head_dim))
      .Provenance()
      .Int("relation-layers", "N", "relation (graph convolution) layers",
           Net(&DgnConfig::relation_layers))
      .Provenance()
      .Enum("features", "observation feature set", Env(&EnvOptions::features),
            {FeatureSet::kRelative, FeatureSet::kPaper}, FeatureSetName)
      .Provenance()
      .Double("radius", "METRES", "self-separation radius, metres",
              Separation(&SeparationParams::radius_m))
      .Double("half-height", "METRES", "vertical half-height of the separation puck, metres",
              Separation(&SeparationParams::half_height_m))
      .Int("checkpoint-every", "N", "episodes between checkpoints (0: stage ends only)",
           Train(&TrainOptions::checkpoint_every))
      .String("resume", "DIR", "continue the run whose --out directory is DIR",
              Train(&TrainOptions::resume))
      .Int("max-episodes", "N", "stop (with a checkpoint) after N episodes of this run (0: no)",
           Train(&TrainOptions::max_episodes))
      .Int("stage-eval-episodes", "N",
           "greedy validation episodes of the stage's mix at the end of each stage",
           Train(&TrainOptions::stage_eval_episodes))
      .Int("validation-seed", "S",
           "seed of the stage-end validation scenarios (validation seed domain: never a "
           "training or an evaluation seed)",
           Train(&TrainOptions::validation_seed))
      .Switch("progress", "live progress line on stderr (--progress=false: none)",
              Train(&TrainOptions::progress))
      .Int("ranks", "N",
           "data-parallel ranks (processes), gradients averaged at every update; alone: all "
           "on this machine",
           [](O& o) -> int& { return o.ranks.ranks; }, {.lo = 1})
      .Provenance()
      .Int("rank", "R", "this process's rank of a group spread over machines (with --store)",
           [](O& o) -> int& { return o.ranks.rank; })
      .Custom(
          "store", "HOST:PORT",
          "the group's store: rank 0 listens on PORT (0: any, printed), the others connect",
          [](absl::string_view v, O& o) -> absl::Status {
            return ParseStoreAddress(std::string(v), &o.ranks.store_host, &o.ranks.store_port);
          },
          [](const O&) { return std::string(); })
      .DefaultMeans("(--ranks N alone: 127.0.0.1, a free port)")
      .Duration("rank-timeout", "how long a rank waits for the others: to join, at each step",
                [](O& o) -> absl::Duration& { return o.ranks.timeout; })
      .Custom(
          "collectives", "NAME",
          "how the ranks average gradients and gather episodes: gloo "
          "(Gloo's algorithms on the calling thread) or process-group (c10d's "
          "ProcessGroupGloo, a thread hand-over per collective)",
          [](absl::string_view v, O& o) -> absl::Status {
            return ParseRankCollectives(std::string(v), &o.ranks.collectives);
          },
          [](const O& o) { return RankCollectivesName(o.ranks.collectives); })
      .String("preset", "NAME",
              "a recipe, as defaults of its flags (paper: the paper as it was); a flag given "
              "on the command line or by its variable wins over the preset, the preset over "
              "the default",
              &O::preset)
      .DefaultMeans("(none)")
      .Provenance()
      .Custom(
          "action-set", "NAME",
          "the actions the model learns (core/action_set.h): paper (LEFT/NONE/RIGHT 15 deg), "
          "turns15_45, paper_speed, paper_climb, turns15_45_speed",
          [](absl::string_view v, O& o) -> absl::Status {
            const ActionSet* set = ActionSet::Builtin(std::string_view(v.data(), v.size()));
            if (set == nullptr) {
              return absl::InvalidArgumentError(
                  absl::StrCat("--action-set=", v, " is not one of ",
                               absl::StrJoin(ActionSet::BuiltinNames(), ", ")));
            }
            o.train.env.actions = *set;
            return absl::OkStatus();
          },
          [](const O& o) { return std::string(o.train.env.actions.BuiltinName()); })
      .Provenance()
      .Int("select-every", "N",
           "every N episodes of a stage, a greedy check on the validation domain; the stage "
           "publishes its best check's weights and the next stage starts from them (0: the "
           "stage's last weights)",
           [](O& o) -> int& { return o.train.select.every; }, {.lo = 0})
      .Provenance()
      .Int("select-episodes", "N", "validation episodes of each --select-every check",
           [](O& o) -> int& { return o.train.select.episodes; }, {.lo = 1})
      .Provenance()
      .Int("patience", "K",
           "end a stage after K --select-every checks in a row without a better one (0: never)",
           [](O& o) -> int& { return o.train.select.patience; }, {.lo = 0})
      .Provenance()
      .Custom(
          "teacher", "NAME",
          "none | shield: the verifying shield checks every epsilon-greedy action and flies its "
          "own where it predicts a loss of separation (episodes and replay see its choice; "
          "with --student-flies it only labels them)",
          [](absl::string_view v, O& o) -> absl::Status {
            if (v != "none" && v != "shield") {
              return absl::InvalidArgumentError(
                  absl::StrCat("\"", v, "\" is not one of none, shield"));
            }
            o.train.teacher = v == "none" ? "" : std::string(v);
            return absl::OkStatus();
          },
          [](const O& o) { return o.train.teacher.empty() ? "none" : o.train.teacher; })
      .Provenance()
      .Double("teacher-share", "P", "share of the episodes the teacher watches over (0 to 1)",
              Train(&TrainOptions::teacher_share), {.lo = 0.0, .hi = 1.0})
      .Provenance()
      .Double("margin-weight", "W",
              "weight of the large-margin loss that pulls the network toward the teacher's "
              "actions (0: off)",
              Learner(&LearnerOptions::margin_weight), {.lo = 0.0})
      .Provenance()
      .Double("margin-gap", "Q", "how far above every other action the taught one is pulled",
              Learner(&LearnerOptions::margin_gap), {.lo = 0.0})
      .Provenance()
      .Int("n-step", "N",
           "rewards of N decisions in each stored transition, bootstrapped with gamma^N "
           "(1: the one-step target)",
           Learner(&LearnerOptions::n_step), {.lo = 1, .hi = 20})
      .Provenance()
      .Switch("student-flies",
              "with --teacher: the network flies its own actions in the watched episodes too, "
              "and the teacher's choices only label them for the margin loss (DAgger)",
              Train(&TrainOptions::student_flies))
      .Provenance()
      .Retired("eval-seed",
               "the stage-end figures come from the validation domain now: --validation-seed S")
      .Finally(Finish);
  return t;
}

const cli::FlagTable<O>& Table() {
  static const auto* table = new cli::FlagTable<O>(MakeTable());
  return *table;
}

}  // namespace

const cli::FlagTable<TrainCommandOptions>& TrainFlags() { return Table(); }

// This process as rank 0 of --ranks N ranks on this machine, the others its children.
absl::Status RunLocalRanks(const TrainCommandOptions& options) {
  std::vector<std::string> argv = options.argv;
  argv.insert(argv.begin(), "uavcr-train");
  LocalRanks children(std::move(argv));
  RankOptions ro = options.ranks;
  ro.rank = 0;
  ro.store_host = "127.0.0.1";
  ro.store_port = 0;
  auto group = JoinRanks(ro, [&](int port) { return children.Start(ro.ranks, port); });
  if (!group.ok()) return group.status();
  absl::Status status = RunTraining(options.train, group->get());
  if (!status.ok()) {
    children.Stop();
    return status;
  }
  return children.Wait();
}

// Rank R of a group spread over machines.
absl::Status RunRank(const TrainCommandOptions& options, std::ostream& err) {
  auto group = JoinRanks(options.ranks, [&](int port) {
    err << "rank 0 of " << options.ranks.ranks << ": the store listens on port " << port
        << "; waiting for the other ranks\n";
    err.flush();
    return absl::OkStatus();
  });
  if (!group.ok()) return group.status();
  return RunTraining(options.train, group->get());
}

int RunTrainCommand(const TrainCommandOptions& options, std::ostream& /*out*/, std::ostream& err) {
  SetTorchThreads(options.threads);
  absl::Status status;
  if (options.ranks.ranks == 1) {
    status = RunTraining(options.train);
  } else if (options.joins) {
    status = RunRank(options, err);
  } else {
    status = RunLocalRanks(options);
  }
  if (!status.ok()) {
    err << "uavcr-train train: " << status.ToString() << "\n";
    return cli::kExitFailed;
  }
  return cli::kExitOk;
}

int TrainCommand(int argc, const char* const* argv, const std::string& command_line,
                 std::ostream& out, std::ostream& err) {
  return cli::Main(TrainFlags(), argc, argv, 1, out, err,
                   [&command_line](const O& parsed, std::ostream& out, std::ostream& err) {
                     O options = parsed;
                     options.train.command_line = command_line;
                     return RunTrainCommand(options, out, err);
                   });
}

}  // namespace uavcr::trainer
