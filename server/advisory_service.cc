#include "server/advisory_service.h"

#include <chrono>
#include <string>
#include <utility>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "server/log.h"
#include "server/status_util.h"

namespace uavcr::server {
namespace {

using Clock = std::chrono::steady_clock;

// Counts one answered request (method, code, duration) and converts its status.
grpc::Status Record(Metrics* metrics, Method method, Clock::time_point start,
                    const absl::Status& status) {
  const grpc::Status out = ToGrpcStatus(status);
  if (metrics != nullptr) {
    metrics->RecordRequest(method, out.error_code(),
                           std::chrono::duration<double>(Clock::now() - start).count());
  }
  if (!status.ok() && LogEnabled(LogLevel::kDebug)) {
    LogDebug("request_error")
        .Kv("method", MethodName(method))
        .Kv("code", StatusCodeName(out.error_code()))
        .Kv("error", status.message());
  }
  return out;
}

}  // namespace

// One stream: read a message, answer it, write the answer, read the next. At most one
// operation is outstanding at a time, so the members need no lock.
class AdvisoryService::StreamReactor final
    : public grpc::ServerBidiReactor<uavcr::v1::GetAdvisoriesRequest,
                                     uavcr::v1::GetAdvisoriesResponse> {
 public:
  StreamReactor(AdvisoryService* service, grpc::CallbackServerContext* context)
      : service_(service), context_(context) {
    StartRead(&request_);
  }

  void OnReadDone(bool ok) override {
    if (!ok) {  // the client half-closed, or the call is cancelled
      Finish(context_->IsCancelled()
                 ? grpc::Status(grpc::StatusCode::CANCELLED, "the stream was cancelled")
                 : grpc::Status::OK);
      return;
    }
    Inflight(+1);
    service_->Dispatch(request_.snapshot().uavs_size(), [this] { Answer(); });
  }

  void OnWriteDone(bool ok) override {
    // The drain check comes before the message stops counting as in flight.
    const bool drain = service_->draining();
    Inflight(-1);
    if (!ok) {
      Finish(grpc::Status(grpc::StatusCode::CANCELLED, "the client closed the stream"));
    } else if (drain) {
      Finish(grpc::Status(grpc::StatusCode::UNAVAILABLE,
                          "the server is shutting down: reconnect to continue the stream"));
    } else {
      StartRead(&request_);
    }
  }

  void OnDone() override { delete this; }

 private:
  void Answer() {
    const Clock::time_point start = Clock::now();
    response_.Clear();
    absl::Status status = service_->pipeline_->Advise(
        request_, [this] { return context_->IsCancelled(); }, &response_);
    if (!status.ok()) {
      status = absl::Status(status.code(),
                            absl::StrCat("message ", index_, " (request_id \"",
                                         absl::CHexEscape(request_.request_id().substr(0, 64)),
                                         "\"): ", status.message()));
      const grpc::Status out = Record(service_->metrics_, Method::kStreamAdvisories, start, status);
      Inflight(-1);
      Finish(out);
      return;
    }
    Record(service_->metrics_, Method::kStreamAdvisories, start, status);
    ++index_;
    StartWrite(&response_);
  }

  void Inflight(int delta) {
    if (service_->metrics_ == nullptr) return;
    if (delta > 0) {
      service_->metrics_->IncInflight();
    } else {
      service_->metrics_->DecInflight();
    }
  }

  AdvisoryService* const service_;
  grpc::CallbackServerContext* const context_;
  uavcr::v1::GetAdvisoriesRequest request_;
  uavcr::v1::GetAdvisoriesResponse response_;
  int64_t index_ = 0;
};

AdvisoryService::AdvisoryService(const AdvisoryPipeline* pipeline, Metrics* metrics, WorkPool* pool,
                                 Options options)
    : pipeline_(pipeline), metrics_(metrics), pool_(pool), options_(options) {}

template <typename F>
void AdvisoryService::Dispatch(int uavs, F&& task) {
  if (pool_ != nullptr && uavs > options_.inline_max_uavs) {
    pool_->Submit(std::forward<F>(task));
  } else {
    task();
  }
}

grpc::ServerUnaryReactor* AdvisoryService::GetAdvisories(
    grpc::CallbackServerContext* context, const uavcr::v1::GetAdvisoriesRequest* request,
    uavcr::v1::GetAdvisoriesResponse* response) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  Dispatch(request->snapshot().uavs_size(), [this, context, request, response, reactor] {
    const Clock::time_point start = Clock::now();
    const Metrics::InflightGuard inflight(metrics_);
    const absl::Status status = pipeline_->Advise(
        *request, [context] { return context->IsCancelled(); }, response);
    reactor->Finish(Record(metrics_, Method::kGetAdvisories, start, status));
  });
  return reactor;
}

grpc::ServerUnaryReactor* AdvisoryService::DetectConflicts(
    grpc::CallbackServerContext* context, const uavcr::v1::DetectConflictsRequest* request,
    uavcr::v1::DetectConflictsResponse* response) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  Dispatch(request->snapshot().uavs_size(), [this, context, request, response, reactor] {
    const Clock::time_point start = Clock::now();
    const Metrics::InflightGuard inflight(metrics_);
    const absl::Status status = pipeline_->Detect(
        *request, [context] { return context->IsCancelled(); }, response);
    reactor->Finish(Record(metrics_, Method::kDetectConflicts, start, status));
  });
  return reactor;
}

grpc::ServerBidiReactor<uavcr::v1::GetAdvisoriesRequest, uavcr::v1::GetAdvisoriesResponse>*
AdvisoryService::StreamAdvisories(grpc::CallbackServerContext* context) {
  return new StreamReactor(this, context);
}

}  // namespace uavcr::server
