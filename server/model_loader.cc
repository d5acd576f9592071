#include "server/model_loader.h"

#include <cmath>
#include <exception>
#include <string>

#include "absl/strings/str_cat.h"
#include "core/conflict_graph.h"
#include "core/traffic.h"
#include "model/model_store.h"

namespace uavcr::server {
namespace {

// Two crossing head-on pairs, scaled to the radius so that every pair is in conflict (the
// diagonal pairs are in LoS): every advised path of a policy runs, whatever the look-ahead.
Traffic WarmUpTraffic(const SeparationParams& separation) {
  const double x = 0.6 * separation.radius_m;
  Traffic t;
  auto add = [&t](const char* id, double e, double n, double track) {
    UavState u;
    u.id = id;
    u.east_m = e;
    u.north_m = n;
    u.alt_m = 100.0;
    u.track_deg = track;
    u.intended_track_deg = track;
    u.speed_mps = 10.0;
    t.uavs.push_back(u);
  };
  add("warmup-w", -x, 0.0, 90.0);
  add("warmup-e", x, 0.0, 270.0);
  add("warmup-s", 0.0, -x, 0.0);
  add("warmup-n", 0.0, x, 180.0);
  return t;
}

absl::Status CheckDecision(const Policy& policy, const Traffic& traffic, const Decision& d,
                           const std::string& what) {
  if (d.uavs.size() != traffic.uavs.size()) {
    return absl::InternalError(absl::StrCat(what, ": policy ", policy.Name(), " returned ",
                                            d.uavs.size(), " decisions for ", traffic.uavs.size(),
                                            " UAVs"));
  }
  for (size_t i = 0; i < d.uavs.size(); ++i) {
    const UavDecision& u = d.uavs[i];
    bool finite = std::isfinite(u.target_track_deg);
    for (const float q : u.scores) finite = finite && std::isfinite(q);
    if (!finite) {
      return absl::InternalError(absl::StrCat(what, ": policy ", policy.Name(),
                                              " gave a non-finite track or score for UAV ", i));
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status WarmUp(const ServableModel& servable) {
  const std::string what = absl::StrCat("warm-up of ", servable.id.ToString());
  const Traffic traffic = WarmUpTraffic(servable.separation);
  try {
    const ConflictGraph graph = BuildConflictGraph(traffic, servable.separation);
    if (graph.edges().empty()) {
      return absl::InternalError(absl::StrCat(what, ": the synthetic snapshot has no conflict"));
    }
    (void)FindCompoundConflicts(graph);
    if (servable.baselines == nullptr) {
      return absl::InternalError(absl::StrCat(what, ": the model's baselines are missing"));
    }
    std::vector<const Policy*> policies = {servable.policy.get(), servable.shielded_policy.get()};
    for (const auto& b : servable.baselines->all()) policies.push_back(b.get());
    for (const auto& b : servable.baselines->all_shielded()) policies.push_back(b.get());
    for (const Policy* p : policies) {
      if (p == nullptr) return absl::InternalError(absl::StrCat(what, ": a policy is missing"));
      if (absl::Status s = CheckDecision(*p, traffic, p->Decide(graph, traffic), what); !s.ok()) {
        return s;
      }
    }
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrCat(what, ": ", e.what()));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::shared_ptr<const ServableModel>> DgnModelLoader::Load(
    const ModelVersionPath& version) const {
  absl::StatusOr<model::LoadedModel> loaded = model::LoadModel(version.dir);
  if (!loaded.ok()) return loaded.status();
  if (loaded->info.name() != version.id.name || loaded->info.version() != version.id.version) {
    return absl::InvalidArgumentError(
        absl::StrCat((version.dir / model::kModelInfoFileName).string(), ": says model \"",
                     loaded->info.name(), "\" version ", loaded->info.version(),
                     " but lies in the directory of ", version.id.ToString()));
  }
  if (loaded->policy == nullptr) {
    return absl::InternalError(
        absl::StrCat(version.dir.string(), ": the model store returned no policy"));
  }
  auto servable = std::make_shared<ServableModel>();
  servable->id = version.id;
  servable->dir = version.dir;
  servable->info = std::move(loaded->info);
  servable->separation = loaded->separation;
  servable->policy = std::move(loaded->policy);
  servable->shielded_policy = MakeShielded(servable->policy);
  servable->baselines = std::make_shared<const BaselinePolicies>(servable->policy->actions());
  if (absl::Status s = WarmUp(*servable); !s.ok()) return s;
  return std::shared_ptr<const ServableModel>(std::move(servable));
}

absl::StatusOr<uavcr::v1::ModelInfo> DgnModelLoader::ReadInfo(
    const ModelVersionPath& version) const {
  return model::ReadModelInfo(version.dir);
}

}  // namespace uavcr::server
