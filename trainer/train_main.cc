// uavcr-train: DGN training (`train`) and greedy evaluation against the baselines (`eval`).
// Run `uavcr-train train --help` or `uavcr-train eval --help` for the flags.
#include <cstdio>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "cli/flags.h"
#include "trainer/dqn_learner.h"
#include "trainer/eval_command.h"
#include "trainer/train.h"

namespace uavcr::trainer {
namespace {

void DefineTrainFlags(cli::Flags& f) {
  f.Define("curriculum", kPaperCurriculum,
           "stages agents:episodes[:non_cooperative],... or a file of such lines");
  f.Define("seed", "1", "seed of scenarios, initial weights, exploration and replay sampling");
  f.Define("out", "train_out", "directory for episodes.csv, plots, checkpoints");
  f.Define("model-root", "", "publish each stage's model under DIR/<name>/<version>");
  f.Define("name", "dgn", "model name");
  f.Define("first-version", "0", "version of the first stage (0: next free)");
  f.Define("features", "relative", "observation feature set: relative | paper");
  f.Define("lookahead", "8", "look-ahead of the conflict graph, seconds");
  f.Define("radius", "240", "self-separation radius, metres");
  f.Define("half-height", "30", "vertical half-height of the separation puck, metres");
  f.Define("hidden", "128", "encoder output / relation layer width");
  f.Define("encoder-hidden", "128", "encoder hidden layer width (0: one layer)");
  f.Define("heads", "8", "attention heads per relation layer");
  f.Define("head-dim", "16", "width of each head");
  f.Define("relation-layers", "2", "relation (graph convolution) layers");
  f.Define("gamma", "0.96", "discount");
  f.Define("lr", "1e-4", "Adam learning rate");
  f.Define("batch", "64", "minibatch size");
  f.Define("replay", "100000", "replay capacity, transitions");
  f.Define("learn-start", "1000", "transitions before the first update");
  f.Define("beta", "0.01", "soft target update rate");
  f.Define("eps-start", "1.0", "epsilon at the start of the first stage");
  f.Define("eps-end", "0.05", "epsilon floor");
  f.Define("eps-decay-episodes", "2000", "episodes of the linear decay, per stage");
  f.Define("eps-start-finetune", "0.3", "epsilon at the start of later stages");
  f.Define("train-every", "1", "decisions with an advised UAV between update rounds");
  f.Define("updates-per-step", "1", "gradient steps per update round");
  f.Define("double-dqn", "false", "online net picks the next action, target net values it");
  f.Define("bootstrap-unadvised", "false",
           "bootstrap from O' also for agents no longer in conflict (the paper)");
  f.Define("huber", "false", "Huber instead of squared TD error");
  f.Define("grad-clip", "10", "global gradient norm clip (0: off)");
  f.Define("reward-scale", "1", "factor on every reward seen by the loss");
  f.Define("w-conflicts", "1", "reward weight w1 (degree)");
  f.Define("w-deviation", "1", "reward weight w2 (deviation)");
  f.Define("w-severity", "1", "reward weight w3 (severity)");
  f.Define("non-cooperative", "0", "mix in K non-cooperative UAVs");
  f.Define("non-cooperative-share", "0.5", "share of episodes with the K non-cooperative UAVs");
  f.Define("threads", "1", "LibTorch intra-op threads (torch backend)");
  f.Define("backend", "eigen", "learner: eigen (hand-written backward) | torch (autograd)");
  f.Define("checkpoint-every", "0", "episodes between checkpoints (0: stage ends only)");
  f.Define("resume", "", "continue the run whose --out directory is DIR");
  f.Define("max-episodes", "0", "stop (with a checkpoint) after N episodes of this run (0: no)");
  f.Define("stage-eval-episodes", "200", "greedy held-out episodes at the end of each stage");
  f.Define("eval-seed", "1", "seed of the held-out evaluation scenarios");
  f.Define("progress", "true", "live progress line on stderr");
}

absl::Status ParseTrain(const cli::Flags& f, TrainOptions* o) {
  auto curriculum = CurriculumFromArg(f.Str("curriculum"));
  if (!curriculum.ok()) return curriculum.status();
  o->curriculum = *curriculum;
  long long i = 0;
  double d = 0;
  bool b = false;
#define UAVCR_INT(flag, field)                        \
  if (auto st = f.Int(flag, &i); !st.ok()) return st; \
  field = i
#define UAVCR_DBL(flag, field)                           \
  if (auto st = f.Double(flag, &d); !st.ok()) return st; \
  field = d
#define UAVCR_BOOL(flag, field)                        \
  if (auto st = f.Bool(flag, &b); !st.ok()) return st; \
  field = b
  UAVCR_INT("seed", o->seed);
  o->out_dir = f.Str("out");
  o->model_root = f.Str("model-root");
  o->name = f.Str("name");
  UAVCR_INT("first-version", o->first_version);
  auto fs = ParseFeatureSet(f.Str("features"));
  if (!fs) {
    return absl::InvalidArgumentError(
        absl::StrCat("--features=", f.Str("features"), " is not relative or paper"));
  }
  o->env.features = *fs;
  UAVCR_DBL("lookahead", o->env.separation.lookahead_s);
  UAVCR_DBL("radius", o->env.separation.radius_m);
  UAVCR_DBL("half-height", o->env.separation.half_height_m);
  DgnConfig& c = o->learner.config;
  UAVCR_INT("hidden", c.hidden_dim);
  UAVCR_INT("encoder-hidden", c.encoder_hidden_dim);
  UAVCR_INT("heads", c.heads);
  UAVCR_INT("head-dim", c.head_dim);
  UAVCR_INT("relation-layers", c.relation_layers);
  c.obs_dim = FeatureDim(o->env.features);
  UAVCR_DBL("gamma", o->learner.gamma);
  UAVCR_DBL("lr", o->learner.lr);
  UAVCR_INT("batch", o->batch);
  UAVCR_INT("replay", o->replay_capacity);
  UAVCR_INT("learn-start", o->learn_start);
  UAVCR_DBL("beta", o->learner.beta);
  UAVCR_DBL("eps-start", o->eps_start);
  UAVCR_DBL("eps-end", o->eps_end);
  UAVCR_INT("eps-decay-episodes", o->eps_decay_episodes);
  UAVCR_DBL("eps-start-finetune", o->eps_start_finetune);
  UAVCR_INT("train-every", o->train_every);
  UAVCR_INT("updates-per-step", o->updates_per_step);
  UAVCR_BOOL("double-dqn", o->learner.double_dqn);
  UAVCR_BOOL("bootstrap-unadvised", o->learner.bootstrap_unadvised);
  UAVCR_BOOL("huber", o->learner.huber);
  UAVCR_DBL("grad-clip", o->learner.grad_clip);
  UAVCR_DBL("reward-scale", o->env.reward_scale);
  UAVCR_DBL("w-conflicts", o->env.reward_weights.conflicts);
  UAVCR_DBL("w-deviation", o->env.reward_weights.deviation);
  UAVCR_DBL("w-severity", o->env.reward_weights.severity);
  UAVCR_INT("non-cooperative", o->non_cooperative);
  UAVCR_DBL("non-cooperative-share", o->non_cooperative_share);
  UAVCR_INT("checkpoint-every", o->checkpoint_every);
  o->resume = f.Str("resume");
  o->backend = f.Str("backend");
  UAVCR_INT("max-episodes", o->max_episodes);
  UAVCR_INT("stage-eval-episodes", o->stage_eval_episodes);
  UAVCR_INT("eval-seed", o->eval_seed);
  UAVCR_BOOL("progress", o->progress);
#undef UAVCR_INT
#undef UAVCR_DBL
#undef UAVCR_BOOL
  o->learner.seed = o->seed;
  if (o->batch <= 0 || o->train_every <= 0 || o->updates_per_step <= 0) {
    return absl::InvalidArgumentError("--batch, --train-every and --updates-per-step must be > 0");
  }
  if (o->env.reward_scale <= 0) return absl::InvalidArgumentError("--reward-scale must be > 0");
  if (o->env.separation.lookahead_s <= 0) {
    return absl::InvalidArgumentError("--lookahead must be positive");
  }
  for (const char* key : {"gamma",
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
                          "features"}) {
    o->hyperparameters.push_back(absl::StrCat(key, "=", f.Str(key)));
  }
  return absl::OkStatus();
}

// To stdout with exit 0 when asked for (--help), to stderr with exit 2 on a usage error.
int Usage(bool asked = false) {
  std::fputs(
      "usage: uavcr-train train [flags]    train the DGN over a curriculum\n"
      "       uavcr-train eval --model DIR [flags]   greedy evaluation vs baselines\n"
      "       uavcr-train <command> --help\n",
      asked ? stdout : stderr);
  return asked ? 0 : 2;
}

int Main(int argc, char** argv) {
  if (argc < 2) return Usage();
  const std::string cmd = argv[1];
  if (cmd == "--help" || cmd == "-h" || cmd == "help") return Usage(/*asked=*/true);
  cli::Flags flags;
  if (cmd == "train") {
    DefineTrainFlags(flags);
  } else if (cmd == "eval") {
    DefineEvalFlags(flags);
  } else {
    return Usage();
  }
  if (auto st = flags.Parse(argc, argv, 2); !st.ok()) {
    std::fprintf(stderr, "uavcr-train %s: %s\n", cmd.c_str(), std::string(st.message()).c_str());
    return 2;
  }
  if (flags.help()) {
    std::fprintf(stdout, "uavcr-train %s flags:\n%s", cmd.c_str(), flags.Help().c_str());
    return 0;
  }
  absl::Status status;
  if (cmd == "train") {
    TrainOptions options;
    status = ParseTrain(flags, &options);
    if (status.ok()) {
      long long threads = 1;
      status = flags.Int("threads", &threads);
      SetTorchThreads(static_cast<int>(threads));
      for (int i = 0; i < argc; ++i) {
        absl::StrAppend(&options.command_line, i ? " " : "", argv[i]);
      }
      if (status.ok()) status = RunTraining(options);
    }
  } else {
    status = RunEvalCommand(flags);
  }
  if (!status.ok()) {
    std::fprintf(stderr, "uavcr-train %s: %s\n", cmd.c_str(), status.ToString().c_str());
    return 1;
  }
  return 0;
}

}  // namespace
}  // namespace uavcr::trainer

int main(int argc, char** argv) { return uavcr::trainer::Main(argc, argv); }
