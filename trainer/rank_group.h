// The ranks of a data-parallel training run (ARCHITECTURE.md, trainer/): N processes, on one
// machine or several, that each fly their own episodes and take every gradient step together.
// The ranks meet through a LibTorch c10d TCPStore that rank 0 hosts; the collectives run on
// Gloo, by default called synchronously on the calling thread (RankCollectives); this header
// has no LibTorch include (gloo_rank_group.cc has).
//
// Every call below is collective: each rank of the group makes the same calls, in the same
// order, with buffers of the same length. A failure (a peer gone, the timeout passed) is
// returned and also kept in status(), so that a caller that cannot return a status (a
// Learner::Update) leaves it for the next caller to find. Not thread-safe.
#ifndef UAVCR_TRAINER_RANK_GROUP_H_
#define UAVCR_TRAINER_RANK_GROUP_H_

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"

namespace uavcr::trainer {

// How a collective runs. Either gives every rank the same bits; the two agree with each other
// bit for bit on two ranks (a + b = b + a), and sum in other orders on three or more.
enum class RankCollectives {
  // Gloo's algorithms on pairs in synchronous mode: the calling thread writes to and blocks
  // reading from the sockets itself, no other thread takes part.
  kGloo,
  // c10d's ProcessGroupGloo: each collective is queued to its worker thread, which waits on
  // Gloo's device thread; each hop is a thread wake-up.
  kProcessGroup,
};

struct RankOptions {
  int ranks = 1;  // processes of the run; 1: no group at all
  int rank = 0;   // this process, in [0, ranks)
  // Where rank 0 hosts the store: rank 0 listens on store_port (0: a free port, reported to
  // JoinRanks' callback), the others connect to store_host:store_port.
  std::string store_host = "127.0.0.1";
  int store_port = 0;
  // How long a rank waits for its peers: to join, and at each collective.
  absl::Duration timeout = absl::Minutes(5);
  RankCollectives collectives = RankCollectives::kGloo;
};

// "HOST:PORT" -> host and port (port in [0, 65535]); errors name the text.
absl::Status ParseStoreAddress(const std::string& text, std::string* host, int* port);

// AllGather is for short rows (an episode's figures): beyond this it is refused
// (InvalidArgument), as one ring step would send it whole (see Average's pieces).
inline constexpr size_t kMaxGatherLength = 4096;

class RankGroup {
 public:
  virtual ~RankGroup() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // The first failure of any collective, else OK.
  virtual absl::Status status() const = 0;

  // data[0..count) := their mean over the ranks. The same bits on every rank.
  virtual absl::Status Average(float* data, size_t count) = 0;
  // Every rank's `mine` (all of one length, at most kMaxGatherLength), in rank order.
  virtual absl::StatusOr<std::vector<std::vector<double>>> AllGather(
      const std::vector<double>& mine) = 0;
};

// The update rounds each of `ranks` ranks takes after a round in which `due` were due between
// them: the whole part of (*carry + due) / ranks, the rest kept in *carry (in [0, ranks)) for
// the next call. Over a run each rank takes the due rounds' mean, as a single process would
// take them all; rounding the mean at every round instead took 13 % more (5,019 steps a rank
// against 4,450 in the README's run of 3,000 episodes on two ranks).
inline long long TakeDueRounds(long long due, int ranks, long long* carry) {
  const long long total = *carry + due;
  *carry = total % ranks;
  return total / ranks;
}

// "gloo" / "process-group" <-> RankCollectives; errors name the text.
absl::Status ParseRankCollectives(const std::string& text, RankCollectives* out);
std::string RankCollectivesName(RankCollectives c);

// Joins the group of `options` (ranks >= 2). Rank 0 first starts the store and calls
// `store_ready` with the port it listens on (a local launcher starts the other ranks there);
// then every rank waits up to options.timeout for all of them.
absl::StatusOr<std::unique_ptr<RankGroup>> JoinRanks(
    const RankOptions& options, const std::function<absl::Status(int port)>& store_ready = {});

}  // namespace uavcr::trainer

#endif  // UAVCR_TRAINER_RANK_GROUP_H_
