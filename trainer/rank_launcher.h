// `uavcr-train train --ranks N` on one machine: this process is rank 0, and starts ranks
// 1..N-1 as copies of itself (the same command line plus `--rank R --store 127.0.0.1:PORT`,
// without their progress line). The children are this launcher's alone: it waits for each at
// the end, and stops them (SIGTERM, by pid) when rank 0 fails first.
#ifndef UAVCR_TRAINER_RANK_LAUNCHER_H_
#define UAVCR_TRAINER_RANK_LAUNCHER_H_

#include <sys/types.h>

#include <string>
#include <vector>

#include "absl/status/status.h"

namespace uavcr::trainer {

class LocalRanks {
 public:
  // `argv`: this process's whole command line, argv[0] included.
  explicit LocalRanks(std::vector<std::string> argv) : argv_(std::move(argv)) {}
  ~LocalRanks();  // Stop()s children not yet waited for
  LocalRanks(const LocalRanks&) = delete;
  LocalRanks& operator=(const LocalRanks&) = delete;

  // Starts ranks 1..ranks-1 against the store on 127.0.0.1:port.
  absl::Status Start(int ranks, int port);
  // Waits for every child; an error names the first rank that did not exit 0.
  absl::Status Wait();
  // SIGTERM to each running child, then waits for it.
  void Stop();

 private:
  std::vector<std::string> argv_;
  std::vector<pid_t> children_;  // index r - 1: rank r
};

}  // namespace uavcr::trainer

#endif  // UAVCR_TRAINER_RANK_LAUNCHER_H_
