// RankGroup on LibTorch c10d: a TCPStore (rank 0 its server) for the rendezvous and a
// ProcessGroupGloo for the collectives. c10d reports every failure as an exception; they stop
// here and become statuses that say which rank waited for what.
#include <torch/torch.h>

#include <chrono>
#include <exception>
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

class GlooRankGroup final : public RankGroup {
 public:
  GlooRankGroup(RankOptions options, c10::intrusive_ptr<c10d::ProcessGroupGloo> group)
      : options_(std::move(options)), group_(std::move(group)) {}

  int rank() const override { return options_.rank; }
  int size() const override { return options_.ranks; }
  absl::Status status() const override { return status_; }

  absl::Status Average(float* data, size_t count) override {
    if (!status_.ok()) return status_;
    torch::Tensor t = torch::from_blob(data, {static_cast<int64_t>(count)}, torch::kFloat32);
    if (absl::Status s = Allreduce(t, "averaging gradients"); !s.ok()) return s;
    // Every rank divides the same sum by the same N: the same bits everywhere.
    t.div_(static_cast<float>(options_.ranks));
    return absl::OkStatus();
  }

  absl::Status Sum(double* data, size_t count) override {
    if (!status_.ok()) return status_;
    torch::Tensor t = torch::from_blob(data, {static_cast<int64_t>(count)}, torch::kFloat64);
    return Allreduce(t, "summing counts");
  }

  absl::StatusOr<std::vector<std::vector<double>>> AllGather(
      const std::vector<double>& mine) override {
    if (!status_.ok()) return status_;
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

  absl::Status Fail(const char* what, const std::exception& e) {
    status_ = absl::UnavailableError(
        absl::StrCat("rank ", options_.rank, " of ", options_.ranks, ": ", what,
                     " failed (a rank stopped, or ", "waited longer than --rank-timeout ",
                     absl::FormatDuration(options_.timeout), "): ", FirstLine(e.what())));
    return status_;
  }

  RankOptions options_;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group_;
  absl::Status status_;
};

}  // namespace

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
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group;
  try {
    auto go = c10d::ProcessGroupGloo::Options::create(Millis(options.timeout));
    // On loopback the ranks meet on 127.0.0.1; across machines on the address this host's
    // name resolves to.
    go->devices.push_back(IsLoopback(options.store_host)
                              ? c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1")
                              : c10d::ProcessGroupGloo::createDefaultDevice());
    go->threads = 1;
    group = c10::make_intrusive<c10d::ProcessGroupGloo>(store, options.rank, options.ranks, go);
  } catch (const std::exception& e) {
    return absl::DeadlineExceededError(absl::StrCat(
        who, ": the other ranks did not all join through the store at ", where,
        " within --rank-timeout ", absl::FormatDuration(options.timeout), " (start all ",
        options.ranks, " ranks with the same --ranks and --store): ", FirstLine(e.what())));
  }
  return std::make_unique<GlooRankGroup>(options, std::move(group));
}

}  // namespace uavcr::trainer
