// Fuzzes the service's request path without the network: bytes from the wire are parsed as
// a uavcr.v1.GetAdvisoriesRequest and run through AdvisoryPipeline::Advise (validation,
// local frame and projection, pair budget, conflict graph, compound conflicts, policy,
// response mapping) and, with the same snapshot, Detect. Three servers are fuzzed at once:
// one serving a small DGN model, one with no model and the mvp fallback, one with no model
// and fallback "unavailable". A request either succeeds with a consistent response or fails
// with INVALID_ARGUMENT, RESOURCE_EXHAUSTED or UNAVAILABLE and a message; anything else
// (INTERNAL, a crash, a sanitizer report) is a bug.
#include <google/protobuf/stubs/logging.h>
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <set>
#include <string>

#include "absl/status/status.h"
#include "absl/time/time.h"
#include "server/config.h"
#include "server/model_loader.h"
#include "server/model_registry.h"
#include "server/pipeline.h"
#include "tests/fuzz/fuzz_check.h"
#include "uavcr/v1/advisory_service.pb.h"
#include "model/model_store.h"
#include "model/model_writer.h"
#include "core/features.h"

namespace uavcr::server {
namespace {

namespace fs = std::filesystem;

// The seeds' snapshot times sit near this instant; a fixed clock keeps runs reproducible.
const absl::Time kNow = absl::FromUnixSeconds(1700000000);

struct Fixture {
  std::unique_ptr<ModelRegistry> model_registry;
  std::unique_ptr<ModelRegistry> empty_registry;
  std::unique_ptr<AdvisoryPipeline> with_model;
  std::unique_ptr<AdvisoryPipeline> fallback_mvp;
  std::unique_ptr<AdvisoryPipeline> fallback_unavailable;
};

AdvisoryPipeline::Options PipelineOptions(FallbackPolicy fallback) {
  AdvisoryPipeline::Options options;
  options.fallback = fallback;
  options.clock = [] { return kNow; };
  return options;
}

// A small DGN (relative features, 16 wide) written to a temporary model root and activated.
void ActivateSmallModel(ModelRegistry* registry) {
  std::string tmpl = (fs::temp_directory_path() / "uavcr-fuzz-models-XXXXXX").string();
  UAVCR_FUZZ_CHECK(mkdtemp(tmpl.data()) != nullptr, "mkdtemp failed");
  DgnConfig config;
  config.obs_dim = FeatureDim(FeatureSet::kRelative);
  config.encoder_hidden_dim = 16;
  config.hidden_dim = 16;
  config.heads = 2;
  config.head_dim = 8;
  uavcr::v1::ModelInfo info;
  info.set_name("dgn");
  info.set_version(1);
  *info.mutable_architecture() = model::ArchitectureFromDgnConfig(config);
  info.set_feature_set("relative");
  info.set_radius_m(kSelfSeparationRadiusM);
  info.set_half_height_m(kDefaultHalfHeightM);
  info.set_lookahead_s(kDefaultLookaheadS);
  absl::StatusOr<fs::path> dir = model::WriteModelVersion(tmpl, info, RandomDgnTensors(config, 11));
  UAVCR_FUZZ_CHECK(dir.ok(), "WriteModelVersion: %s", std::string(dir.status().message()).c_str());
  auto loaded = registry->LoadDir(*dir);
  UAVCR_FUZZ_CHECK(loaded.ok(), "LoadDir: %s", std::string(loaded.status().message()).c_str());
  auto active = registry->Activate("dgn", 1);
  UAVCR_FUZZ_CHECK(active.ok(), "Activate: %s", std::string(active.status().message()).c_str());
  fs::remove_all(tmpl);  // the model is in memory now
}

const Fixture& GetFixture() {
  static const Fixture* fixture = [] {
    // Parsing mutated bytes logs every invalid UTF-8 string; the parse result says enough.
    google::protobuf::SetLogHandler(nullptr);
    auto* f = new Fixture();
    auto loader = std::make_shared<DgnModelLoader>();
    f->model_registry = std::make_unique<ModelRegistry>(ModelRegistry::Options{}, loader);
    f->empty_registry = std::make_unique<ModelRegistry>(ModelRegistry::Options{}, loader);
    ActivateSmallModel(f->model_registry.get());
    f->with_model = std::make_unique<AdvisoryPipeline>(PipelineOptions(FallbackPolicy::kMvp),
                                                       f->model_registry.get(), nullptr);
    f->fallback_mvp = std::make_unique<AdvisoryPipeline>(PipelineOptions(FallbackPolicy::kMvp),
                                                         f->empty_registry.get(), nullptr);
    f->fallback_unavailable = std::make_unique<AdvisoryPipeline>(
        PipelineOptions(FallbackPolicy::kUnavailable), f->empty_registry.get(), nullptr);
    return f;
  }();
  return *fixture;
}

void CheckRefusal(const absl::Status& status, const char* where) {
  const absl::StatusCode code = status.code();
  UAVCR_FUZZ_CHECK(code == absl::StatusCode::kInvalidArgument ||
                       code == absl::StatusCode::kResourceExhausted ||
                       code == absl::StatusCode::kUnavailable,
                   "%s: unexpected status %s", where, status.ToString().c_str());
  UAVCR_FUZZ_CHECK(!status.message().empty(), "%s: refusal without a message", where);
}

template <typename Conflicts, typename Compounds>
void CheckGraph(const std::set<std::string>& ids, const Conflicts& conflicts,
                const Compounds& compounds) {
  for (const uavcr::v1::Conflict& c : conflicts) {
    UAVCR_FUZZ_CHECK(ids.count(c.ownship_id()) == 1 && ids.count(c.intruder_id()) == 1 &&
                         c.ownship_id() != c.intruder_id(),
                     "conflict between unknown or equal ids");
    UAVCR_FUZZ_CHECK(std::isfinite(c.t_cpa_s()) && std::isfinite(c.d_cpa_m()) &&
                         c.d_cpa_m() >= 0.0 && c.t_in_s() <= c.t_out_s(),
                     "conflict %s-%s: t_cpa=%g d_cpa=%g window [%g, %g]", c.ownship_id().c_str(),
                     c.intruder_id().c_str(), c.t_cpa_s(), c.d_cpa_m(), c.t_in_s(), c.t_out_s());
  }
  for (const uavcr::v1::CompoundConflict& cc : compounds) {
    UAVCR_FUZZ_CHECK(cc.uav_ids_size() >= 2 && cc.conflict_indices_size() >= 1,
                     "degenerate compound conflict");
    for (int index : cc.conflict_indices()) {
      UAVCR_FUZZ_CHECK(index >= 0 && index < conflicts.size(), "compound index %d of %d", index,
                       conflicts.size());
    }
  }
}

void CheckAdvisories(const uavcr::v1::GetAdvisoriesRequest& request,
                     const uavcr::v1::GetAdvisoriesResponse& response) {
  std::set<std::string> ids;
  for (const uavcr::v1::UavState& u : request.snapshot().uavs()) ids.insert(u.id());
  UAVCR_FUZZ_CHECK(response.request_id() == request.request_id(), "request_id not echoed");
  UAVCR_FUZZ_CHECK(!response.source().policy().empty(), "no decision source");
  std::set<std::string> advised;
  for (const uavcr::v1::Advisory& a : response.advisories()) {
    UAVCR_FUZZ_CHECK(ids.count(a.uav_id()) == 1 && advised.insert(a.uav_id()).second,
                     "advisory for an unknown or repeated id");
    UAVCR_FUZZ_CHECK(a.action() != uavcr::v1::ADVISORY_ACTION_UNSPECIFIED,
                     "advisory without an action");
    UAVCR_FUZZ_CHECK(std::isfinite(a.target_track_deg()) && a.target_track_deg() >= 0.0 &&
                         a.target_track_deg() < 360.0 && std::isfinite(a.delta_track_deg()),
                     "advisory %s: target track %g, delta %g", a.uav_id().c_str(),
                     a.target_track_deg(), a.delta_track_deg());
    for (float s : a.scores()) UAVCR_FUZZ_CHECK(std::isfinite(s), "non-finite score");
    for (int index : a.conflict_indices()) {
      UAVCR_FUZZ_CHECK(index >= 0 && index < response.conflicts_size(),
                       "advisory conflict index %d of %d", index, response.conflicts_size());
    }
  }
  CheckGraph(ids, response.conflicts(), response.compound_conflicts());
}

}  // namespace
}  // namespace uavcr::server

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace uavcr::server;
  uavcr::v1::GetAdvisoriesRequest request;
  if (!request.ParseFromArray(data, static_cast<int>(size))) return 0;
  const Fixture& fixture = GetFixture();
  const auto never_cancelled = [] { return false; };

  for (const AdvisoryPipeline* pipeline :
       {fixture.with_model.get(), fixture.fallback_mvp.get(), fixture.fallback_unavailable.get()}) {
    uavcr::v1::GetAdvisoriesResponse response;
    const absl::Status status = pipeline->Advise(request, never_cancelled, &response);
    if (status.ok()) {
      CheckAdvisories(request, response);
    } else {
      CheckRefusal(status, "Advise");
    }
  }

  uavcr::v1::DetectConflictsRequest detect;
  *detect.mutable_snapshot() = request.snapshot();
  *detect.mutable_options() = request.options();
  uavcr::v1::DetectConflictsResponse detected;
  const absl::Status status = fixture.with_model->Detect(detect, never_cancelled, &detected);
  if (status.ok()) {
    std::set<std::string> ids;
    for (const uavcr::v1::UavState& u : request.snapshot().uavs()) ids.insert(u.id());
    CheckGraph(ids, detected.conflicts(), detected.compound_conflicts());
  } else {
    CheckRefusal(status, "Detect");
  }
  return 0;
}
