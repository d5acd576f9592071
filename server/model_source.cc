#include "server/model_source.h"

#include <exception>
#include <system_error>
#include <utility>

#include "absl/strings/str_cat.h"
#include "model/model_store.h"
#include "server/log.h"

namespace uavcr::server {

namespace fs = std::filesystem;

std::string_view ModelSource::RootStateName(RootState state) {
  switch (state) {
    case RootState::kNotPolled:
      return "NOT_POLLED";
    case RootState::kNotConfigured:
      return "NOT_CONFIGURED";
    case RootState::kMissing:
      return "MISSING";
    case RootState::kUnreadable:
      return "UNREADABLE";
    case RootState::kNoCompleteVersion:
      return "NO_COMPLETE_VERSION";
    case RootState::kOk:
      return "OK";
  }
  return "UNKNOWN";
}

ModelSource::Scan ModelSource::ScanModelStore(const fs::path& root) {
  Scan scan;
  const std::string where = root.string();
  std::error_code ec;
  const fs::file_status status = fs::status(root, ec);
  if (status.type() == fs::file_type::not_found) {
    scan.state = RootState::kMissing;
    scan.reason = absl::StrCat(where, " does not exist");
    return scan;
  }
  if (ec) {
    scan.state = RootState::kUnreadable;
    scan.reason = absl::StrCat(where, ": ", ec.message());
    return scan;
  }
  if (!fs::is_directory(status)) {
    scan.state = RootState::kUnreadable;
    scan.reason = absl::StrCat(where, " is not a directory");
    return scan;
  }
  fs::directory_iterator listing(root, ec);
  if (ec) {
    scan.state = RootState::kUnreadable;
    scan.reason = absl::StrCat(where, " cannot be listed: ", ec.message());
    return scan;
  }
  for (const model::ModelVersionRef& ref : model::ScanModelRoot(root)) {
    scan.versions.push_back(ModelVersionPath{ModelVersionId{ref.name, ref.version}, ref.dir});
  }
  if (scan.versions.empty()) {
    scan.state = RootState::kNoCompleteVersion;
    scan.reason = absl::StrCat(where,
                               " holds no complete version (<name>/<version> with model.json and "
                               "its weights file)");
  }
  return scan;
}

ModelSource::ModelSource(Options options, ModelRegistry* registry, ScanFn scan)
    : options_(std::move(options)),
      registry_(registry),
      scan_(scan ? std::move(scan) : ScanFn(&ModelSource::ScanModelStore)) {}

ModelSource::~ModelSource() { Stop(); }

void ModelSource::Start() {
  if (thread_.joinable()) return;
  {
    MutexLock lock(&mu_);
    stop_ = false;
  }
  thread_ = std::thread([this] { Run(); });
}

void ModelSource::Stop() {
  {
    MutexLock lock(&mu_);
    stop_ = true;  // wakes Run's wait: Mutex re-checks its condition on unlock
  }
  if (thread_.joinable()) thread_.join();
}

void ModelSource::PollNow() {
  MutexLock poll(&poll_mu_);
  Scan scan;
  bool scanned = false;
  if (options_.model_root.empty()) {
    scan.state = RootState::kNotConfigured;
    scan.reason = "no model root is configured (--model-dir)";
  } else {
    try {
      scan = scan_(options_.model_root);
      scanned = true;
    } catch (const std::exception& e) {
      scan = Scan();
      scan.state = RootState::kUnreadable;
      scan.reason = absl::StrCat(options_.model_root.string(), ": the scan failed: ", e.what());
    }
  }
  // The root's state is recorded before the registry loads from it, so that whoever sees a
  // model serving from this scan also sees the root usable.
  const RootStatus before = Record(scan);
  // A failed scan says nothing of what is on disk: the registry keeps what it knows.
  if (scanned) registry_->Sync(scan.versions);
  Log(scan, before);
}

ModelSource::RootStatus ModelSource::Record(const Scan& scan) {
  const std::string reason = scan.state == RootState::kOk ? "" : scan.reason;
  RootStatus before;
  {
    MutexLock lock(&mu_);
    before = root_status_;
    if (before.state != scan.state || before.reason != reason) {
      root_status_ = RootStatus{scan.state, reason, NowFrom(options_.clock)};
    }
  }
  if (options_.on_root_state) options_.on_root_state(scan.state);
  return before;
}

void ModelSource::Log(const Scan& scan, const RootStatus& before) {
  const absl::Time now = NowFrom(options_.clock);
  const std::string reason = scan.state == RootState::kOk ? "" : scan.reason;
  switch (scan.state) {
    case RootState::kNotPolled:
    case RootState::kNotConfigured:  // the operator's choice; "serving" names the fallback
      return;
    case RootState::kOk:
      if (before.state != RootState::kOk && warned_unusable_) {
        LogInfo("model_root_usable")
            .Kv("root", options_.model_root.string())
            .Kv("versions", static_cast<int64_t>(scan.versions.size()))
            .Kv("was", RootStateName(before.state));
        warned_unusable_ = false;
      }
      return;
    case RootState::kMissing:
    case RootState::kUnreadable:
    case RootState::kNoCompleteVersion:
      break;
  }
  // Against the last warning, not the last poll: the same problem back after a usable poll
  // (a flapping root) is not news within warn_every.
  const bool news = scan.state != warned_state_ || reason != warned_reason_;
  if (!news && now - last_warned_ < options_.warn_every) return;
  last_warned_ = now;
  warned_state_ = scan.state;
  warned_reason_ = reason;
  warned_unusable_ = true;
  const std::shared_ptr<const ServableModel> active = registry_->Active();
  LogWarn("model_root_unusable")
      .Kv("root", options_.model_root.string())
      .Kv("state", RootStateName(scan.state))
      .Kv("reason", reason)
      .Kv("active", active ? active->id.ToString() : "none")
      .Kv("msg", active ? "no new version can be loaded; the active one keeps serving"
                        : "no model can be loaded; requests get the fallback policy "
                          "(--fallback-policy)");
}

ModelSource::RootStatus ModelSource::root_status() const {
  MutexLock lock(&mu_);
  return root_status_;
}

void ModelSource::Run() {
  PollNow();
  if (options_.on_first_poll) options_.on_first_poll();
  mu_.Lock();
  // Real time between polls (not Options::clock); true once Stop was called.
  const auto interval = absl::ToChronoNanoseconds(options_.poll_interval);
  while (!mu_.AwaitWithTimeout([this]() UAVCR_NO_THREAD_SAFETY_ANALYSIS { return stop_; },
                               interval)) {
    mu_.Unlock();
    PollNow();
    mu_.Lock();
  }
  mu_.Unlock();
}

}  // namespace uavcr::server
