#include "server/model_source.h"

#include <chrono>
#include <exception>
#include <utility>

#include "server/log.h"
#include "model/model_store.h"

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
  std::lock_guard<std::mutex> lock(mu_);
  if (thread_.joinable()) return;
  stop_ = false;
  thread_ = std::thread([this] { Run(); });
}

void ModelSource::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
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
  const auto interval = std::chrono::nanoseconds(absl::ToInt64Nanoseconds(options_.poll_interval));
  std::unique_lock<std::mutex> lock(mu_);
  while (!stop_) {
    cv_.wait_for(lock, interval, [this] { return stop_; });
    if (stop_) break;
    lock.unlock();
    PollNow();
    lock.lock();
  }
}

}  // namespace uavcr::server
