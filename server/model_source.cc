#include "server/model_source.h"

#include <exception>
#include <utility>

#include "model/model_store.h"
#include "server/log.h"

namespace uavcr::server {

std::vector<ModelVersionPath> ModelSource::ScanModelStore(const std::filesystem::path& root) {
  std::vector<ModelVersionPath> out;
  for (const model::ModelVersionRef& ref : model::ScanModelRoot(root)) {
    out.push_back(ModelVersionPath{ModelVersionId{ref.name, ref.version}, ref.dir});
  }
  return out;
}

ModelSource::ModelSource(Options options, ModelRegistry* registry, ScanFn scan)
    : options_(std::move(options)),
      registry_(registry),
      scan_(scan ? std::move(scan) : ScanFn(&ModelSource::ScanModelStore)) {}

ModelSource::~ModelSource() { Stop(); }

void ModelSource::Start() {
  if (thread_.joinable()) return;
  {
    absl::MutexLock lock(&mu_);
    stop_ = false;
  }
  thread_ = std::thread([this] { Run(); });
}

void ModelSource::Stop() {
  {
    absl::MutexLock lock(&mu_);
    stop_ = true;  // wakes Run's wait: absl::Mutex re-checks its condition on unlock
  }
  if (thread_.joinable()) thread_.join();
}

void ModelSource::PollNow() {
  if (options_.model_root.empty()) return;
  std::vector<ModelVersionPath> found;
  try {
    found = scan_(options_.model_root);
  } catch (const std::exception& e) {
    LogWarn("model_scan_failed").Kv("root", options_.model_root.string()).Kv("error", e.what());
    return;
  }
  registry_->Sync(found);
}

void ModelSource::Run() {
  PollNow();
  if (options_.on_first_poll) options_.on_first_poll();
  mu_.Lock();
  // Real time between polls (not a test clock); true once Stop was called.
  while (!mu_.AwaitWithTimeout(absl::Condition(&stop_), options_.poll_interval)) {
    mu_.Unlock();
    PollNow();
    mu_.Lock();
  }
  mu_.Unlock();
}

}  // namespace uavcr::server
