#include "simclient/load_generator.h"

#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/support/proto_buffer_reader.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <thread>

#include "absl/base/thread_annotations.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/mutex.h"
#include "uavcr/v1/advisory_service.pb.h"

namespace uavcr::sim {
namespace {

using Clock = std::chrono::steady_clock;
using grpc::ByteBuffer;

constexpr int kNumCodes = 17;  // grpc::StatusCode OK .. UNAUTHENTICATED

// grpc.health.v1.HealthCheckResponse.status (field 1, varint): 1 = SERVING.
bool HealthReplyServing(const ByteBuffer& reply) {
  std::vector<grpc::Slice> slices;
  if (!reply.Dump(&slices).ok()) return false;
  std::string bytes;
  for (const grpc::Slice& s : slices)
    bytes.append(reinterpret_cast<const char*>(s.begin()), s.size());
  size_t i = 0;
  int status = 0;
  while (i < bytes.size()) {
    const uint8_t tag = static_cast<uint8_t>(bytes[i++]);
    if (tag == 0x08 && i < bytes.size()) {
      status = static_cast<uint8_t>(bytes[i++]) & 0x7f;
    } else {
      return false;  // nothing else is in a HealthCheckResponse
    }
  }
  return status == 1;
}

class Runner;

// One unary call; deletes itself when done.
class UnaryCall final : public grpc::ClientUnaryReactor {
 public:
  UnaryCall(Runner* runner, int slot, int64_t start_ns, size_t index)
      : runner_(runner), slot_(slot), start_ns_(start_ns), index_(index) {}
  void Start();
  void OnDone(const grpc::Status& status) override;

 private:
  Runner* runner_;
  int slot_;
  int64_t start_ns_;
  size_t index_;
  grpc::ClientContext context_;
  ByteBuffer reply_;
};

// One StreamAdvisories call carrying one request at a time; deletes itself when done.
class StreamCall final : public grpc::ClientBidiReactor<ByteBuffer, ByteBuffer> {
 public:
  StreamCall(Runner* runner, int slot) : runner_(runner), slot_(slot) {}
  void Start();
  void OnWriteDone(bool ok) override;
  void OnReadDone(bool ok) override;
  void OnDone(const grpc::Status& status) override;

 private:
  void SendNext();

  Runner* runner_;
  int slot_;
  grpc::ClientContext context_;
  ByteBuffer reply_;
  int64_t start_ns_ = 0;
  size_t index_ = 0;
  bool pending_ = false;  // a request written whose reply has not come
  bool closing_ = false;
};

class Runner {
 public:
  Runner(const std::vector<std::shared_ptr<grpc::Channel>>& channels, const RequestPool& pool,
         const LoadOptions& options)
      : pool_(pool), options_(options) {
    for (const auto& ch : channels) stubs_.push_back(std::make_unique<grpc::GenericStub>(ch));
  }

  LoadReport Run();

  // --- called from gRPC callback threads ---
  int64_t NowNs() const {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - t0_).count();
  }
  bool running() const { return running_.load(std::memory_order_acquire); }
  bool closed_loop() const { return options_.rps <= 0.0; }
  size_t NextIndex() {
    return static_cast<size_t>(next_.fetch_add(1, std::memory_order_relaxed) %
                               pool_.requests.size());
  }
  grpc::GenericStub& stub(int slot) { return *stubs_[slot % stubs_.size()]; }
  const ByteBuffer* request(size_t index) const { return &pool_.requests[index]; }
  const char* path() const { return MethodPath(pool_.method); }
  void SetDeadline(grpc::ClientContext* context) const {
    context->set_deadline(deadline_ms_ > 0.0 ? std::chrono::system_clock::now() +
                                                   std::chrono::microseconds(
                                                       static_cast<int64_t>(deadline_ms_ * 1000.0))
                                             : run_deadline_);
  }
  void SetRunDeadline(grpc::ClientContext* context) const { context->set_deadline(run_deadline_); }
  void Record(int64_t start_ns, size_t index, grpc::StatusCode code, ByteBuffer* reply);
  void IssueUnary(int slot, int64_t start_ns);
  void CallStarted() { in_flight_.fetch_add(1, std::memory_order_relaxed); }
  void CallEnded() {
    if (in_flight_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
      // Waking the drain wait: every Unlock of a uavcr::Mutex does.
      MutexLock lock(&mu_);
    }
  }
  void CountStreamRestart() { stream_restarts_.fetch_add(1, std::memory_order_relaxed); }
  void CountSent() { sent_.fetch_add(1, std::memory_order_relaxed); }

 private:
  void Pace();
  void Progress(double t_s, const LatencyHistogram& all, const LatencyHistogram& last_all,
                double interval_s);

  const RequestPool& pool_;
  const LoadOptions options_;
  std::vector<std::unique_ptr<grpc::GenericStub>> stubs_;
  Clock::time_point t0_;
  std::chrono::system_clock::time_point run_deadline_;
  double deadline_ms_ = 0.0;
  int64_t warmup_end_ns_ = 0;
  int64_t end_ns_ = 0;

  std::atomic<bool> running_{false};
  std::atomic<uint64_t> next_{0};
  std::atomic<int64_t> in_flight_{0};
  std::atomic<int64_t> sent_{0};
  std::atomic<int64_t> done_ok_{0};
  std::atomic<int64_t> done_err_{0};
  std::atomic<int64_t> stream_restarts_{0};
  // Measured window.
  std::array<std::atomic<int64_t>, kNumCodes + 1> codes_{};  // last = NOT_SERVING replies
  std::atomic<int64_t> invalid_sent_{0};
  ConcurrentLatencyHistogram all_;  // everything, for progress
  ConcurrentLatencyHistogram measured_;
  ConcurrentLatencyHistogram measured_ok_;

  Mutex mu_;
  std::map<int64_t, int64_t> versions_ ABSL_GUARDED_BY(mu_);
  std::map<std::string, int64_t> policies_ ABSL_GUARDED_BY(mu_);
  int64_t fallback_ ABSL_GUARDED_BY(mu_) = 0;
};

void UnaryCall::Start() {
  runner_->SetDeadline(&context_);
  runner_->stub(slot_).PrepareUnaryCall(&context_, runner_->path(), grpc::StubOptions(),
                                        runner_->request(index_), &reply_, this);
  StartCall();
}

void UnaryCall::OnDone(const grpc::Status& status) {
  runner_->Record(start_ns_, index_, status.error_code(), &reply_);
  if (runner_->closed_loop() && runner_->running()) runner_->IssueUnary(slot_, -1);
  runner_->CallEnded();
  delete this;
}

void StreamCall::Start() {
  // The stream lives for the run; per-request deadlines do not apply to its messages.
  runner_->SetRunDeadline(&context_);
  runner_->stub(slot_).PrepareBidiStreamingCall(&context_, runner_->path(), grpc::StubOptions(),
                                                this);
  StartCall();
  SendNext();
}

void StreamCall::SendNext() {
  index_ = runner_->NextIndex();
  start_ns_ = runner_->NowNs();
  pending_ = true;
  runner_->CountSent();
  StartWrite(runner_->request(index_));
}

void StreamCall::OnWriteDone(bool ok) {
  if (ok) StartRead(&reply_);
  // !ok: the stream is broken; OnDone follows with its status.
}

void StreamCall::OnReadDone(bool ok) {
  if (!ok) return;  // the server ended the stream; OnDone follows
  pending_ = false;
  runner_->Record(start_ns_, index_, grpc::StatusCode::OK, &reply_);
  if (runner_->running()) {
    SendNext();
  } else if (!closing_) {
    closing_ = true;
    StartWritesDone();
  }
}

void StreamCall::OnDone(const grpc::Status& status) {
  if (pending_) {
    // The request in flight failed with the stream (an OK end without a reply is a
    // protocol error of the server: counted as INTERNAL).
    runner_->Record(start_ns_, index_,
                    status.ok() ? grpc::StatusCode::INTERNAL : status.error_code(), nullptr);
  }
  if (runner_->running()) {
    runner_->CountStreamRestart();
    auto* next = new StreamCall(runner_, slot_);
    runner_->CallStarted();
    next->Start();
  }
  runner_->CallEnded();
  delete this;
}

void Runner::IssueUnary(int slot, int64_t start_ns) {
  const int64_t start = start_ns >= 0 ? start_ns : NowNs();
  auto* call = new UnaryCall(this, slot, start, NextIndex());
  CallStarted();
  CountSent();
  call->Start();
}

void Runner::Record(int64_t start_ns, size_t index, grpc::StatusCode code, ByteBuffer* reply) {
  const int64_t now = NowNs();
  const uint64_t latency = static_cast<uint64_t>(std::max<int64_t>(0, now - start_ns));
  const bool measured = start_ns >= warmup_end_ns_ && start_ns < end_ns_;
  int code_slot = static_cast<int>(code);
  if (code_slot < 0 || code_slot >= kNumCodes)
    code_slot = static_cast<int>(grpc::StatusCode::UNKNOWN);
  if (code == grpc::StatusCode::OK && reply != nullptr) {
    if (pool_.method == LoadMethod::kHealth) {
      if (!HealthReplyServing(*reply)) code_slot = kNumCodes;
    } else if (options_.parse_responses && pool_.method != LoadMethod::kDetect) {
      v1::GetAdvisoriesResponse response;
      grpc::ProtoBufferReader reader(reply);
      if (!response.ParseFromZeroCopyStream(&reader)) {
        code_slot = static_cast<int>(grpc::StatusCode::INTERNAL);
      } else if (measured) {
        MutexLock lock(&mu_);
        ++policies_[response.source().policy()];
        if (response.source().policy() == "dgn") ++versions_[response.source().model_version()];
        if (response.source().fallback()) ++fallback_;
      }
    }
  }
  const bool ok = code_slot == 0;
  (ok ? done_ok_ : done_err_).fetch_add(1, std::memory_order_relaxed);
  all_.Record(latency);
  if (measured) {
    codes_[code_slot].fetch_add(1, std::memory_order_relaxed);
    if (pool_.invalid[index]) invalid_sent_.fetch_add(1, std::memory_order_relaxed);
    measured_.Record(latency);
    if (ok) measured_ok_.Record(latency);
  }
}

void Runner::Pace() {
  // Open loop: request i is due at t0 + i / rps, whatever happened to the earlier ones.
  const double period_ns = 1e9 / options_.rps;
  for (int64_t i = 0;; ++i) {
    const int64_t due = static_cast<int64_t>(static_cast<double>(i) * period_ns);
    if (due >= end_ns_) break;
    const int64_t now = NowNs();
    if (due > now) std::this_thread::sleep_for(std::chrono::nanoseconds(due - now));
    while (in_flight_.load(std::memory_order_relaxed) >= options_.concurrency) {
      std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
    IssueUnary(static_cast<int>(i % std::max<size_t>(1, stubs_.size())), due);
  }
}

void Runner::Progress(double t_s, const LatencyHistogram& all, const LatencyHistogram& last_all,
                      double interval_s) {
  const LatencyHistogram window = all.Since(last_all);
  *options_.progress << absl::StrFormat(
      "[%6.1fs] sent %9d  ok %9d  errors %7d  rate %9.1f/s  p99 %8.3f ms%s\n", t_s,
      sent_.load(std::memory_order_relaxed), done_ok_.load(std::memory_order_relaxed),
      done_err_.load(std::memory_order_relaxed),
      interval_s > 0 ? static_cast<double>(window.count()) / interval_s : 0.0,
      window.QuantileMs(0.99),
      t_s * 1e9 < static_cast<double>(warmup_end_ns_) ? "  (warm-up)" : "");
  options_.progress->flush();
}

LoadReport Runner::Run() {
  t0_ = Clock::now();
  warmup_end_ns_ = static_cast<int64_t>(options_.warmup_s * 1e9);
  end_ns_ = warmup_end_ns_ + static_cast<int64_t>(options_.duration_s * 1e9);
  deadline_ms_ = options_.deadline_ms;
  run_deadline_ = std::chrono::system_clock::now() + std::chrono::nanoseconds(end_ns_) +
                  std::chrono::seconds(10);
  running_.store(true, std::memory_order_release);

  std::thread pacer;
  if (options_.rps > 0.0) {
    pacer = std::thread([this] { Pace(); });
  } else {
    for (int slot = 0; slot < options_.concurrency; ++slot) {
      if (pool_.method == LoadMethod::kStream) {
        auto* call = new StreamCall(this, slot);
        CallStarted();
        call->Start();
      } else {
        IssueUnary(slot, -1);
      }
    }
  }

  LatencyHistogram last = all_.Snapshot();
  int64_t last_tick = 0;
  for (int64_t tick = 1;; ++tick) {
    const int64_t wake = std::min<int64_t>(end_ns_, tick * 1000000000LL);
    std::this_thread::sleep_until(t0_ + std::chrono::nanoseconds(wake));
    if (options_.progress != nullptr) {
      LatencyHistogram now = all_.Snapshot();
      Progress(static_cast<double>(wake) * 1e-9, now, last,
               static_cast<double>(wake - last_tick) * 1e-9);
      last = std::move(now);
    }
    last_tick = wake;
    if (wake >= end_ns_) break;
  }
  running_.store(false, std::memory_order_release);
  if (pacer.joinable()) pacer.join();
  {
    MutexLock lock(&mu_);
    mu_.Await([this] { return in_flight_.load(std::memory_order_acquire) == 0; });
  }

  LoadReport r;
  r.method = std::string(MethodName(pool_.method));
  r.source = pool_.source;
  r.uavs = pool_.uavs_per_request;
  r.concurrency = options_.concurrency;
  r.connections = static_cast<int>(stubs_.size());
  r.target_rps = options_.rps;
  r.duration_s = options_.duration_s;
  r.warmup_s = options_.warmup_s;
  for (int c = 0; c <= kNumCodes; ++c) {
    const int64_t n = codes_[c].load();
    if (c == 0) {
      r.ok = n;
    } else if (n > 0) {
      r.errors += n;
      r.errors_by_code[c == kNumCodes ? "NOT_SERVING" : StatusCodeName(grpc::StatusCode(c))] = n;
    }
  }
  r.requests = r.ok + r.errors;
  r.invalid_sent = invalid_sent_.load();
  r.rps = r.duration_s > 0 ? static_cast<double>(r.requests) / r.duration_s : 0.0;
  r.latency = measured_.Snapshot();
  r.latency_ok = measured_ok_.Snapshot();
  {
    MutexLock lock(&mu_);
    r.versions_seen = versions_;
    r.policies_seen = policies_;
    r.fallback_replies = fallback_;
  }
  r.stream_restarts = stream_restarts_.load();
  r.sent_total = sent_.load();
  return r;
}

}  // namespace

void MergeLoadReport(const LoadReport& part, LoadReport* total) {
  if (total->method.empty()) {
    *total = part;
    return;
  }
  total->duration_s += part.duration_s;
  total->warmup_s += part.warmup_s;
  total->requests += part.requests;
  total->ok += part.ok;
  total->errors += part.errors;
  for (const auto& [code, n] : part.errors_by_code) total->errors_by_code[code] += n;
  total->invalid_sent += part.invalid_sent;
  total->rps =
      total->duration_s > 0 ? static_cast<double>(total->requests) / total->duration_s : 0.0;
  total->latency.Merge(part.latency);
  total->latency_ok.Merge(part.latency_ok);
  for (const auto& [v, n] : part.versions_seen) total->versions_seen[v] += n;
  for (const auto& [p, n] : part.policies_seen) total->policies_seen[p] += n;
  total->fallback_replies += part.fallback_replies;
  total->stream_restarts += part.stream_restarts;
  total->sent_total += part.sent_total;
}

std::string StatusCodeName(grpc::StatusCode code) {
  // gRPC's codes are abseil's.
  const int c = static_cast<int>(code);
  std::string name = absl::StatusCodeToString(static_cast<absl::StatusCode>(c));
  return name.empty() ? absl::StrCat("CODE_", c) : name;
}

absl::StatusOr<LoadReport> RunLoad(const std::vector<std::shared_ptr<grpc::Channel>>& channels,
                                   const RequestPool& pool, const LoadOptions& options) {
  if (channels.empty()) return absl::InvalidArgumentError("no channels");
  if (pool.requests.empty()) return absl::InvalidArgumentError("empty request pool");
  if (options.concurrency < 1) {
    return absl::InvalidArgumentError(absl::StrCat("--concurrency=", options.concurrency, " < 1"));
  }
  if (!(options.duration_s > 0.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--duration=", options.duration_s, " must be > 0"));
  }
  if (options.warmup_s < 0.0) {
    return absl::InvalidArgumentError(absl::StrCat("--warmup=", options.warmup_s, " is negative"));
  }
  if (options.rps < 0.0)
    return absl::InvalidArgumentError(absl::StrCat("--rps=", options.rps, " is negative"));
  if (options.rps > 0.0 && pool.method == LoadMethod::kStream) {
    return absl::InvalidArgumentError("--rps (open loop) is for unary methods, not stream");
  }
  if (options.deadline_ms < 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("--deadline=", options.deadline_ms, " is negative"));
  }
  Runner runner(channels, pool, options);
  return runner.Run();
}

std::string FormatLoadReport(const LoadReport& r) {
  std::string out;
  const std::string what =
      r.uavs > 0 ? absl::StrFormat("  (%s snapshots of %d UAVs)", r.source, r.uavs) : "";
  absl::StrAppend(
      &out, absl::StrFormat("method %s%s  concurrency %d  connections %d  %s\n", r.method, what,
                            r.concurrency, r.connections,
                            r.target_rps > 0 ? absl::StrFormat("open loop at %.1f/s", r.target_rps)
                                             : "closed loop"));
  absl::StrAppend(
      &out, absl::StrFormat("duration %.1f s after %.1f s warm-up\n", r.duration_s, r.warmup_s));
  absl::StrAppend(&out,
                  absl::StrFormat("requests %d  ok %d  errors %d\n", r.requests, r.ok, r.errors));
  for (const auto& [code, n] : r.errors_by_code) {
    absl::StrAppend(&out, absl::StrFormat("  %-20s %d\n", code, n));
  }
  if (r.invalid_sent > 0) {
    absl::StrAppend(
        &out, absl::StrFormat("  (%d of the requests were invalid on purpose)\n", r.invalid_sent));
  }
  absl::StrAppend(&out, absl::StrFormat("throughput %.1f requests/s\n", r.rps));
  const LatencyHistogram& h = r.latency;
  absl::StrAppend(
      &out,
      absl::StrFormat("latency ms: min %.3f  mean %.3f  p50 %.3f  p90 %.3f  p99 %.3f  "
                      "p99.9 %.3f  max %.3f\n",
                      h.min_ns() * 1e-6, h.mean_ns() * 1e-6, h.QuantileMs(0.5), h.QuantileMs(0.9),
                      h.QuantileMs(0.99), h.QuantileMs(0.999), h.max_ns() * 1e-6));
  absl::StrAppend(&out, "latency histogram:\n", h.Ascii(16, 40));
  if (!r.policies_seen.empty()) {
    absl::StrAppend(&out, "decided by:");
    for (const auto& [p, n] : r.policies_seen)
      absl::StrAppend(&out, " ", p.empty() ? "?" : p, "=", n);
    absl::StrAppend(&out, "\n");
  }
  if (!r.versions_seen.empty()) {
    absl::StrAppend(&out, "model versions seen:");
    for (const auto& [v, n] : r.versions_seen) absl::StrAppend(&out, " v", v, "=", n);
    absl::StrAppend(&out, "\n");
  }
  if (r.stream_restarts > 0) absl::StrAppend(&out, "streams reopened: ", r.stream_restarts, "\n");
  return out;
}

void WriteLoadReportJson(const LoadReport& r, report::JsonWriter* json) {
  json->BeginObject();
  WriteLoadReportFields(r, json);
  json->EndObject();
}

void WriteLoadReportFields(const LoadReport& r, report::JsonWriter* json) {
  report::JsonWriter& j = *json;
  j.Field("method", r.method);
  j.Field("source", r.source);
  j.Field("uavs", r.uavs);
  j.Field("concurrency", r.concurrency);
  j.Field("connections", r.connections);
  j.Field("open_loop_rps", r.target_rps);
  j.Field("duration_s", r.duration_s);
  j.Field("warmup_s", r.warmup_s);
  j.Field("requests", r.requests);
  j.Field("ok", r.ok);
  j.Field("errors", r.errors);
  j.Key("errors_by_code").BeginObject();
  for (const auto& [code, n] : r.errors_by_code) j.Field(code, n);
  j.EndObject();
  j.Field("invalid_sent", r.invalid_sent);
  j.Field("rps", r.rps);
  const LatencyHistogram& h = r.latency;
  j.Key("latency_ms").BeginObject();
  j.Field("min", h.min_ns() * 1e-6);
  j.Field("mean", h.mean_ns() * 1e-6);
  j.Field("p50", h.QuantileMs(0.5));
  j.Field("p90", h.QuantileMs(0.9));
  j.Field("p99", h.QuantileMs(0.99));
  j.Field("p99_9", h.QuantileMs(0.999));
  j.Field("max", h.max_ns() * 1e-6);
  j.EndObject();
  j.Key("histogram_ms").BeginArray();
  for (int i = 0; i < kHistBuckets; ++i) {
    if (h.bucket(i) == 0) continue;
    j.BeginArray()
        .Double(HistBucketLower(i) * 1e-6)
        .Double(HistBucketUpper(i) * 1e-6)
        .Int(static_cast<int64_t>(h.bucket(i)))
        .EndArray();
  }
  j.EndArray();
  j.Key("policies_seen").BeginObject();
  for (const auto& [p, n] : r.policies_seen) j.Field(p, n);
  j.EndObject();
  j.Key("versions_seen").BeginObject();
  for (const auto& [v, n] : r.versions_seen) j.Field(std::to_string(v), n);
  j.EndObject();
  j.Field("fallback_replies", r.fallback_replies);
  j.Field("stream_restarts", r.stream_restarts);
  j.Field("sent_total", r.sent_total);
}

}  // namespace uavcr::sim
