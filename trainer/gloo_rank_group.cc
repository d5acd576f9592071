// RankGroup on Gloo, the ranks meeting through a LibTorch c10d TCPStore (rank 0 its server).
// Two ways to run a collective (RankCollectives): Gloo's algorithms called on this thread over
// pairs in synchronous mode, or c10d's ProcessGroupGloo. c10d and Gloo report every failure as
// an exception; they stop here and become statuses that say which rank waited for what.
#include <gloo/allgather_ring.h>
#include <gloo/allreduce_halving_doubling.h>
#include <gloo/rendezvous/context.h>
#include <gloo/rendezvous/prefix_store.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <exception>
#include <map>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#include <utility>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "trainer/rank_group.h"

namespace uavcr::trainer {
namespace {

std::chrono::milliseconds Millis(absl::Duration d) {
  return std::chrono::milliseconds(absl::ToInt64Milliseconds(d));
}

bool IsLoopback(const std::string& host) {
  return host == "localhost" || host.rfind("127.", 0) == 0 || host == "::1";
}

// The first line of a c10d message: the rest is a C++ backtrace.
std::string FirstLine(const char* what) {
  std::string s(what);
  const size_t nl = s.find('\n');
  return nl == std::string::npos ? s : s.substr(0, nl);
}

// Waits for `work`, yielding the core instead of sleeping: the ranks step in lockstep, and on
// a busy machine a sleeping waiter pays a scheduler wake-up per collective, most of its time.
// Gloo ends the work itself (with an error) after the group's timeout; wait() rethrows it.
void Await(const c10::intrusive_ptr<c10d::Work>& work) {
  while (!work->isCompleted()) std::this_thread::yield();
  work->wait();
}

// What both ways of running the collectives share: who this rank is, and its first failure.
class GlooRanks : public RankGroup {
 public:
  explicit GlooRanks(RankOptions options) : options_(std::move(options)) {}
  int rank() const override { return options_.rank; }
  int size() const override { return options_.ranks; }
  absl::Status status() const override { return status_; }

 protected:
  absl::Status Fail(const char* what, const std::exception& e) {
    status_ = absl::UnavailableError(
        absl::StrCat("rank ", options_.rank, " of ", options_.ranks, ": ", what,
                     " failed (a rank stopped, or waited longer than --rank-timeout ",
                     absl::FormatDuration(options_.timeout), "): ", FirstLine(e.what())));
    return status_;
  }

  absl::Status TooLong(size_t n) const {
    return absl::InvalidArgumentError(
        absl::StrCat("gathering ", n, " values: at most ", kMaxGatherLength, " a rank"));
  }

  const RankOptions options_;
  absl::Status status_;
};

// The collectives as c10d ProcessGroupGloo work items.
class ProcessGroupRanks final : public GlooRanks {
 public:
  ProcessGroupRanks(RankOptions options, c10::intrusive_ptr<c10d::ProcessGroupGloo> group)
      : GlooRanks(std::move(options)), group_(std::move(group)) {}

  absl::Status Average(float* data, size_t count) override {
    if (!status_.ok()) return status_;
    torch::Tensor t = torch::from_blob(data, {static_cast<int64_t>(count)}, torch::kFloat32);
    if (absl::Status s = Allreduce(t, "averaging gradients"); !s.ok()) return s;
    // Every rank divides the same sum by the same N: the same bits everywhere.
    t.div_(static_cast<float>(options_.ranks));
    return absl::OkStatus();
  }

  absl::StatusOr<std::vector<std::vector<double>>> AllGather(
      const std::vector<double>& mine) override {
    if (!status_.ok()) return status_;
    if (mine.size() > kMaxGatherLength) return TooLong(mine.size());
    const int64_t n = static_cast<int64_t>(mine.size());
    std::vector<torch::Tensor> input{
        torch::from_blob(const_cast<double*>(mine.data()), {n}, torch::kFloat64).clone()};
    std::vector<std::vector<torch::Tensor>> output(1);
    for (int r = 0; r < options_.ranks; ++r)
      output[0].push_back(torch::empty({n}, torch::kFloat64));
    try {
      Await(group_->allgather(output, input));
    } catch (const std::exception& e) {
      return Fail("gathering episodes", e);
    }
    std::vector<std::vector<double>> all(options_.ranks);
    for (int r = 0; r < options_.ranks; ++r) {
      const double* p = output[0][r].data_ptr<double>();
      all[r].assign(p, p + n);
    }
    return all;
  }

 private:
  absl::Status Allreduce(torch::Tensor& t, const char* what) {
    std::vector<torch::Tensor> tensors{t};
    try {
      Await(group_->allreduce(tensors));
    } catch (const std::exception& e) {
      return Fail(what, e);
    }
    return absl::OkStatus();
  }

  c10::intrusive_ptr<c10d::ProcessGroupGloo> group_;
};

// The collectives as Gloo algorithms run by the calling thread on pairs in synchronous mode
// (blocking reads and writes, each within the group's timeout). Through ProcessGroupGloo a
// collective hands over to its worker thread, which waits on Gloo's device thread: two
// thread wake-ups per collective, at one collective per gradient step of a few milliseconds
// (the README measures both ways).
class SyncGlooRanks final : public GlooRanks {
 public:
  // `store` stays up as long as the group: on rank 0 it is the store's server, and Gloo's
  // full-mesh connect reads each peer's address from it just before connecting, so a rank 0
  // that dropped it once its own pairs were up could leave the others unable to meet.
  SyncGlooRanks(RankOptions options, c10::intrusive_ptr<c10d::Store> store,
                std::shared_ptr<gloo::rendezvous::Context> context)
      : GlooRanks(std::move(options)), store_(std::move(store)), context_(std::move(context)) {}

  absl::Status Average(float* data, size_t count) override {
    if (!status_.ok()) return status_;
    try {
      // In pieces small enough for the sockets' buffers: both ranks of a pair send before
      // either receives, and a blocking write larger than what the kernel buffers would wait
      // for a read that never comes. A step sends at most half a piece, 64 KiB, within the
      // socket buffers' defaults (Gloo asks for a send buffer of the message's size, which the
      // kernel caps at net.core.wmem_max, 208 KiB by default).
      for (size_t at = 0; at < count; at += kPieceFloats) {
        const size_t n = std::min(kPieceFloats, count - at);
        Reduction& r = AverageOf(n);
        std::copy(data + at, data + at + n, r.buffer.data());
        r.algorithm->run();
        // Halving-doubling reduces each element on one rank and sends the result to the
        // others, and every rank divides the same sum by the same N: the same bits everywhere.
        const float ranks = static_cast<float>(options_.ranks);
        for (size_t i = 0; i < n; ++i) data[at + i] = r.buffer[i] / ranks;
      }
    } catch (const std::exception& e) {
      return Fail("averaging gradients", e);
    }
    return absl::OkStatus();
  }

  absl::StatusOr<std::vector<std::vector<double>>> AllGather(
      const std::vector<double>& mine) override {
    if (!status_.ok()) return status_;
    const size_t n = mine.size();
    if (n > kMaxGatherLength) return TooLong(n);
    std::vector<std::vector<double>> all(options_.ranks);
    if (n == 0) return all;
    try {
      Gather& g = GatherOf(n);
      std::copy(mine.begin(), mine.end(), g.in.begin());
      g.algorithm->run();
      for (int r = 0; r < options_.ranks; ++r) {
        all[r].assign(g.out.begin() + r * n, g.out.begin() + (r + 1) * n);
      }
    } catch (const std::exception& e) {
      return Fail("gathering episodes", e);
    }
    return all;
  }

 private:
  static constexpr size_t kPieceFloats = size_t{1} << 15;  // 128 KiB

  // An algorithm holds its buffers and the pairs' slots, so it is made once per length. Every
  // rank makes them in the same order, as the calls are collective, so their slots match.
  struct Reduction {
    std::vector<float> buffer;
    std::unique_ptr<gloo::Algorithm> algorithm;
  };
  struct Gather {
    std::vector<double> in, out;
    std::unique_ptr<gloo::Algorithm> algorithm;
  };

  Reduction& AverageOf(size_t n) {
    Reduction& r = averages_[n];
    if (r.algorithm == nullptr) {
      r.buffer.resize(n);
      r.algorithm = std::make_unique<gloo::AllreduceHalvingDoubling<float>>(
          context_, std::vector<float*>{r.buffer.data()}, static_cast<int>(n));
    }
    return r;
  }

  Gather& GatherOf(size_t n) {
    Gather& g = gathers_[n];
    if (g.algorithm == nullptr) {
      g.in.resize(n);
      g.out.resize(n * options_.ranks);
      g.algorithm = std::make_unique<gloo::AllgatherRing<double>>(
          context_, std::vector<const double*>{g.in.data()}, g.out.data(), static_cast<int>(n));
    }
    return g;
  }

  c10::intrusive_ptr<c10d::Store> store_;
  std::shared_ptr<gloo::rendezvous::Context> context_;
  std::map<size_t, Reduction> averages_;
  std::map<size_t, Gather> gathers_;
};

}  // namespace

absl::Status ParseRankCollectives(const std::string& text, RankCollectives* out) {
  if (text == "gloo") {
    *out = RankCollectives::kGloo;
  } else if (text == "process-group") {
    *out = RankCollectives::kProcessGroup;
  } else {
    return absl::InvalidArgumentError(
        absl::StrCat("\"", text, "\" is not one of gloo, process-group"));
  }
  return absl::OkStatus();
}

std::string RankCollectivesName(RankCollectives c) {
  return c == RankCollectives::kGloo ? "gloo" : "process-group";
}

absl::Status ParseStoreAddress(const std::string& text, std::string* host, int* port) {
  const size_t colon = text.rfind(':');
  int p = -1;
  if (colon == std::string::npos || colon == 0 || !absl::SimpleAtoi(text.substr(colon + 1), &p) ||
      p < 0 || p > 65535) {
    return absl::InvalidArgumentError(
        absl::StrCat("\"", text, "\" is not HOST:PORT with a port in [0, 65535]"));
  }
  *host = text.substr(0, colon);
  *port = p;
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<RankGroup>> JoinRanks(
    const RankOptions& options, const std::function<absl::Status(int port)>& store_ready) {
  if (options.ranks < 2 || options.rank < 0 || options.rank >= options.ranks) {
    return absl::InvalidArgumentError(
        absl::StrCat("rank ", options.rank, " of ", options.ranks, " is not a rank of a group"));
  }
  std::string where = absl::StrCat(options.store_host, ":", options.store_port);
  const std::string who = absl::StrCat("rank ", options.rank, " of ", options.ranks);
  c10::intrusive_ptr<c10d::TCPStore> store;
  try {
    c10d::TCPStoreOptions so;
    so.port = static_cast<uint16_t>(options.store_port);
    so.isServer = options.rank == 0;
    so.numWorkers = static_cast<size_t>(options.ranks);
    // Rank 0 must return at once: a local launcher starts the other ranks only afterwards.
    so.waitWorkers = false;
    so.timeout = Millis(options.timeout);
    store = c10::make_intrusive<c10d::TCPStore>(options.store_host, so);
  } catch (const std::exception& e) {
    return absl::UnavailableError(
        absl::StrCat(who, ": no store at ", where, " within --rank-timeout ",
                     absl::FormatDuration(options.timeout),
                     " (is rank 0 running, and the address right?): ", FirstLine(e.what())));
  }
  where = absl::StrCat(options.store_host, ":", store->getPort());
  if (options.rank == 0 && store_ready) {
    if (absl::Status s = store_ready(store->getPort()); !s.ok()) return s;
  }
  const std::string joined =
      absl::StrCat(who, ": the other ranks did not all join through the store at ", where,
                   " within --rank-timeout ", absl::FormatDuration(options.timeout), " (start all ",
                   options.ranks, " ranks with the same --ranks, --store and --collectives): ");
  try {
    // On loopback the ranks meet on 127.0.0.1; across machines on the address this host's
    // name resolves to.
    std::shared_ptr<gloo::transport::Device> device =
        IsLoopback(options.store_host)
            ? c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1")
            : c10d::ProcessGroupGloo::createDefaultDevice();
    if (options.collectives == RankCollectives::kProcessGroup) {
      auto go = c10d::ProcessGroupGloo::Options::create(Millis(options.timeout));
      go->devices.push_back(std::move(device));
      go->threads = 1;
      auto group =
          c10::make_intrusive<c10d::ProcessGroupGloo>(store, options.rank, options.ranks, go);
      return std::make_unique<ProcessGroupRanks>(options, std::move(group));
    }
    c10d::ProcessGroupGloo::GlooStore gloo_store(store);
    gloo::rendezvous::PrefixStore prefixed("uavcr_sync", gloo_store);
    auto context = std::make_shared<gloo::rendezvous::Context>(options.rank, options.ranks);
    context->setTimeout(Millis(options.timeout));
    context->connectFullMesh(prefixed, device);
    for (int r = 0; r < options.ranks; ++r) {
      if (r != options.rank) context->getPair(r)->setSync(/*enable=*/true, /*busyPoll=*/false);
    }
    return std::make_unique<SyncGlooRanks>(options, std::move(store), std::move(context));
  } catch (const std::exception& e) {
    return absl::DeadlineExceededError(absl::StrCat(joined, FirstLine(e.what())));
  }
}

}  // namespace uavcr::trainer
