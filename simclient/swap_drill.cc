#include "simclient/swap_drill.h"

#include <algorithm>
#include <chrono>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"

namespace uavcr::sim {
namespace {

std::string RpcError(const char* rpc, const grpc::Status& status) {
  return absl::StrCat(rpc, " failed: code ", static_cast<int>(status.error_code()), " ",
                      status.error_message());
}

}  // namespace

SwapDrill::SwapDrill(std::shared_ptr<grpc::Channel> admin, SwapDrillOptions options)
    : stub_(v1::ModelAdmin::NewStub(std::move(admin))), options_(std::move(options)) {}

SwapDrill::~SwapDrill() { Stop(); }

void SwapDrill::Authorize(grpc::ClientContext* context) const {
  context->set_deadline(
      std::chrono::system_clock::now() +
      std::chrono::milliseconds(static_cast<int64_t>(options_.rpc_timeout_s * 1e3)));
  if (!options_.token.empty()) context->AddMetadata("authorization", "Bearer " + options_.token);
}

absl::Status SwapDrill::Start() {
  if (!(options_.every_s > 0.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--swap-every=", options_.every_s, " must be > 0"));
  }
  grpc::ClientContext context;
  Authorize(&context);
  v1::ListModelsResponse list;
  grpc::Status status = stub_->ListModels(&context, v1::ListModelsRequest(), &list);
  if (!status.ok()) {
    return absl::UnavailableError(absl::StrCat("admin service: ", RpcError("ListModels", status)));
  }
  t0_ = std::chrono::steady_clock::now();
  t0_wall_ = absl::Now();
  {
    MutexLock lock(&mu_);
    stop_ = false;
  }
  thread_ = std::thread([this] { Loop(); });
  return absl::OkStatus();
}

void SwapDrill::Stop() {
  {
    MutexLock lock(&mu_);
    stop_ = true;  // wakes Loop's wait: Mutex re-checks its condition on unlock
  }
  if (thread_.joinable()) thread_.join();
}

void SwapDrill::Loop() {
  const absl::Duration period = absl::Microseconds(static_cast<int64_t>(options_.every_s * 1e6));
  mu_.Lock();
  // True once Stop was called.
  const auto stopped = [this]() UAVCR_NO_THREAD_SAFETY_ANALYSIS { return stop_; };
  for (absl::Time next = t0_wall_ + period;
       !mu_.AwaitWithTimeout(stopped, absl::ToChronoNanoseconds(next - absl::Now()));
       next += period) {
    mu_.Unlock();
    SwapOnce();
    mu_.Lock();
  }
  mu_.Unlock();
}

SwapRecord SwapDrill::SwapOnce() {
  SwapRecord rec;
  rec.t_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  auto finish = [&](SwapRecord r) {
    MutexLock lock(&mu_);
    (r.ok ? report_.swaps : report_.failures) += 1;
    report_.records.push_back(r);
    if (options_.log != nullptr) {
      *options_.log << absl::StrFormat("[swap %6.1fs] %s %s v%d%s\n", r.t_s,
                                       r.reload ? "reload" : "activate", r.name, r.version,
                                       r.ok ? "" : "  FAILED: " + r.error);
    }
    return r;
  };

  v1::ListModelsResponse list;
  {
    grpc::ClientContext context;
    Authorize(&context);
    grpc::Status status = stub_->ListModels(&context, v1::ListModelsRequest(), &list);
    if (!status.ok()) {
      rec.error = RpcError("ListModels", status);
      return finish(rec);
    }
  }
  std::vector<const v1::ModelVersionStatus*> candidates;
  const v1::ModelVersionStatus* active = nullptr;
  for (const v1::ModelVersionStatus& v : list.versions()) {
    if (!options_.model_name.empty() && v.name() != options_.model_name) continue;
    if (v.state() == v1::MODEL_STATE_REFUSED) continue;
    candidates.push_back(&v);
    if (v.state() == v1::MODEL_STATE_ACTIVE) active = &v;
  }
  std::sort(candidates.begin(), candidates.end(), [](const auto* a, const auto* b) {
    if (a->name() != b->name()) return a->name() < b->name();
    return a->version() < b->version();
  });
  {
    MutexLock lock(&mu_);
    report_.versions_available.clear();
    for (const auto* v : candidates) report_.versions_available.push_back(v->version());
  }
  if (candidates.empty()) {
    rec.error = "ListModels lists no usable version";
    return finish(rec);
  }
  const v1::ModelVersionStatus* next = candidates.front();
  if (active != nullptr) {
    auto it = std::find(candidates.begin(), candidates.end(), active);
    next = candidates[(it - candidates.begin() + 1) % candidates.size()];
  }
  rec.name = next->name();
  rec.version = next->version();
  rec.reload = candidates.size() == 1;

  if (rec.reload || next->state() == v1::MODEL_STATE_AVAILABLE) {
    grpc::ClientContext context;
    Authorize(&context);
    v1::LoadModelRequest request;
    request.set_name(rec.name);
    request.set_version(rec.version);
    v1::LoadModelResponse response;
    grpc::Status status = stub_->LoadModel(&context, request, &response);
    if (!status.ok()) {
      rec.error = RpcError("LoadModel", status);
      return finish(rec);
    }
  }
  grpc::ClientContext context;
  Authorize(&context);
  v1::ActivateModelRequest request;
  request.set_name(rec.name);
  request.set_version(rec.version);
  v1::ActivateModelResponse response;
  grpc::Status status = stub_->ActivateModel(&context, request, &response);
  if (!status.ok()) {
    rec.error = RpcError("ActivateModel", status);
    return finish(rec);
  }
  rec.ok = true;
  return finish(rec);
}

absl::Status SwapDrill::ResumeFollowingLatest() {
  grpc::ClientContext context;
  Authorize(&context);
  v1::ActivateModelRequest request;
  request.set_name(options_.model_name);
  request.set_version(0);
  v1::ActivateModelResponse response;
  grpc::Status status = stub_->ActivateModel(&context, request, &response);
  if (!status.ok()) return absl::UnavailableError(RpcError("ActivateModel (version 0)", status));
  if (options_.log != nullptr) {
    *options_.log << "[swap] the server follows the highest version again (v"
                  << response.active().version() << " active)\n";
  }
  return absl::OkStatus();
}

SwapDrillReport SwapDrill::report() const {
  MutexLock lock(&mu_);
  return report_;
}

void WriteSwapReportJson(const SwapDrillReport& r, report::JsonWriter* json) {
  report::JsonWriter& j = *json;
  j.BeginObject();
  j.Field("swaps", r.swaps);
  j.Field("swap_failures", r.failures);
  j.Key("versions_available").BeginArray();
  for (int64_t v : r.versions_available) j.Int(v);
  j.EndArray();
  j.Key("records").BeginArray();
  for (const SwapRecord& rec : r.records) {
    j.BeginObject();
    j.Field("t_s", rec.t_s);
    j.Field("name", rec.name);
    j.Field("version", rec.version);
    j.Field("reload", rec.reload);
    j.Field("ok", rec.ok);
    if (!rec.ok) j.Field("error", rec.error);
    j.EndObject();
  }
  j.EndArray();
  j.EndObject();
}

}  // namespace uavcr::sim
