// Which model version is live (the third role of the model lifecycle, after the source that
// finds versions and the loader that proves them), and the hot swap.
//
// The active version sits behind an atomically swapped std::shared_ptr: Active() is one
// atomic load, a request keeps the servable it got for its whole life, and a swap never
// blocks or fails a request in flight. Loads run on the caller's thread, which is the
// source's poll thread or an admin RPC thread, never a request thread. A version that fails
// to load is REFUSED (logged and counted) and the active one keeps serving.
//
// Lifecycle of one version (State), the only legal transitions:
//   AVAILABLE -> LOADING    a load starts (poller, ModelAdmin.LoadModel or ActivateModel)
//   LOADING   -> READY      loaded, validated and warmed up
//   LOADING   -> REFUSED    any of those failed; the error is kept
//   READY     -> ACTIVE     activated; the version active before goes ACTIVE -> READY
//   ACTIVE    -> READY      another version was activated
//   READY     -> RETIRED    released from memory (at most Options::max_loaded versions are
//                           kept loaded; never the active one nor the rollback target)
//   RETIRED   -> LOADING    loaded again (activation, rollback or LoadModel)
//   REFUSED   -> LOADING    only on an explicit ModelAdmin.LoadModel/ActivateModel; the
//                           poller never retries a refused version
// and an AVAILABLE, REFUSED or RETIRED version whose directory disappeared is forgotten
// (a loaded one stays until retired).
//
// Policy without instructions ("following latest"): activate the highest version of the
// model (Options::model_name, or the last name in name order), falling back to the next
// lower one when a version is refused, never going below the active version. An explicit
// ActivateModel or Rollback pins the active version; ActivateModel with version 0 follows
// the latest again. Rollback steps back through the activation history.
//
// Thread safety: every method may be called from any thread. Lifecycle operations are
// serialized among themselves; Active(), List() and GetSummary() never wait for a load.
#ifndef UAVCR_SERVER_MODEL_REGISTRY_H_
#define UAVCR_SERVER_MODEL_REGISTRY_H_

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/mutex.h"
#include "absl/time/time.h"
#include "server/clock.h"
#include "server/model_loader.h"
#include "server/servable.h"
#include "uavcr/v1/model.pb.h"

namespace uavcr::server {

class ModelRegistry {
 public:
  enum class State { kAvailable, kLoading, kReady, kActive, kRefused, kRetired };
  static std::string_view StateName(State state);  // "AVAILABLE", ...

  struct Options {
    // Model to serve when following the latest version; "" = the last name in name order.
    std::string model_name;
    // Versions kept loaded in memory; at least 2 (the active one and the rollback target).
    int max_loaded = 3;
    // Activations remembered for Rollback.
    int max_history = 16;
    // Times loads (VersionStatus::loaded_at, load_s in the log) and activations
    // (Summary::active_since). Null = absl::Now.
    ClockFn clock;
  };

  // Notified after the change, from the thread that made it, with no registry lock held.
  class Observer {
   public:
    virtual ~Observer() = default;
    virtual void OnActivated(const ServableModel& active, const ServableModel* previous) = 0;
    virtual void OnRefused(const ModelVersionId& id, const absl::Status& error) = 0;
  };

  struct VersionStatus {
    ModelVersionId id;
    std::filesystem::path dir;
    State state = State::kAvailable;
    std::string error;  // why it was refused
    uavcr::v1::ModelInfo info;
    absl::Time loaded_at = absl::InfinitePast();
  };

  struct Summary {
    std::optional<VersionStatus> active;
    absl::Time active_since = absl::InfinitePast();
    bool following_latest = true;
    int64_t swaps = 0;
    int64_t refused_loads = 0;
  };

  // `loader` must not be null; `observer` may be null and must outlive the registry.
  ModelRegistry(Options options, std::shared_ptr<const ModelLoader> loader,
                Observer* observer = nullptr);
  ModelRegistry(const ModelRegistry&) = delete;
  ModelRegistry& operator=(const ModelRegistry&) = delete;

  // The servable of the active version, or null when none is. The hot path: one atomic load.
  std::shared_ptr<const ServableModel> Active() const {
    return active_.load(std::memory_order_acquire);
  }

  // The versions complete on disk now (from the source). Registers new ones (reading their
  // metadata), forgets vanished ones and, while following the latest, loads and activates.
  void Sync(const std::vector<ModelVersionPath>& on_disk) ABSL_LOCKS_EXCLUDED(op_mu_, mu_);

  // Loads a known version (retrying a refused one). FailedPrecondition naming the version
  // and the loader's error when it is refused; NotFound for an unknown version.
  absl::StatusOr<VersionStatus> Load(const ModelVersionId& id) ABSL_LOCKS_EXCLUDED(op_mu_, mu_);
  // Registers a version at `dir` (its identity from its metadata) and loads it.
  // AlreadyExists when that identity is known at another directory.
  absl::StatusOr<VersionStatus> LoadDir(const std::filesystem::path& dir)
      ABSL_LOCKS_EXCLUDED(op_mu_, mu_);

  struct Activation {
    VersionStatus active;
    std::optional<VersionStatus> previous;
  };
  // `name` "" = the active model's name (or Options::model_name, or the last name);
  // `version` 0 = the highest version of it, and follow the latest from now on.
  absl::StatusOr<Activation> Activate(std::string_view name, int64_t version)
      ABSL_LOCKS_EXCLUDED(op_mu_, mu_);
  // Re-activates the version active before the current one. FailedPrecondition when there
  // is none.
  absl::StatusOr<Activation> Rollback() ABSL_LOCKS_EXCLUDED(op_mu_, mu_);

  std::vector<VersionStatus> List() const ABSL_LOCKS_EXCLUDED(mu_);
  Summary GetSummary() const ABSL_LOCKS_EXCLUDED(mu_);

 private:
  struct Entry {
    ModelVersionPath path;
    State state = State::kAvailable;
    std::string error;
    uavcr::v1::ModelInfo info;
    std::shared_ptr<const ServableModel> servable;  // set in READY and ACTIVE
    uint64_t load_seq = 0;                          // order of loads, for retiring
    absl::Time loaded_at = absl::InfinitePast();
    bool on_disk = true;
  };
  enum class History { kPush, kPopCurrent };

  // The lifecycle steps run with op_mu_ held and take mu_ themselves around what they read
  // or change (never across a load); ServedNameLocked needs mu_ instead.
  absl::Status LoadLocked(const ModelVersionId& id, bool retry_refused)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(op_mu_) ABSL_LOCKS_EXCLUDED(mu_);
  absl::StatusOr<Activation> ActivateLocked(const ModelVersionId& id, History history)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(op_mu_) ABSL_LOCKS_EXCLUDED(mu_);
  void FollowLatestLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(op_mu_) ABSL_LOCKS_EXCLUDED(mu_);
  void RetireLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(op_mu_) ABSL_LOCKS_EXCLUDED(mu_);
  std::string ServedNameLocked() const ABSL_SHARED_LOCKS_REQUIRED(mu_);
  static VersionStatus StatusOf(const Entry& e);  // of an entry read under mu_

  const Options options_;
  const std::shared_ptr<const ModelLoader> loader_;
  Observer* const observer_;

  // Lock order: op_mu_, then mu_.
  Mutex op_mu_ ABSL_ACQUIRED_BEFORE(mu_);  // serializes lifecycle operations (held
                                                 // across loads)
  mutable Mutex mu_;  // guards the members below; never held across a load
  std::map<ModelVersionId, Entry> entries_ ABSL_GUARDED_BY(mu_);
  // Activations; back() is the active version.
  std::vector<ModelVersionId> history_ ABSL_GUARDED_BY(mu_);
  bool following_latest_ ABSL_GUARDED_BY(mu_) = true;
  // "" = Options::model_name, or the last name.
  std::string followed_name_ ABSL_GUARDED_BY(mu_);
  absl::Time active_since_ ABSL_GUARDED_BY(mu_) = absl::InfinitePast();
  int64_t swaps_ ABSL_GUARDED_BY(mu_) = 0;
  int64_t refused_loads_ ABSL_GUARDED_BY(mu_) = 0;
  uint64_t next_load_seq_ ABSL_GUARDED_BY(mu_) = 1;

  std::atomic<std::shared_ptr<const ServableModel>> active_;
};

}  // namespace uavcr::server

#endif  // UAVCR_SERVER_MODEL_REGISTRY_H_
