#include "server/model_registry.h"

#include <algorithm>
#include <exception>
#include <set>
#include <system_error>
#include <utility>

#include "absl/strings/str_cat.h"
#include "server/log.h"

namespace uavcr::server {
namespace {

std::filesystem::path Canonical(const std::filesystem::path& p) {
  std::error_code ec;
  std::filesystem::path c = std::filesystem::weakly_canonical(p, ec);
  return ec ? p : c;
}

}  // namespace

std::string_view ModelRegistry::StateName(State state) {
  switch (state) {
    case State::kAvailable:
      return "AVAILABLE";
    case State::kLoading:
      return "LOADING";
    case State::kReady:
      return "READY";
    case State::kActive:
      return "ACTIVE";
    case State::kRefused:
      return "REFUSED";
    case State::kRetired:
      return "RETIRED";
  }
  return "UNKNOWN";
}

ModelRegistry::ModelRegistry(Options options, std::shared_ptr<const ModelLoader> loader,
                             Observer* observer)
    : options_(std::move(options)),
      loader_(std::move(loader)),
      observer_(observer),
      followed_name_(options_.model_name) {}

ModelRegistry::VersionStatus ModelRegistry::StatusOf(const Entry& e) {
  VersionStatus s;
  s.id = e.path.id;
  s.dir = e.path.dir;
  s.state = e.state;
  s.error = e.error;
  s.info = e.info;
  s.loaded_at = e.loaded_at;
  return s;
}

std::string ModelRegistry::ServedNameLocked() const {
  if (!followed_name_.empty()) return followed_name_;
  if (entries_.empty()) return "";
  return entries_.rbegin()->first.name;
}

void ModelRegistry::Sync(const std::vector<ModelVersionPath>& on_disk) {
  MutexLock op(&op_mu_);
  std::vector<ModelVersionPath> fresh;
  {
    MutexLock lock(&mu_);
    for (const ModelVersionPath& p : on_disk) {
      if (entries_.find(p.id) == entries_.end()) fresh.push_back(p);
    }
  }
  // Metadata of new versions, read without mu_ (file I/O).
  std::vector<uavcr::v1::ModelInfo> infos(fresh.size());
  for (size_t i = 0; i < fresh.size(); ++i) {
    absl::StatusOr<uavcr::v1::ModelInfo> info = loader_->ReadInfo(fresh[i]);
    if (info.ok()) infos[i] = *std::move(info);
  }
  {
    MutexLock lock(&mu_);
    std::set<ModelVersionId> present;
    for (const ModelVersionPath& p : on_disk) present.insert(p.id);
    for (size_t i = 0; i < fresh.size(); ++i) {
      Entry e;
      e.path = fresh[i];
      e.info = std::move(infos[i]);
      LogInfo("model_found")
          .Kv("name", e.path.id.name)
          .Kv("version", e.path.id.version)
          .Kv("dir", e.path.dir.string());
      entries_.emplace(e.path.id, std::move(e));
    }
    for (auto it = entries_.begin(); it != entries_.end();) {
      Entry& e = it->second;
      e.on_disk = present.count(it->first) > 0;
      const bool in_memory = e.state == State::kReady || e.state == State::kActive;
      if (!e.on_disk && !in_memory) {
        LogInfo("model_removed").Kv("name", it->first.name).Kv("version", it->first.version);
        it = entries_.erase(it);
      } else {
        ++it;
      }
    }
  }
  FollowLatestLocked();
}

void ModelRegistry::FollowLatestLocked() {
  std::vector<ModelVersionId> candidates;
  {
    MutexLock lock(&mu_);
    if (!following_latest_) return;
    const std::string name = ServedNameLocked();
    if (name.empty()) return;
    const std::shared_ptr<const ServableModel> active = active_.load();
    for (auto it = entries_.rbegin(); it != entries_.rend(); ++it) {
      if (it->first.name != name) continue;
      if (active && active->id.name == name && it->first.version <= active->id.version) break;
      if (it->second.state == State::kRefused) continue;
      candidates.push_back(it->first);
    }
  }
  // Highest first; a refused one falls through to the next lower (never below the active).
  for (const ModelVersionId& id : candidates) {
    if (ActivateLocked(id, History::kPush).ok()) break;
  }
}

absl::Status ModelRegistry::LoadLocked(const ModelVersionId& id, bool retry_refused) {
  ModelVersionPath path;
  {
    MutexLock lock(&mu_);
    auto it = entries_.find(id);
    if (it == entries_.end()) {
      return absl::NotFoundError(
          absl::StrCat("model ", id.ToString(), " is not a complete version under the model root"));
    }
    Entry& e = it->second;
    if (e.state == State::kReady || e.state == State::kActive) return absl::OkStatus();
    if (e.state == State::kRefused && !retry_refused) {
      return absl::FailedPreconditionError(
          absl::StrCat("model ", id.ToString(), " was refused: ", e.error));
    }
    e.state = State::kLoading;
    path = e.path;
  }
  LogInfo("model_loading")
      .Kv("name", id.name)
      .Kv("version", id.version)
      .Kv("dir", path.dir.string());
  const absl::Time start = NowFrom(options_.clock);
  absl::StatusOr<std::shared_ptr<const ServableModel>> loaded;
  try {
    loaded = loader_->Load(path);
  } catch (const std::exception& e) {
    loaded = absl::InternalError(absl::StrCat("loading ", path.dir.string(), ": ", e.what()));
  }
  if (loaded.ok() && *loaded == nullptr) {
    loaded = absl::InternalError(absl::StrCat("loading ", path.dir.string(), ": no model"));
  }
  const absl::Time end = NowFrom(options_.clock);
  const double seconds = absl::ToDoubleSeconds(end - start);
  {
    MutexLock lock(&mu_);
    Entry& e = entries_.at(id);  // op_mu_ is held: nothing erased it meanwhile
    if (loaded.ok()) {
      e.state = State::kReady;
      e.servable = *loaded;
      e.info = e.servable->info;
      e.error.clear();
      e.load_seq = next_load_seq_++;
      e.loaded_at = end;
    } else {
      e.state = State::kRefused;
      e.error = loaded.status().ToString();
      e.servable.reset();
      ++refused_loads_;
    }
  }
  if (!loaded.ok()) {
    LogWarn("model_refused")
        .Kv("name", id.name)
        .Kv("version", id.version)
        .Kv("error", loaded.status().ToString());
    if (observer_ != nullptr) observer_->OnRefused(id, loaded.status());
    return absl::FailedPreconditionError(
        absl::StrCat("model ", id.ToString(), " was refused: ", loaded.status().ToString()));
  }
  LogInfo("model_ready").Kv("name", id.name).Kv("version", id.version).Kv("load_s", seconds);
  return absl::OkStatus();
}

absl::StatusOr<ModelRegistry::Activation> ModelRegistry::ActivateLocked(const ModelVersionId& id,
                                                                        History history) {
  if (absl::Status s = LoadLocked(id, /*retry_refused=*/true); !s.ok()) {
    std::shared_ptr<const ServableModel> active = active_.load();
    return absl::Status(
        s.code(), absl::StrCat(s.message(), active ? "; " : "", active ? active->id.ToString() : "",
                               active ? " keeps serving" : ""));
  }
  Activation result;
  std::shared_ptr<const ServableModel> next;
  std::shared_ptr<const ServableModel> previous;
  {
    MutexLock lock(&mu_);
    Entry& e = entries_.at(id);
    if (e.state == State::kActive) {
      if (history == History::kPopCurrent && !history_.empty()) history_.pop_back();
      result.active = StatusOf(e);
      return result;
    }
    previous = active_.load();
    if (previous) {
      auto it = entries_.find(previous->id);
      if (it != entries_.end() && it->second.state == State::kActive) {
        it->second.state = State::kReady;
        result.previous = StatusOf(it->second);
      }
    }
    e.state = State::kActive;
    next = e.servable;
    if (history == History::kPush) {
      history_.push_back(id);
      const size_t max_history = static_cast<size_t>(std::max(2, options_.max_history));
      if (history_.size() > max_history) {
        history_.erase(history_.begin(), history_.begin() + static_cast<std::ptrdiff_t>(
                                                                history_.size() - max_history));
      }
    } else if (!history_.empty()) {
      history_.pop_back();
    }
    active_since_ = NowFrom(options_.clock);
    ++swaps_;
    active_.store(next, std::memory_order_release);
    result.active = StatusOf(e);
  }
  RetireLocked();
  LogInfo("model_activated")
      .Kv("name", id.name)
      .Kv("version", id.version)
      .Kv("previous", previous ? previous->id.ToString() : "none");
  if (observer_ != nullptr) observer_->OnActivated(*next, previous.get());
  return result;
}

void ModelRegistry::RetireLocked() {
  std::vector<ModelVersionId> retired;
  {
    MutexLock lock(&mu_);
    std::set<ModelVersionId> keep;
    if (const auto active = active_.load()) keep.insert(active->id);
    if (history_.size() >= 2) keep.insert(history_[history_.size() - 2]);
    std::vector<Entry*> loaded;
    int in_memory = 0;
    for (auto& [id, e] : entries_) {
      if (e.state != State::kReady && e.state != State::kActive) continue;
      ++in_memory;
      if (e.state == State::kReady && keep.count(id) == 0) loaded.push_back(&e);
    }
    std::sort(loaded.begin(), loaded.end(),
              [](const Entry* a, const Entry* b) { return a->load_seq < b->load_seq; });
    const int max_loaded = std::max(2, options_.max_loaded);
    for (Entry* e : loaded) {
      if (in_memory <= max_loaded) break;
      e->state = State::kRetired;
      e->servable.reset();  // requests still holding it keep it alive
      --in_memory;
      retired.push_back(e->path.id);
    }
  }
  for (const ModelVersionId& id : retired) {
    LogInfo("model_retired").Kv("name", id.name).Kv("version", id.version);
  }
}

absl::StatusOr<ModelRegistry::VersionStatus> ModelRegistry::Load(const ModelVersionId& id) {
  MutexLock op(&op_mu_);
  if (absl::Status s = LoadLocked(id, /*retry_refused=*/true); !s.ok()) return s;
  RetireLocked();
  MutexLock lock(&mu_);
  return StatusOf(entries_.at(id));
}

absl::StatusOr<ModelRegistry::VersionStatus> ModelRegistry::LoadDir(
    const std::filesystem::path& dir) {
  MutexLock op(&op_mu_);
  ModelVersionPath probe;  // identity unknown until model.json is read
  probe.dir = dir;
  absl::StatusOr<uavcr::v1::ModelInfo> info = loader_->ReadInfo(probe);
  if (!info.ok()) return info.status();
  const ModelVersionId id{info->name(), info->version()};
  if (id.name.empty() || id.version <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(dir.string(), ": model.json needs a name and a positive version (has \"",
                     id.name, "\" and ", id.version, ")"));
  }
  {
    MutexLock lock(&mu_);
    auto it = entries_.find(id);
    if (it != entries_.end()) {
      if (Canonical(it->second.path.dir) != Canonical(dir)) {
        return absl::AlreadyExistsError(absl::StrCat(
            "model ", id.ToString(), " is already known at ", it->second.path.dir.string()));
      }
    } else {
      Entry e;
      e.path = ModelVersionPath{id, dir};
      e.info = *std::move(info);
      entries_.emplace(id, std::move(e));
    }
  }
  if (absl::Status s = LoadLocked(id, /*retry_refused=*/true); !s.ok()) return s;
  RetireLocked();
  MutexLock lock(&mu_);
  return StatusOf(entries_.at(id));
}

absl::StatusOr<ModelRegistry::Activation> ModelRegistry::Activate(std::string_view name,
                                                                  int64_t version) {
  MutexLock op(&op_mu_);
  ModelVersionId id;
  {
    MutexLock lock(&mu_);
    std::string n(name);
    if (n.empty()) {
      const auto active = active_.load();
      n = active ? active->id.name : ServedNameLocked();
    }
    if (n.empty()) return absl::NotFoundError("no model version under the model root");
    if (version < 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("version=", version, " is negative (0 = the highest version)"));
    }
    if (version == 0) {
      // The highest version that is not refused (or the highest at all, to say why).
      const ModelVersionId* best = nullptr;
      const ModelVersionId* best_any = nullptr;
      for (const auto& [vid, e] : entries_) {
        if (vid.name != n) continue;
        best_any = &vid;
        if (e.state != State::kRefused) best = &vid;
      }
      if (best_any == nullptr) {
        return absl::NotFoundError(
            absl::StrCat("model \"", n, "\" has no complete version under the model root"));
      }
      id = best != nullptr ? *best : *best_any;
    } else {
      id = ModelVersionId{n, version};
    }
  }
  absl::StatusOr<Activation> result = ActivateLocked(id, History::kPush);
  if (!result.ok()) return result.status();
  MutexLock lock(&mu_);
  following_latest_ = version == 0;
  if (version == 0) followed_name_ = id.name;
  return result;
}

absl::StatusOr<ModelRegistry::Activation> ModelRegistry::Rollback() {
  MutexLock op(&op_mu_);
  ModelVersionId target;
  {
    MutexLock lock(&mu_);
    if (history_.size() < 2) {
      return absl::FailedPreconditionError(
          history_.empty() ? "no model has been active: nothing to roll back to"
                           : absl::StrCat("no version was active before ",
                                          history_.back().ToString(), ": nothing to roll back to"));
    }
    target = history_[history_.size() - 2];
  }
  absl::StatusOr<Activation> result = ActivateLocked(target, History::kPopCurrent);
  if (!result.ok()) return result.status();
  MutexLock lock(&mu_);
  following_latest_ = false;
  return result;
}

std::vector<ModelRegistry::VersionStatus> ModelRegistry::List() const {
  MutexLock lock(&mu_);
  std::vector<VersionStatus> out;
  out.reserve(entries_.size());
  for (const auto& [id, e] : entries_) out.push_back(StatusOf(e));
  return out;
}

ModelRegistry::Summary ModelRegistry::GetSummary() const {
  MutexLock lock(&mu_);
  Summary s;
  if (const auto active = active_.load()) {
    auto it = entries_.find(active->id);
    if (it != entries_.end()) s.active = StatusOf(it->second);
  }
  s.active_since = active_since_;
  s.following_latest = following_latest_;
  s.swaps = swaps_;
  s.refused_loads = refused_loads_;
  return s;
}

}  // namespace uavcr::server
