// Fuzzes the core pipeline on arbitrary traffic in the validated domain (finite values in
// the ranges the service accepts): detection, conflict graph, compound conflicts and every
// policy. Besides "no crash, no sanitizer report" it checks the contracts of the headers:
// the broad phase returns exactly what the all-pairs reference returns, ComputePair is
// symmetric, LoS pairs are conflicts, compound conflicts partition the edges, and decisions
// cover every UAV with advisories only for cooperative UAVs in conflict.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "core/angles.h"
#include "core/conflict_graph.h"
#include "core/cpa.h"
#include "core/detection.h"
#include "core/dgn_eigen.h"
#include "core/features.h"
#include "core/mvp.h"
#include "core/policy.h"
#include "core/policy_registry.h"
#include "core/traffic.h"
#include "tests/fuzz/fuzz_check.h"

namespace uavcr {
namespace {

constexpr int kMaxUavs = 48;

bool Near(double a, double b) {
  return std::abs(a - b) <= 1e-9 * (1.0 + std::abs(a) + std::abs(b));
}

Traffic MakeTraffic(FuzzedDataProvider& fdp) {
  Traffic traffic;
  traffic.origin = {41.4, 2.15, 0.0};
  // A spread from tens of metres (everyone in conflict) to tens of kilometres (a city).
  const double spread_m = fdp.ConsumeFloatingPointInRange(10.0, 30000.0);
  const int n = fdp.ConsumeIntegralInRange(0, kMaxUavs);
  for (int i = 0; i < n; ++i) {
    if (i > 0 && fdp.ConsumeBool()) {
      // Exact or shifted copies: coincident UAVs and zero relative velocity are edge cases.
      UavState copy = traffic.uavs[fdp.ConsumeIntegralInRange(0, i - 1)];
      copy.id = "u" + std::to_string(i);
      copy.east_m += fdp.ConsumeFloatingPointInRange(-300.0, 300.0) * fdp.ConsumeBool();
      traffic.uavs.push_back(copy);
      continue;
    }
    UavState u;
    u.id = "u" + std::to_string(i);
    u.east_m = fdp.ConsumeFloatingPointInRange(-spread_m, spread_m);
    u.north_m = fdp.ConsumeFloatingPointInRange(-spread_m, spread_m);
    u.alt_m = fdp.ConsumeFloatingPointInRange(0.0, 600.0);
    u.track_deg = fdp.ConsumeFloatingPointInRange(0.0, 359.999999);
    u.speed_mps = fdp.ConsumeFloatingPointInRange(0.0, 100.0);
    u.vertical_speed_mps = fdp.ConsumeFloatingPointInRange(-20.0, 20.0);
    u.intended_track_deg = fdp.ConsumeFloatingPointInRange(0.0, 359.999999);
    u.cooperative = fdp.ConsumeIntegralInRange(0, 3) != 0;  // mostly cooperative
    traffic.uavs.push_back(u);
  }
  return traffic;
}

SeparationParams MakeSeparation(FuzzedDataProvider& fdp) {
  SeparationParams params;
  if (fdp.ConsumeBool()) {  // else the defaults the models are trained for
    params.radius_m = fdp.ConsumeFloatingPointInRange(10.0, 2000.0);
    params.half_height_m = fdp.ConsumeFloatingPointInRange(1.0, 300.0);
    params.lookahead_s = fdp.ConsumeFloatingPointInRange(0.0, 300.0);
  }
  return params;
}

void CheckSameConflicts(const std::vector<Conflict>& got, const std::vector<Conflict>& want) {
  UAVCR_FUZZ_CHECK(got.size() == want.size(), "broad phase %zu conflicts, all pairs %zu",
                   got.size(), want.size());
  for (size_t k = 0; k < got.size(); ++k) {
    const PairGeometry& g = got[k].geometry;
    const PairGeometry& w = want[k].geometry;
    UAVCR_FUZZ_CHECK(got[k].a == want[k].a && got[k].b == want[k].b,
                     "conflict %zu: (%d, %d) vs (%d, %d)", k, got[k].a, got[k].b, want[k].a,
                     want[k].b);
    UAVCR_FUZZ_CHECK(g.t_cpa_s == w.t_cpa_s && g.d_cpa_m == w.d_cpa_m && g.t_in_s == w.t_in_s &&
                         g.t_out_s == w.t_out_s && g.los == w.los && g.nmac == w.nmac,
                     "conflict %zu (%d, %d): broad phase geometry differs", k, got[k].a, got[k].b);
  }
}

void CheckConflictList(const Traffic& traffic, const SeparationParams& params,
                       const std::vector<Conflict>& conflicts) {
  for (size_t k = 0; k < conflicts.size(); ++k) {
    const Conflict& c = conflicts[k];
    UAVCR_FUZZ_CHECK(0 <= c.a && c.a < c.b && c.b < traffic.size(), "conflict %zu: (%d, %d)", k,
                     c.a, c.b);
    if (k > 0) {
      const Conflict& p = conflicts[k - 1];
      UAVCR_FUZZ_CHECK(p.a < c.a || (p.a == c.a && p.b < c.b), "conflicts not sorted at %zu", k);
    }
    const PairGeometry& g = c.geometry;
    UAVCR_FUZZ_CHECK(g.conflict, "listed pair (%d, %d) has conflict=false", c.a, c.b);
    UAVCR_FUZZ_CHECK(std::isfinite(g.t_cpa_s) && std::isfinite(g.d_cpa_m) &&
                         std::isfinite(g.t_in_s) && std::isfinite(g.t_out_s),
                     "pair (%d, %d): non-finite geometry", c.a, c.b);
    UAVCR_FUZZ_CHECK(g.d_cpa_m >= 0.0 && g.d_cpa_m < params.radius_m,
                     "pair (%d, %d): d_cpa=%g outside [0, R=%g)", c.a, c.b, g.d_cpa_m,
                     params.radius_m);
    UAVCR_FUZZ_CHECK(g.t_in_s <= g.t_out_s && g.t_out_s > 0.0 && g.t_in_s < params.lookahead_s,
                     "pair (%d, %d): window [%g, %g] with look-ahead %g", c.a, c.b, g.t_in_s,
                     g.t_out_s, params.lookahead_s);
    const PairGeometry r = ComputePair(traffic.uavs[c.b], traffic.uavs[c.a], params);
    UAVCR_FUZZ_CHECK(r.conflict == g.conflict && r.los == g.los && r.nmac == g.nmac &&
                         Near(r.t_cpa_s, g.t_cpa_s) && Near(r.d_cpa_m, g.d_cpa_m) &&
                         Near(r.t_in_s, g.t_in_s) && Near(r.t_out_s, g.t_out_s),
                     "ComputePair(%d, %d) is not symmetric", c.a, c.b);
  }
}

void CheckCompounds(const ConflictGraph& graph, const std::vector<CompoundConflict>& compounds) {
  std::vector<int> owner(graph.edges().size(), -1);
  for (size_t k = 0; k < compounds.size(); ++k) {
    const CompoundConflict& cc = compounds[k];
    UAVCR_FUZZ_CHECK(!cc.edges.empty() && cc.uavs.size() >= 2, "compound %zu is empty", k);
    UAVCR_FUZZ_CHECK(cc.t_start_s <= cc.t_end_s, "compound %zu: [%g, %g]", k, cc.t_start_s,
                     cc.t_end_s);
    std::set<int> endpoints;
    for (size_t e = 0; e < cc.edges.size(); ++e) {
      const int edge = cc.edges[e];
      UAVCR_FUZZ_CHECK(edge >= 0 && edge < static_cast<int>(owner.size()), "compound %zu: edge %d",
                       k, edge);
      UAVCR_FUZZ_CHECK(e == 0 || cc.edges[e - 1] < edge, "compound %zu: edges not sorted", k);
      UAVCR_FUZZ_CHECK(owner[edge] == -1, "edge %d in compounds %d and %zu", edge, owner[edge], k);
      owner[edge] = static_cast<int>(k);
      endpoints.insert(graph.edges()[edge].a);
      endpoints.insert(graph.edges()[edge].b);
    }
    UAVCR_FUZZ_CHECK(std::vector<int>(endpoints.begin(), endpoints.end()) == cc.uavs,
                     "compound %zu: uavs are not the endpoints of its edges", k);
    if (k > 0) {
      UAVCR_FUZZ_CHECK(compounds[k - 1].uavs.front() <= cc.uavs.front(),
                       "compounds not ordered at %zu", k);
    }
  }
  for (size_t e = 0; e < owner.size(); ++e) {
    UAVCR_FUZZ_CHECK(owner[e] != -1, "edge %zu belongs to no compound conflict", e);
  }
}

void CheckDecision(const Policy& policy, const ConflictGraph& graph, const Traffic& traffic,
                   bool check_mask) {
  const Decision d = policy.Decide(graph, traffic);
  UAVCR_FUZZ_CHECK(static_cast<int>(d.uavs.size()) == traffic.size(), "%s: %zu decisions for %d",
                   policy.Name().c_str(), d.uavs.size(), traffic.size());
  const std::vector<bool> mask = AdvisedMask(graph, traffic);
  for (int i = 0; i < traffic.size(); ++i) {
    const UavDecision& u = d.uavs[i];
    UAVCR_FUZZ_CHECK(std::isfinite(u.target_track_deg), "%s: uav %d target track %g",
                     policy.Name().c_str(), i, u.target_track_deg);
    for (float s : u.scores) {
      UAVCR_FUZZ_CHECK(std::isfinite(s), "%s: uav %d non-finite score", policy.Name().c_str(), i);
    }
    if (check_mask) {
      UAVCR_FUZZ_CHECK(u.advised == mask[i], "%s: uav %d advised=%d, mask says %d",
                       policy.Name().c_str(), i, u.advised, static_cast<int>(mask[i]));
    }
    if (!u.advised) {
      UAVCR_FUZZ_CHECK(u.action == Action::kNone && u.target_track_deg == traffic.uavs[i].track_deg,
                       "%s: unadvised uav %d does not hold its track", policy.Name().c_str(), i);
    }
  }
}

struct Policies {
  std::unique_ptr<Policy> none = PolicyRegistry::Baselines().Make("none", {});
  std::unique_ptr<Policy> mvp = PolicyRegistry::Baselines().Make("mvp", {});
  std::unique_ptr<Policy> mvp_continuous = PolicyRegistry::Baselines().Make("mvp_continuous", {});
  std::shared_ptr<const DgnEigen> relative_net = MakeNet(FeatureSet::kRelative);
  std::shared_ptr<const DgnEigen> paper_net = MakeNet(FeatureSet::kPaper);

  static std::shared_ptr<const DgnEigen> MakeNet(FeatureSet set) {
    DgnConfig config;
    config.obs_dim = FeatureDim(set);
    config.encoder_hidden_dim = 16;
    config.hidden_dim = 16;
    config.heads = 2;
    config.head_dim = 8;
    std::string error;
    std::shared_ptr<const DgnEigen> net =
        DgnEigen::Create(config, RandomDgnTensors(config, 7), &error);
    UAVCR_FUZZ_CHECK(net != nullptr, "DgnEigen::Create: %s", error.c_str());
    return net;
  }
};

}  // namespace
}  // namespace uavcr

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace uavcr;
  static const Policies* policies = new Policies();
  FuzzedDataProvider fdp(data, size);
  const SeparationParams params = MakeSeparation(fdp);
  const Traffic traffic = MakeTraffic(fdp);

  const std::vector<Conflict> conflicts = DetectConflicts(traffic, params);
  CheckSameConflicts(conflicts, DetectAllPairs(traffic, params));
  CheckConflictList(traffic, params, conflicts);
  std::set<std::pair<int, int>> conflict_pairs;
  for (const Conflict& c : conflicts) conflict_pairs.insert({c.a, c.b});
  for (const Conflict& c : DetectLos(traffic, params)) {
    UAVCR_FUZZ_CHECK(c.geometry.los && conflict_pairs.count({c.a, c.b}) == 1,
                     "LoS pair (%d, %d) is not a conflict", c.a, c.b);
  }

  const ConflictGraph graph = BuildConflictGraph(traffic, params);
  CheckSameConflicts(graph.edges(), conflicts);
  size_t in_components = 0;
  for (const std::vector<int>& component : graph.Components()) in_components += component.size();
  UAVCR_FUZZ_CHECK(in_components == graph.ActiveNodes().size(),
                   "components hold %zu nodes, %zu are active", in_components,
                   graph.ActiveNodes().size());
  CheckCompounds(graph, FindCompoundConflicts(graph));

  CheckDecision(*policies->none, graph, traffic, /*check_mask=*/false);
  CheckDecision(*policies->mvp, graph, traffic, /*check_mask=*/true);
  CheckDecision(*policies->mvp_continuous, graph, traffic, /*check_mask=*/true);
  CheckDecision(DgnPolicy(policies->relative_net, FeatureSet::kRelative, params), graph, traffic,
                /*check_mask=*/true);
  CheckDecision(DgnPolicy(policies->paper_net, FeatureSet::kPaper, params), graph, traffic,
                /*check_mask=*/true);
  return 0;
}
