// `uavcr-train train`: the flags of a training run (one table, cli/flag_table.h) over
// TrainOptions, then RunTraining. The hyper-parameters recorded in each model's provenance
// are the flags tagged Provenance() in that table, as "name=value": the value as given on
// the command line or in its variable, else the default as --help shows it.
#ifndef UAVCR_TRAINER_TRAIN_COMMAND_H_
#define UAVCR_TRAINER_TRAIN_COMMAND_H_

#include <ostream>
#include <string>
#include <vector>

#include "cli/flag_table.h"
#include "trainer/rank_group.h"
#include "trainer/train.h"

namespace uavcr::trainer {

struct TrainCommandOptions {
  TrainOptions train;  // hyperparameters filled from the table's provenance flags
  int threads = 1;     // LibTorch intra-op threads (torch backend)
  // --ranks N alone: this process launches the N ranks on this machine. With --rank and
  // --store (`joins`): it is rank R of a group whose rank 0 hosts the store.
  RankOptions ranks;
  bool joins = false;
  std::vector<std::string> argv;  // "train" and its flags, for the launched ranks
  std::string preset;             // --preset: its flags are in argv, before the user's
};

// Defaults: TrainOptions' own, with the paper's curriculum.
const cli::FlagTable<TrainCommandOptions>& TrainFlags();

// Trains; exit 0, or 1 with the error on `err`.
int RunTrainCommand(const TrainCommandOptions& options, std::ostream& out, std::ostream& err);

// argv[0] is "train"; `command_line` (the whole invocation) is recorded in the models.
int TrainCommand(int argc, const char* const* argv, const std::string& command_line,
                 std::ostream& out, std::ostream& err);

}  // namespace uavcr::trainer

#endif  // UAVCR_TRAINER_TRAIN_COMMAND_H_
