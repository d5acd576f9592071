// Where model versions appear (the source role of the model lifecycle): a poller of the model
// root that hands the complete versions it finds to the registry every poll interval. A
// version counts only once complete (model/model_store.h: written aside and renamed into
// <root>/<name>/<version>), so a half-written version is never seen. Admin calls also come
// through here (PollNow) so that a version just dropped in is known before it is loaded.
//
// The source also says what it found at the root (RootState), so that the server never falls
// back to its fallback policy unannounced: while the root gives no complete version (missing,
// unreadable, or holding none) it logs `level=warn event=model_root_unusable` at the first
// poll, again when the state or its reason changes, and at most once every
// Options::warn_every while it stays the same; when versions appear after that, one
// `level=info event=model_root_usable`. A root that flaps (usable, then the same problem
// again within warn_every of its warning: a mount that comes and goes) is not a change: it
// warns at most once every warn_every too, and its recovery is announced only after a
// warning, so a flapping root costs two lines a minute, not two a poll. ModelAdmin.GetStatus
// reports root_status().
//
// Thread safety: Start/Stop from one thread; PollNow and root_status() from any thread.
// Polls are serialized (poll_mu_, held across the registry's Sync and so across loads);
// root_status() never waits for one (mu_).
#ifndef UAVCR_SERVER_MODEL_SOURCE_H_
#define UAVCR_SERVER_MODEL_SOURCE_H_

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/time/time.h"
#include "core/mutex.h"
#include "server/clock.h"
#include "server/model_registry.h"
#include "server/servable.h"

namespace uavcr::server {

class ModelSource {
 public:
  // What the last poll found at the model root. kNotPolled until the first poll; after it,
  // any state may follow any other, as the directory changes.
  enum class RootState {
    kNotPolled,
    kNotConfigured,      // no model root (Options::model_root is ""): the fallback only
    kMissing,            // the root does not exist
    kUnreadable,         // not a directory, cannot be listed, or the scan failed
    kNoCompleteVersion,  // readable, but no complete <name>/<version> under it
    kOk,                 // at least one complete version
  };
  static std::string_view RootStateName(RootState state);  // "MISSING", ...

  // One scan of the root: its state, why (in words, for every state but kOk, e.g.
  // "/models does not exist"), and the complete versions found.
  struct Scan {
    RootState state = RootState::kOk;
    std::string reason;
    std::vector<ModelVersionPath> versions;
  };
  using ScanFn = std::function<Scan(const std::filesystem::path& root)>;

  struct RootStatus {
    RootState state = RootState::kNotPolled;
    std::string reason;                       // "" for kOk and kNotPolled
    absl::Time since = absl::InfinitePast();  // first poll that found this state and reason
  };

  struct Options {
    std::filesystem::path model_root;  // "" = no models: the source never finds any
    absl::Duration poll_interval = absl::Seconds(2);
    // Called once, on the poll thread, after the first poll has been handed over (the
    // initial model, if any, is active or refused by then).
    std::function<void()> on_first_poll;
    // Called on the poll thread at every poll with the state it found, before the registry
    // loads from it (the server sets uavcr_model_root_usable from it).
    std::function<void(RootState)> on_root_state;
    // Repeat of an unchanged model_root_unusable warning, at most this often.
    absl::Duration warn_every = absl::Minutes(1);
    // Times RootStatus::since and the warnings (not the poll interval). Null = absl::Now.
    ClockFn clock;
  };

  // `registry` must outlive the source. `scan` defaults to ScanModelStore.
  ModelSource(Options options, ModelRegistry* registry, ScanFn scan = nullptr);
  ~ModelSource();
  ModelSource(const ModelSource&) = delete;
  ModelSource& operator=(const ModelSource&) = delete;

  // Starts the poll thread; its first poll runs at once.
  void Start() ABSL_LOCKS_EXCLUDED(mu_);
  // Stops and joins the poll thread (a load in progress finishes first). Idempotent.
  void Stop() ABSL_LOCKS_EXCLUDED(mu_);
  // One scan handed to the registry, on the calling thread, and its state reported.
  void PollNow() ABSL_LOCKS_EXCLUDED(poll_mu_, mu_);

  const std::filesystem::path& model_root() const { return options_.model_root; }
  RootStatus root_status() const ABSL_LOCKS_EXCLUDED(mu_);

  // The default scan, with the model store: complete versions under `root`, and whether the
  // root is missing, unreadable or holds none. Never throws.
  static Scan ScanModelStore(const std::filesystem::path& root);

 private:
  void Run() ABSL_LOCKS_EXCLUDED(mu_);
  // Records the scan's state (root_status, on_root_state) and returns the one before it.
  RootStatus Record(const Scan& scan) ABSL_EXCLUSIVE_LOCKS_REQUIRED(poll_mu_)
      ABSL_LOCKS_EXCLUDED(mu_);
  // Logs what the operator should know of the scan (see the top), once the registry has it.
  void Log(const Scan& scan, const RootStatus& before) ABSL_EXCLUSIVE_LOCKS_REQUIRED(poll_mu_);

  const Options options_;
  ModelRegistry* const registry_;
  const ScanFn scan_;
  // Lock order: poll_mu_, then mu_.
  Mutex poll_mu_ ABSL_ACQUIRED_BEFORE(mu_);
  // The last warning: when, and of what (a state and reason).
  absl::Time last_warned_ ABSL_GUARDED_BY(poll_mu_) = absl::InfinitePast();
  RootState warned_state_ ABSL_GUARDED_BY(poll_mu_) = RootState::kNotPolled;
  std::string warned_reason_ ABSL_GUARDED_BY(poll_mu_);
  // A warning was logged and no model_root_usable line since.
  bool warned_unusable_ ABSL_GUARDED_BY(poll_mu_) = false;
  mutable Mutex mu_;
  bool stop_ ABSL_GUARDED_BY(mu_) = false;  // the poll thread waits on it
  RootStatus root_status_ ABSL_GUARDED_BY(mu_);
  std::thread thread_;  // Start and Stop only (one thread)
};

}  // namespace uavcr::server

#endif  // UAVCR_SERVER_MODEL_SOURCE_H_
