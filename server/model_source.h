// Where model versions appear (the source role of the model lifecycle): a poller of the model
// root that hands the complete versions it finds to the registry every poll interval. A
// version counts only once complete (model/model_store.h: written aside and renamed into
// <root>/<name>/<version>), so a half-written version is never seen. Admin calls also come
// through here (PollNow) so that a version just dropped in is known before it is loaded.
//
// Thread safety: Start/Stop from one thread; PollNow from any thread (serialized with the
// poll thread by the registry).
#ifndef UAVCR_SERVER_MODEL_SOURCE_H_
#define UAVCR_SERVER_MODEL_SOURCE_H_

#include <condition_variable>
#include <filesystem>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "absl/time/time.h"
#include "server/model_registry.h"
#include "server/servable.h"

namespace uavcr::server {

class ModelSource {
 public:
  using ScanFn = std::function<std::vector<ModelVersionPath>(const std::filesystem::path& root)>;

  struct Options {
    std::filesystem::path model_root;  // "" = no models: the source never finds any
    absl::Duration poll_interval = absl::Seconds(2);
    // Called once, on the poll thread, after the first poll has been handed over (the
    // initial model, if any, is active or refused by then).
    std::function<void()> on_first_poll;
  };

  // `registry` must outlive the source. `scan` defaults to the model store's ScanModelRoot.
  ModelSource(Options options, ModelRegistry* registry, ScanFn scan = nullptr);
  ~ModelSource();
  ModelSource(const ModelSource&) = delete;
  ModelSource& operator=(const ModelSource&) = delete;

  // Starts the poll thread; its first poll runs at once.
  void Start();
  // Stops and joins the poll thread (a load in progress finishes first). Idempotent.
  void Stop();
  // One scan handed to the registry, on the calling thread.
  void PollNow();

  const std::filesystem::path& model_root() const { return options_.model_root; }

  // The default scan: complete versions under `root` (empty without the model store).
  static std::vector<ModelVersionPath> ScanModelStore(const std::filesystem::path& root);

 private:
  void Run();

  const Options options_;
  ModelRegistry* const registry_;
  const ScanFn scan_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace uavcr::server

#endif  // UAVCR_SERVER_MODEL_SOURCE_H_
