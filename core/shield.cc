#include "core/shield.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "core/angles.h"
#include "core/detection.h"
#include "core/flight_path.h"
#include "core/shield_plans.h"

namespace uavcr {
namespace {

using shield_internal::Bounds;
using shield_internal::Combine;
using shield_internal::kInf;
using shield_internal::kMaxSamples;
using shield_internal::Outcome;
using shield_internal::PairBounds;
using shield_internal::PlanPassage;
using shield_internal::PlanStore;
using shield_internal::SegMemo;
using shield_internal::SegMemoView;

// 12 turns of 15 deg reach 180 deg: longer plans only come back round.
constexpr int kMaxTurnsLimit = 12;
// Slack on the broad phase's reach, for rounding: each advised UAV's reach carries half of
// kReachSlackM, so a pair of two carries all of it.
constexpr double kReachSlackM = 1.0;

// A joint plan's rank (see the header): compared lexicographically.
struct Key {
  int violations = 0;  // pairs predicted to lose separation (see Outcome)
  double sep_m = 0.0;  // capped minimum separation; larger is better
  int changes = 0;
  double deviation_deg = 0.0;
};

// Separations and deviations are ranked on a grid (1 cm, 0.001 degrees): the service's traffic
// is the client's projected to WGS84 and back, some 1e-8 m off, and an exact comparison would
// let that noise pick between two plans that are equal for any practical purpose (a mirror
// pair of turns, say), so that the service and an in-process evaluation would fly different
// episodes. Rounded to the nearest grid value, not down: deviations are most often sums of
// whole steps (15, 45 degrees), exact multiples of the grid, which flooring would leave on a
// cell boundary for the noise to push either way. Monotone, so a bound that cannot beat the
// best still cannot.
constexpr double kSepGridM = 0.01;
constexpr double kDeviationGridDeg = 0.001;

double OnGrid(double x, double grid) { return std::isfinite(x) ? std::round(x / grid) : x; }

bool Better(const Key& x, const Key& y) {
  if (x.violations != y.violations) return x.violations < y.violations;
  const double xs = OnGrid(x.sep_m, kSepGridM), ys = OnGrid(y.sep_m, kSepGridM);
  if (xs != ys) return xs > ys;
  if (x.changes != y.changes) return x.changes < y.changes;
  return OnGrid(x.deviation_deg, kDeviationGridDeg) < OnGrid(y.deviation_deg, kDeviationGridDeg);
}

Key WorstKey() {
  return Key{std::numeric_limits<int>::max(), -kInf, std::numeric_limits<int>::max(), kInf};
}

void Extend(const Outcome& o, double cap_m, Key* k) {
  k->violations += o.violations;
  k->sep_m = std::min(k->sep_m, std::min(o.min_m, cap_m));
}

// A pair of plans' outcome, filled in as far as a search needs it.
struct Entry {
  enum State : uint8_t { kUnknown, kBounded, kExact };
  Outcome outcome;
  Bounds bounds;
  State state = kUnknown;
};

struct InternalPair {
  int u = 0;  // local indices, u < v
  int v = 0;
  size_t offset = 0;  // entries[offset + pu * plans(v) + pv]
};

// Per-thread scratch, reused across calls; vectors only grow.
struct Scratch {
  // Whole traffic, by traffic index.
  std::vector<bool> involved;
  std::vector<int> near_begin;  // CSR of the broad phase's pairs per advised UAV
  std::vector<int> near;
  std::vector<int> near_fill;
  std::vector<Outcome> near_outcome;      // per near entry: the proposal check's passage
  std::vector<double> near_floor_m;       // per near entry: the straight paths' closest approach
  std::vector<double> drift_m;            // per UAV: how far its plans can leave its straight path
  std::vector<FlightCommand> belief_cmd;  // each UAV's held command as far as this call knows
  std::vector<FlightPathEval> belief_path;  // belief_cmd held from t = 0 (valid: belief_path_ok)
  std::vector<uint8_t> belief_path_ok;
  std::vector<int> belief_plan;   // the same as a plan in `beliefs`, or -1
  std::vector<int> local_of;      // index in the current component's advised list, or -1
  std::vector<double> min_sep_m;  // per UAV, for the report
  PlanStore beliefs;

  // Current component.
  std::vector<int> order;  // components by smallest id
  std::vector<int> members;
  PlanStore plans;
  std::vector<int> plan_begin;  // per local UAV: its plans are plan_begin[u] + [0, plan_count[u])
  std::vector<int> plan_count;
  std::vector<FlightCommand> commands;  // one plan's commands being built
  std::vector<int> discrete_plan;  // per local UAV x (1 + (A - 1) K) discrete plans: local index
  std::vector<uint8_t> changes;    // per plan: first command differs from the proposal
  std::vector<double> deviation_deg;
  std::vector<Action> first_action;
  std::vector<int> prefix_plan;     // per plan: a plan of the same UAV sharing its first commands
  std::vector<int> prefix_len;      // (local index, or -1) and how many
  std::vector<InternalPair> pairs;  // sorted by (v, u)
  std::vector<int> pairs_of_v;      // pairs with v == d are [pairs_of_v[d], pairs_of_v[d + 1])
  std::vector<Entry> entries;
  // Per internal pair, (slots - 1) x its entries: PlanPassage's interval passages. Never
  // cleared: an entry counts only under the current component's stamp.
  std::vector<SegMemo> seg_memo;
  uint32_t seg_stamp = 0;
  std::vector<int> fixed_begin;  // per local UAV: traffic UAVs that are not in the component
  std::vector<int> fixed;
  std::vector<Entry> fixed_entries;  // per plan
  std::vector<int> choice, best_choice, trial;
  std::vector<Key> partial;
};

Scratch& ThreadScratch() {
  thread_local Scratch s;
  return s;
}

// Where a Verify that spreads its clusters over threads prepares, apart from the scratch its
// own thread may then use for a cluster.
Scratch& ThreadPrepared() {
  thread_local Scratch s;
  return s;
}
// Per thread: the parallel call whose prepared state its scratch holds.
uint64_t& ThreadPreparedCall() {
  thread_local uint64_t call = 0;
  return call;
}
std::atomic<uint64_t> next_parallel_call{1};

// `to` as Prepare leaves a scratch for the clusters: what they read of Prepare's results,
// copied (not drift_m, which only Prepare uses); what Prepare only reset, reset.
void CopyPrepared(const Scratch& from, int slots, const ShieldOptions& o, Scratch* to) {
  const size_t n = from.belief_cmd.size();
  to->involved = from.involved;
  to->near_begin = from.near_begin;
  to->near = from.near;
  to->near_outcome.resize(from.near_outcome.size());
  to->near_floor_m = from.near_floor_m;
  to->belief_cmd = from.belief_cmd;
  to->belief_path.resize(n);
  to->belief_path_ok.assign(n, 0);
  to->belief_plan.assign(n, -1);
  to->local_of.assign(n, -1);
  to->min_sep_m.assign(n, kInf);
  to->beliefs.Reset(slots, o.decision_interval_s, o.horizon_s);
}

// The state of `u` without its id (see PlanStore::Fly).
UavState Bare(const UavState& u) {
  UavState b;
  b.east_m = u.east_m;
  b.north_m = u.north_m;
  b.alt_m = u.alt_m;
  b.track_deg = u.track_deg;
  b.speed_mps = u.speed_mps;
  b.vertical_speed_mps = u.vertical_speed_mps;
  b.intended_track_deg = u.intended_track_deg;
  b.cooperative = u.cooperative;
  return b;
}

// Decide's state for one call.
// A pair predicted to pass this close outside the LoS (NMAC) radius counts as losing
// separation. Algorithm 1 sets every intruder on course to enter the puck exactly 15 s in,
// the shield's horizon, so some pairs of a scenario reach exactly the radius exactly at the
// horizon's end; the service's traffic, the client's projected to WGS84 and back, is some
// 1e-8 m off, and rounding alone would say whether such a pass loses separation, so that the
// service and an in-process evaluation would fly different episodes. 1 mm moves that boundary
// clear of the noise, on the safe side for passes (a pair that starts within 1 mm outside
// the radius and closes counts as already in LoS: nothing could have stopped its entry).
constexpr double kLossMarginM = 1e-3;

SeparationParams WithLossMargin(SeparationParams sep) {
  sep.radius_m += kLossMarginM;
  sep.nmac_radius_m += kLossMarginM;
  return sep;
}

class Run {
 public:
  Run(const ShieldOptions& o, const ActionSet& actions, const SeparationParams& sep,
      const Traffic& traffic, Decision& decision, Scratch& s)
      : o_(o),
        actions_(actions),
        sep_(WithLossMargin(sep)),
        traffic_(traffic),
        decision_(decision),
        s_(s) {
    slots_ = o.max_turns;
    // Beyond the cap no pair loses separation: it must lie beyond the widened radius too.
    cap_m_ = std::max(sep.radius_m + o.comfort_margin_m, sep_.radius_m);
    limits_.yaw_rate_deg_per_s = o.yaw_rate_deg_per_s;
    discrete_ = 1 + (actions.size() - 1) * o.max_turns;
  }

  // `mask`, when given, stands in for the proposal (DecideOverlapped): the UAVs it marks are
  // advised, all UAVs hold their tracks until TakeProposal, and each advised UAV's reach is
  // its action set's alone.
  void Prepare(const std::vector<std::vector<int>>& components,
               const std::vector<bool>* mask = nullptr);
  // After a Prepare with a mask: whether `proposal`, UAV i's decision, leaves the prepared
  // state as a Prepare on the proposal itself would have left it (the same advised UAVs, the
  // same reach).
  bool Admits(int i, const UavDecision& proposal) const;
  // Takes the proposal for `component`'s UAVs into the decision and their beliefs. Every
  // component of a cluster, before Component on the first of them.
  void TakeProposal(const std::vector<int>& component, const Decision& proposal);
  void Component(const std::vector<int>& component);
  // Components whose unresolvable verdict this run gave (added to the decision by the caller
  // that owns it, so that runs on several threads do not share a counter).
  int unresolvable() const { return unresolvable_; }
  // Advised UAVs in the traffic (after Prepare).
  int advised() const { return advised_; }
  // Components in the order they are decided in (after Prepare).
  const std::vector<int>& order() const { return s_.order; }
  // After Prepare: the components grouped into clusters that do not interact (no advised UAV
  // of one within reach of an advised UAV of another: the broad phase's pairs), each
  // cluster's components in order(); the clusters largest first (by UAVs), so that a runner
  // handing them out in turn does not start the big ones last.
  std::vector<std::vector<int>> Clusters(const std::vector<std::vector<int>>& components) const;
  int slots() const { return slots_; }

 private:
  bool Advised(int i) const { return decision_.uavs[i].advised && traffic_.uavs[i].cooperative; }
  // What UAV i flies under its decision (see the header's prediction).
  FlightCommand DecisionCommand(int i) const {
    const UavState& u = traffic_.uavs[i];
    const UavDecision& d = decision_.uavs[i];
    if (!Advised(i)) return {u.track_deg, u.speed_mps, std::nullopt};
    return {d.target_track_deg, d.target_speed_mps.value_or(u.speed_mps),
            d.target_vertical_speed_mps};
  }
  int Plan(int u, int pu);
  // Interval passages kept per entry of an internal pair (Scratch::seg_memo).
  size_t MemoStride() const { return static_cast<size_t>(std::max(slots_ - 1, 1)); }
  // How far UAV i's belief can take it from the straight path of its current state over the
  // horizon: its velocity differs from the straight one by at most s theta + |dv| (s its
  // largest speed, theta the track change in radians, dv the speed change). Looser than
  // Prepare's 2 sin(theta / 2), but it is asked for every pair checked, and needs no sine.
  double Drift(int i) const {
    const UavState& u = traffic_.uavs[i];
    const FlightCommand& c = s_.belief_cmd[i];
    const double theta_rad = std::abs(AngleDiffDeg(c.track_deg, u.track_deg)) * kDegToRad;
    const double dv = std::abs(c.speed_mps - u.speed_mps);
    return (std::max(c.speed_mps, u.speed_mps) * theta_rad + dv) * o_.horizon_s;
  }
  // The reach of advised UAV i's plans beyond its straight path (see Prepare), with the
  // proposal's track change (as 2 sin(theta / 2)) and speed change.
  double Reach(int i, double proposal_chord, double proposal_dv) const;
  // Decision d's track change for UAV i as 2 sin(theta / 2), and its speed change; a step
  // the set's first decision covers counts as none.
  std::pair<double, double> Step(int i, const UavDecision& d) const;
  const FlightPathEval& BeliefPath(int i);
  int BeliefPlan(int i);
  bool CheckProposal();
  void BuildPlans();
  void BuildTables();
  Entry& PairEntry(const InternalPair& p, int pu, int pv);
  const Outcome& Exact(const InternalPair& p, int pu, int pv);
  Entry& FixedEntry(int u, int pu);
  const Outcome& FixedExact(int u, int pu);
  bool Add(Entry& e, int kind, const InternalPair* p, int u, int pu, int pv, Key* k);
  bool Evaluate(const std::vector<int>& joint, Key* k);
  void Seed(bool uniform);
  void Exhaustive();
  void Bounded();
  void Send();

  const ShieldOptions& o_;
  const ActionSet& actions_;
  FlightLimits limits_;
  int discrete_ = 1;            // discrete plans per UAV: hold, then K of each other action
  const SeparationParams sep_;  // the graph's, radii widened by kLossMarginM
  const Traffic& traffic_;
  Decision& decision_;
  Scratch& s_;
  int slots_ = 1;
  double cap_m_ = 0.0;
  int n_ = 0;  // advised UAVs in the component
  Key best_key_;
  int unresolvable_ = 0;
  int advised_ = 0;
  // Per decision interval j (the last, j = max_turns, lasting to the horizon): its length
  // within the horizon and the discrete plans' 2 sin(theta / 2) (set by Prepare).
  double length_s_[kMaxTurnsLimit + 1] = {};
  double chord_[kMaxTurnsLimit + 1] = {};
};

void Run::Prepare(const std::vector<std::vector<int>>& components, const std::vector<bool>* mask) {
  const int n = traffic_.size();
  s_.involved.assign(n, false);
  s_.belief_cmd.resize(n);
  s_.belief_path.resize(n);
  s_.belief_path_ok.assign(n, 0);
  s_.belief_plan.assign(n, -1);
  s_.local_of.assign(n, -1);
  s_.min_sep_m.assign(n, kInf);
  s_.beliefs.Reset(slots_, o_.decision_interval_s, o_.horizon_s);
  const int turns = o_.max_turns;
  for (int j = 0; j <= turns; ++j) {
    const double from = j * o_.decision_interval_s;
    const double to =
        j < turns ? std::min(from + o_.decision_interval_s, o_.horizon_s) : o_.horizon_s;
    length_s_[j] = std::max(0.0, to - from);
    const double theta_deg =
        std::min(180.0, actions_.max_track_change_deg() * std::min(j + 1, turns));
    chord_[j] = 2.0 * std::sin(0.5 * theta_deg * kDegToRad);
  }
  s_.drift_m.assign(n, 0.0);
  for (int i = 0; i < n; ++i) {
    const UavState& u = traffic_.uavs[i];
    const bool advised = mask != nullptr ? (*mask)[i] && u.cooperative : Advised(i);
    s_.belief_cmd[i] = mask != nullptr ? FlightCommand{u.track_deg, u.speed_mps, std::nullopt}
                                       : DecisionCommand(i);
    if (!advised) continue;
    s_.involved[i] = true;
    ++advised_;
    // Every action of the set stays within its first decision's reach, so that reach
    // stands for a proposal not yet made (Admits checks it once the proposal is there).
    const auto [chord, dv] =
        mask != nullptr ? std::pair<double, double>{0.0, 0.0} : Step(i, decision_.uavs[i]);
    s_.drift_m[i] = Reach(i, chord, dv);
  }
  // A UAV's plans drift at most drift_m from its straight path and every other UAV holds its
  // belief, which is a plan of its own (or its straight path, unadvised), so a pair whose
  // straight paths stay beyond cap + both drifts can neither lose separation nor change the
  // (capped) ranking: the broad phase with that reach per pair finds every pair that matters.
  // A moving UAV and a fixed one need only the moving one's drift.
  SeparationParams reach = sep_;
  reach.radius_m = cap_m_;
  reach.lookahead_s = o_.horizon_s;
  // Vertical plans may close a vertical gap at up to twice the largest commanded rate.
  if (actions_.commands_vertical()) {
    double rate = 0.0;
    for (const ActionSpec& a : actions_.specs())
      rate = std::max(rate, std::abs(a.vertical_speed_mps));
    reach.half_height_m += 2.0 * rate * o_.horizon_s + kReachSlackM;
  }
  const std::vector<Conflict> near =
      DetectConflictsInvolving(traffic_, s_.involved, s_.drift_m, reach);
  s_.near_begin.assign(n + 1, 0);
  for (const Conflict& c : near) {
    if (s_.involved[c.a]) ++s_.near_begin[c.a + 1];
    if (s_.involved[c.b]) ++s_.near_begin[c.b + 1];
  }
  for (int i = 0; i < n; ++i) s_.near_begin[i + 1] += s_.near_begin[i];
  s_.near.resize(s_.near_begin[n]);
  s_.near_outcome.resize(s_.near_begin[n]);
  s_.near_floor_m.resize(s_.near_begin[n]);
  s_.near_fill.assign(s_.near_begin.begin(), s_.near_begin.end() - 1);
  for (const Conflict& c : near) {
    // d_cpa is the straight paths' closest approach over all time (its relative-speed floor
    // and rounding can overstate it by far less than the slack).
    const double floor_m = c.geometry.d_cpa_m - kReachSlackM;
    if (s_.involved[c.a]) {
      s_.near_floor_m[s_.near_fill[c.a]] = floor_m;
      s_.near[s_.near_fill[c.a]++] = c.b;
    }
    if (s_.involved[c.b]) {
      s_.near_floor_m[s_.near_fill[c.b]] = floor_m;
      s_.near[s_.near_fill[c.b]++] = c.a;
    }
  }

  // Components by their smallest UAV id (ties: smallest index), so the outcome does not hang
  // on the order of the traffic.
  const auto min_id = [&](int c) -> const std::string& {
    const std::vector<int>& m = components[c];
    int best = m.front();
    for (int i : m) {
      if (traffic_.uavs[i].id < traffic_.uavs[best].id) best = i;
    }
    return traffic_.uavs[best].id;
  };
  s_.order.resize(components.size());
  for (size_t c = 0; c < components.size(); ++c) s_.order[c] = static_cast<int>(c);
  std::sort(s_.order.begin(), s_.order.end(), [&](int x, int y) {
    const std::string& a = min_id(x);
    const std::string& b = min_id(y);
    if (a != b) return a < b;
    return components[x].front() < components[y].front();
  });
}

// The track of any plan of an advised UAV stays within theta(t) of its current track: the
// proposal's change, or during decision interval j the set's largest turn j + 1 times (at
// most max_turns times), never more than 180 deg. Its velocity then differs from the straight
// one by at most 2 v sin(theta(t) / 2), plus |speed - v| for a speed change: the proposal's,
// or j + 1 of the set's largest speed steps, never beyond the UAV's headroom to the advised
// speed limits (AdvisedSpeedMps). So its path drifts from the straight one by at most the
// integral of that over the horizon.
double Run::Reach(int i, double proposal_chord, double proposal_dv) const {
  const UavState& u = traffic_.uavs[i];
  const int turns = o_.max_turns;
  const double headroom =
      std::max({0.0, kMaxSpeedMps - u.speed_mps, u.speed_mps - kMinAdvisedSpeedMps});
  double turning_s = 0.0;   // the integral of 2 sin(theta(t) / 2)
  double speeding_m = 0.0;  // the integral of |speed - v|
  for (int j = 0; j <= turns; ++j) {
    turning_s += std::max(chord_[j], proposal_chord) * length_s_[j];
    const double step_dv =
        std::min(headroom, actions_.max_speed_change_mps() * std::min(j + 1, turns));
    speeding_m += std::max(proposal_dv, step_dv) * length_s_[j];
  }
  const double d = u.speed_mps * turning_s + speeding_m;
  // A non-finite drift gets no extra reach: it comes from non-finite kinematics, which never
  // conflict (core/detection.h), or from a speed so large that the bound overflows, which
  // the service's validation and the simulator's speed range keep out.
  return std::isfinite(d) ? d + 0.5 * kReachSlackM + o_.extra_reach_m : 0.0;
}

std::pair<double, double> Run::Step(int i, const UavDecision& d) const {
  const UavState& u = traffic_.uavs[i];
  double deg = std::min(180.0, std::abs(AngleDiffDeg(d.target_track_deg, u.track_deg)));
  double dv = std::abs(d.target_speed_mps.value_or(u.speed_mps) - u.speed_mps);
  // Within rounding of the set's first step, a proposal is that step: its target track is a
  // wrapped sum some ulps off the plans' own, a difference kReachSlackM absorbs. So no
  // discrete proposal widens a reach, which lets DecideOverlapped form the clusters first.
  constexpr double kTol = 1e-6;
  if (deg <= actions_.max_track_change_deg() + kTol) deg = 0.0;
  const double headroom =
      std::max({0.0, kMaxSpeedMps - u.speed_mps, u.speed_mps - kMinAdvisedSpeedMps});
  if (dv <= std::min(headroom, actions_.max_speed_change_mps()) + kTol) dv = 0.0;
  return {2.0 * std::sin(0.5 * deg * kDegToRad), dv};
}

bool Run::Admits(int i, const UavDecision& proposal) const {
  const UavState& u = traffic_.uavs[i];
  const bool advised = proposal.advised && u.cooperative;
  if (advised != s_.involved[i]) return false;
  if (!advised) return true;
  const auto [chord, dv] = Step(i, proposal);
  return Reach(i, chord, dv) == s_.drift_m[i];
}

void Run::TakeProposal(const std::vector<int>& component, const Decision& proposal) {
  for (int i : component) {
    decision_.uavs[i] = proposal.uavs[i];
    s_.belief_cmd[i] = DecisionCommand(i);
  }
}

std::vector<std::vector<int>> Run::Clusters(const std::vector<std::vector<int>>& components) const {
  std::vector<int> component_of(traffic_.uavs.size(), -1);
  for (size_t c = 0; c < components.size(); ++c) {
    for (int i : components[c]) component_of[i] = static_cast<int>(c);
  }
  // Union-find over the components.
  std::vector<int> parent(components.size());
  for (size_t c = 0; c < parent.size(); ++c) parent[c] = static_cast<int>(c);
  const auto root = [&parent](int c) {
    while (parent[c] != c) c = parent[c] = parent[parent[c]];
    return c;
  };
  for (int i = 0; i < traffic_.size(); ++i) {
    // An advised UAV outside every component (a policy may advise one) is never decided.
    if (!s_.involved[i] || component_of[i] < 0) continue;
    for (int k = s_.near_begin[i]; k < s_.near_begin[i + 1]; ++k) {
      const int w = s_.near[k];
      if (!s_.involved[w] || component_of[w] < 0) continue;
      const int a = root(component_of[i]);
      const int b = root(component_of[w]);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  }
  std::vector<int> cluster_of(components.size(), -1);
  std::vector<std::vector<int>> clusters;
  std::vector<int> weight;
  for (int c : s_.order) {
    int& k = cluster_of[root(c)];
    if (k < 0) {
      k = static_cast<int>(clusters.size());
      clusters.emplace_back();
      weight.push_back(0);
    }
    clusters[k].push_back(c);
    weight[k] += static_cast<int>(components[c].size());
  }
  std::vector<int> by_weight(clusters.size());
  for (size_t k = 0; k < by_weight.size(); ++k) by_weight[k] = static_cast<int>(k);
  std::stable_sort(by_weight.begin(), by_weight.end(),
                   [&weight](int x, int y) { return weight[x] > weight[y]; });
  std::vector<std::vector<int>> out;
  out.reserve(clusters.size());
  for (int k : by_weight) out.push_back(std::move(clusters[k]));
  return out;
}

const FlightPathEval& Run::BeliefPath(int i) {
  if (!s_.belief_path_ok[i]) {
    s_.belief_path[i] =
        FlightPathEval(PlanFlight(traffic_.uavs[i], s_.belief_cmd[i], limits_, o_.horizon_s));
    s_.belief_path_ok[i] = 1;
  }
  return s_.belief_path[i];
}

int Run::BeliefPlan(int i) {
  if (s_.belief_plan[i] >= 0) return s_.belief_plan[i];
  PlanStore& b = s_.beliefs;
  const int p = b.Add();
  std::fill(b.cmd(p), b.cmd(p) + slots_, s_.belief_cmd[i]);
  b.Fly(p, Bare(traffic_.uavs[i]), limits_);
  s_.belief_plan[i] = p;
  return p;
}

// The proposal against every belief, one PassPair per pair (both hold one command from
// t = 0); true when no pair is predicted to lose separation (see Outcome). Records each
// advised UAV's minimum, and each pair's passage for the search (the proposal is plan 0).
bool Run::CheckProposal() {
  bool violation = false;
  for (int u = 0; u < n_; ++u) {
    const int i = s_.members[u];
    for (int k = s_.near_begin[i]; k < s_.near_begin[i + 1]; ++k) {
      const int w = s_.near[k];
      // Pairs inside the component once, from their lower local index.
      if (s_.local_of[w] >= 0 && s_.local_of[w] < u) continue;
      Outcome& o = s_.near_outcome[k];
      o = Outcome{};
      // A pair whose beliefs cannot come within the cap is not flown (see PlanPassage).
      const double floor_m = s_.near_floor_m[k] - Drift(i) - Drift(w);
      if (floor_m >= cap_m_) {
        o.min_m = floor_m;
      } else {
        Merge(PassPair(BeliefPath(i), BeliefPath(w), sep_, cap_m_), &o);
      }
      violation = violation || o.violations > 0;
      s_.min_sep_m[i] = std::min(s_.min_sep_m[i], o.min_m);
      if (s_.local_of[w] >= 0) s_.min_sep_m[w] = std::min(s_.min_sep_m[w], o.min_m);
    }
  }
  return !violation;
}

// Each UAV's plans in enumeration order: the proposal, the discrete plans whose first command
// is the proposal's (no change), then the other discrete plans, each group in the order hold,
// then k = 1..K of each other action of the set in set order (paper: L1, R1, L2, R2, ...).
// Plans equal to the proposal are merged into it.
void Run::BuildPlans() {
  const int discrete = discrete_;
  const int others = actions_.size() - 1;
  PlanStore& st = s_.plans;
  st.Reset(slots_, o_.decision_interval_s, o_.horizon_s);
  s_.plan_begin.resize(n_);
  s_.plan_count.resize(n_);
  s_.discrete_plan.resize(static_cast<size_t>(n_) * discrete);
  s_.changes.clear();
  s_.deviation_deg.clear();
  s_.first_action.clear();
  s_.prefix_plan.clear();
  s_.prefix_len.clear();
  s_.commands.resize(slots_);
  FlightCommand* c = s_.commands.data();
  const int none = ActionIndex(Action::kNone);
  const std::optional<double> level = actions_.commands_vertical()
                                          ? std::optional<double>(actions_[none].vertical_speed_mps)
                                          : std::nullopt;
  for (int u = 0; u < n_; ++u) {
    const int i = s_.members[u];
    const UavState& uav = traffic_.uavs[i];
    const UavDecision& proposal = decision_.uavs[i];
    const FlightCommand proposed = DecisionCommand(i);
    s_.plan_begin[u] = st.size();
    s_.plan_count[u] = 0;
    // `parent`: the plan (local index) of k - 1 decisions of the same action, or -1.
    const auto add = [&](Action first, int parent) {
      const int p = st.Add();
      std::copy(c, c + slots_, st.cmd(p));
      s_.changes.push_back(c[0] != proposed ? 1 : 0);
      s_.deviation_deg.push_back(
          std::abs(AngleDiffDeg(c[slots_ - 1].track_deg, uav.intended_track_deg)));
      s_.first_action.push_back(first);
      // The longer common prefix of the parent's and the proposal's (plan 0's).
      int best = -1, best_len = 0;
      for (int q : {parent, s_.plan_count[u] > 0 ? 0 : -1}) {
        if (q < 0) continue;
        const FlightCommand* qc = st.cmd(s_.plan_begin[u] + q);
        int len = 0;
        while (len < slots_ && qc[len] == c[len]) ++len;
        if (len > best_len) {
          best = q;
          best_len = len;
        }
      }
      s_.prefix_plan.push_back(best);
      s_.prefix_len.push_back(best_len);
      return s_.plan_count[u]++;
    };
    std::fill(c, c + slots_, proposed);
    add(proposal.action, -1);
    // Discrete plan q: hold (q = 0), then q = (k - 1) (A - 1) + r: k decisions of the r-th
    // action other than NONE, then NONE.
    for (int pass = 0; pass < 2; ++pass) {
      for (int q = 0; q < discrete; ++q) {
        const int k = q == 0 ? 0 : (q - 1) / others + 1;
        const int r = q == 0 ? 0 : (q - 1) % others;
        const int a = q == 0 ? none : (r < none ? r : r + 1);
        const ActionSpec& spec = actions_[a];
        bool same = true;
        double speed = uav.speed_mps;
        for (int j = 0; j < slots_; ++j) {
          const bool acting = j < k;
          if (acting) speed = AdvisedSpeedMps(speed, spec.speed_change_mps);
          c[j].track_deg = WrapDeg360(uav.track_deg + spec.track_change_deg * std::min(j + 1, k));
          c[j].speed_mps = speed;
          c[j].vertical_speed_mps =
              acting && level ? std::optional<double>(spec.vertical_speed_mps) : level;
          same = same && c[j] == proposed;
        }
        const bool unchanged_first = c[0] == proposed;
        if (unchanged_first != (pass == 0)) continue;
        const int parent =
            k >= 2 ? s_.discrete_plan[static_cast<size_t>(u) * discrete + q - others] : -1;
        // A speed step clamped at the UAV's speed limit flies what an earlier plan flies
        // (the k - 1 steps of the same action, or hold): merged into it, so the search meets
        // one flight once. Every predicted figure stays as it was; the advisory names the
        // earlier plan's action (hold's NONE, not a FASTER that changes nothing).
        int twin = same ? 0 : -1;
        for (int p = 1; twin < 0 && p < s_.plan_count[u]; ++p) {
          if (std::equal(c, c + slots_, st.cmd(s_.plan_begin[u] + p))) twin = p;
        }
        s_.discrete_plan[static_cast<size_t>(u) * discrete + q] =
            twin >= 0 ? twin : add(static_cast<Action>(a), parent);
      }
    }
  }
}

void Run::BuildTables() {
  s_.pairs.clear();
  s_.fixed.clear();
  s_.fixed_begin.resize(n_ + 1);
  for (int u = 0; u < n_; ++u) {
    const int i = s_.members[u];
    s_.fixed_begin[u] = static_cast<int>(s_.fixed.size());
    for (int k = s_.near_begin[i]; k < s_.near_begin[i + 1]; ++k) {
      const int w = s_.near[k];
      const int v = s_.local_of[w];
      if (v < 0) {
        s_.fixed.push_back(w);
      } else if (v > u) {
        s_.pairs.push_back({u, v, static_cast<size_t>(k)});  // offset set below
      }
    }
  }
  s_.fixed_begin[n_] = static_cast<int>(s_.fixed.size());
  // Flown now, so that the search itself never grows the belief store.
  for (int w : s_.fixed) BeliefPlan(w);
  std::stable_sort(s_.pairs.begin(), s_.pairs.end(),
                   [](const InternalPair& x, const InternalPair& y) {
                     return x.v != y.v ? x.v < y.v : x.u < y.u;
                   });
  s_.pairs_of_v.assign(n_ + 1, 0);
  size_t entries = 0;
  for (const InternalPair& p : s_.pairs) {
    entries += static_cast<size_t>(s_.plan_count[p.u]) * s_.plan_count[p.v];
  }
  s_.entries.assign(entries, Entry{});
  const size_t memo_size = entries * MemoStride();
  if (s_.seg_memo.size() < memo_size) s_.seg_memo.resize(memo_size);
  if (++s_.seg_stamp == 0) {
    // After 2^32 components: old stamps could match again.
    std::fill(s_.seg_memo.begin(), s_.seg_memo.end(), SegMemo{});
    s_.seg_stamp = 1;
  }
  s_.fixed_entries.assign(s_.plans.size(), Entry{});
  // The proposal's passages are known from the check: plan 0 of every UAV flies the same path
  // as its belief, bit for bit.
  entries = 0;
  for (InternalPair& p : s_.pairs) {
    const size_t near_index = p.offset;
    p.offset = entries;
    entries += static_cast<size_t>(s_.plan_count[p.u]) * s_.plan_count[p.v];
    ++s_.pairs_of_v[p.v + 1];
    Entry& e = s_.entries[p.offset];
    e.outcome = s_.near_outcome[near_index];
    e.state = Entry::kExact;
  }
  for (int d = 0; d < n_; ++d) s_.pairs_of_v[d + 1] += s_.pairs_of_v[d];
  for (int u = 0; u < n_; ++u) {
    const int i = s_.members[u];
    Entry& e = s_.fixed_entries[s_.plan_begin[u]];
    for (int k = s_.near_begin[i]; k < s_.near_begin[i + 1]; ++k) {
      if (s_.local_of[s_.near[k]] < 0) Combine(s_.near_outcome[k], &e.outcome);
    }
    e.state = Entry::kExact;
  }
}

// Plan pu of local UAV u, flown on first use: a search that cuts a plan by its changes and
// deviation alone never pays for its flight.
int Run::Plan(int u, int pu) {
  const int g = s_.plan_begin[u] + pu;
  if (!s_.plans.flown(g)) {
    const int from = s_.prefix_plan[g];
    s_.plans.Fly(g, Bare(traffic_.uavs[s_.members[u]]), limits_,
                 from < 0 ? -1 : s_.plan_begin[u] + from, s_.prefix_len[g]);
  }
  return g;
}

Entry& Run::PairEntry(const InternalPair& p, int pu, int pv) {
  Entry& e = s_.entries[p.offset + static_cast<size_t>(pu) * s_.plan_count[p.v] + pv];
  if (e.state == Entry::kUnknown) {
    const int a = Plan(p.u, pu), b = Plan(p.v, pv);
    const double gap = s_.plans.BoxGap(a, s_.plans, b);
    if (gap >= cap_m_) {
      e.bounds = Bounds{gap, kInf, 0};
    } else {
      e.bounds = PairBounds(s_.plans, a, s_.plans, b, sep_);
    }
    e.state = Entry::kBounded;
  }
  return e;
}

const Outcome& Run::Exact(const InternalPair& p, int pu, int pv) {
  Entry& e = PairEntry(p, pu, pv);
  if (e.state != Entry::kExact) {
    const SegMemoView memo{.table = &s_.seg_memo[p.offset * MemoStride()],
                           .plans_a = s_.plan_count[p.u],
                           .plans_b = s_.plan_count[p.v],
                           .first_a = s_.plan_begin[p.u],
                           .first_b = s_.plan_begin[p.v],
                           .stamp = s_.seg_stamp};
    e.outcome = PlanPassage(s_.plans, Plan(p.u, pu), s_.plans, Plan(p.v, pv), sep_, cap_m_,
                            o_.share_intervals ? &memo : nullptr);
    e.state = Entry::kExact;
  }
  return e.outcome;
}

// The plan against all traffic outside the component, as one entry: bounds over those UAVs,
// exact below the cap (pairs bounded beyond it are not flown).
Entry& Run::FixedEntry(int u, int pu) {
  Entry& e = s_.fixed_entries[s_.plan_begin[u] + pu];
  if (e.state == Entry::kUnknown) {
    const int g = Plan(u, pu);
    for (int k = s_.fixed_begin[u]; k < s_.fixed_begin[u + 1]; ++k) {
      const int w = BeliefPlan(s_.fixed[k]);
      // Boxes apart by the cap: as good as any bound for the search (see Add).
      const double gap = s_.plans.BoxGap(g, s_.beliefs, w);
      if (gap >= cap_m_) {
        e.bounds.lower_m = std::min(e.bounds.lower_m, gap);
        continue;
      }
      const Bounds b = PairBounds(s_.plans, g, s_.beliefs, w, sep_);
      e.bounds.lower_m = std::min(e.bounds.lower_m, b.lower_m);
      e.bounds.upper_m = std::min(e.bounds.upper_m, b.upper_m);
      e.bounds.certain_violations += b.certain_violations;
    }
    e.state = Entry::kBounded;
  }
  return e;
}

const Outcome& Run::FixedExact(int u, int pu) {
  Entry& e = FixedEntry(u, pu);
  if (e.state != Entry::kExact) {
    const int g = s_.plan_begin[u] + pu;
    Outcome o;
    for (int k = s_.fixed_begin[u]; k < s_.fixed_begin[u + 1]; ++k) {
      const int w = BeliefPlan(s_.fixed[k]);
      if (s_.plans.BoxGap(g, s_.beliefs, w) >= cap_m_) continue;
      if (PairBounds(s_.plans, g, s_.beliefs, w, sep_).lower_m >= cap_m_) continue;
      Combine(PlanPassage(s_.plans, g, s_.beliefs, w, sep_, cap_m_), &o);
    }
    e.outcome = o;
    e.state = Entry::kExact;
  }
  return e.outcome;
}

// Adds an entry (kind 0: pair p with plans pu, pv; kind 1: UAV u's plan pu against the fixed
// traffic) to the partial key *k. Returns false when the candidate can no longer beat
// best_key_; *k is then incomplete. The exact outcome is computed only when the bounds
// cannot decide:
//   - lower bound >= max(k's separation, R): no violation, and *k does not change;
//   - with the certain violations added, k has more than best, or as many and the upper
//     bound lies in a lower cell of the separation grid than best's separation (Better's
//     ranking: a separation below best's but in its cell may still win on the criteria
//     after it): the candidate loses to best whatever else happens.
bool Run::Add(Entry& e, int kind, const InternalPair* p, int u, int pu, int pv, Key* k) {
  if (e.state != Entry::kExact) {
    const Bounds& b = e.bounds;
    if (b.lower_m >= std::max(k->sep_m, sep_.radius_m)) return true;
    const int at_least = k->violations + b.certain_violations;
    if (at_least > best_key_.violations) return false;
    if (at_least == best_key_.violations &&
        OnGrid(b.upper_m, kSepGridM) < OnGrid(best_key_.sep_m, kSepGridM)) {
      return false;
    }
  }
  Extend(kind == 0 ? Exact(*p, pu, pv) : FixedExact(u, pu), cap_m_, k);
  return Better(*k, best_key_);
}

// The key of a complete joint plan into *k; false (and *k incomplete) when it cannot beat
// best_key_.
bool Run::Evaluate(const std::vector<int>& joint, Key* k) {
  *k = Key{0, cap_m_, 0, 0.0};
  for (int u = 0; u < n_; ++u) {
    const int g = s_.plan_begin[u] + joint[u];
    k->changes += s_.changes[g];
    k->deviation_deg += s_.deviation_deg[g];
  }
  if (!Better(*k, best_key_)) return false;
  // The component's own pairs first: they are the ones in conflict, so a losing candidate
  // is most often cut there, before its flights against the traffic around are looked at.
  for (const InternalPair& p : s_.pairs) {
    if (!Add(PairEntry(p, joint[p.u], joint[p.v]), 0, &p, 0, joint[p.u], joint[p.v], k)) {
      return false;
    }
  }
  for (int u = 0; u < n_; ++u) {
    if (!Add(FixedEntry(u, joint[u]), 1, nullptr, u, joint[u], 0, k)) return false;
  }
  return true;
}

// The first incumbents: the proposal (its passages are known from the check); with `uniform`,
// then every UAV on the same discrete plan (hold, all L1, all R1, ...), which often resolves a
// compound conflict at once (a roundabout), so the search starts from a strong incumbent.
void Run::Seed(bool uniform) {
  const int discrete = discrete_;
  best_key_ = WorstKey();
  s_.best_choice.assign(n_, 0);
  s_.trial.assign(n_, 0);
  Key k;
  if (Evaluate(s_.trial, &k)) best_key_ = k;
  for (int q = 0; q < discrete && uniform; ++q) {
    for (int u = 0; u < n_; ++u) {
      s_.trial[u] = s_.discrete_plan[static_cast<size_t>(u) * discrete + q];
    }
    if (Evaluate(s_.trial, &k)) {
      best_key_ = k;
      s_.best_choice = s_.trial;
    }
  }
}

// Depth-first over the UAVs in id order, from the seeds' incumbent; partial[d] is the key of
// UAVs [0, d). Adding a UAV can only add violations, lower the minimum, add changes and
// deviation, so a partial key that does not beat the incumbent cannot lead to a joint plan
// that does. The seeds cost little more than they save: the search meets them anyway.
void Run::Exhaustive() {
  Seed(true);
  s_.choice.assign(n_, -1);
  s_.partial.resize(n_ + 1);
  s_.partial[0] = Key{0, cap_m_, 0, 0.0};
  int d = 0;
  while (true) {
    if (++s_.choice[d] >= s_.plan_count[d]) {
      s_.choice[d] = -1;
      if (d == 0) break;
      --d;
      continue;
    }
    const int pd = s_.choice[d];
    const int g = s_.plan_begin[d] + pd;
    Key k = s_.partial[d];
    k.changes += s_.changes[g];
    k.deviation_deg += s_.deviation_deg[g];
    if (!Better(k, best_key_) || !Add(FixedEntry(d, pd), 1, nullptr, d, pd, 0, &k)) continue;
    bool alive = true;
    for (int q = s_.pairs_of_v[d]; q < s_.pairs_of_v[d + 1] && alive; ++q) {
      const InternalPair& p = s_.pairs[q];
      alive = Add(PairEntry(p, s_.choice[p.u], pd), 0, &p, 0, s_.choice[p.u], pd, &k);
    }
    if (!alive || !Better(k, best_key_)) continue;
    if (d == n_ - 1) {
      best_key_ = k;
      s_.best_choice = s_.choice;
      continue;
    }
    s_.partial[d + 1] = k;
    ++d;
  }
}

// The seeds, then best-response sweeps over the UAVs in id order (each takes its best plan
// given the others), until a sweep improves nothing or the budget of evaluations is spent.
void Run::Bounded() {
  Seed(true);
  long evaluations = 1 + discrete_;  // the seeds: the proposal and every uniform plan
  s_.choice = s_.best_choice;
  Key k;
  bool improved = true;
  while (improved && evaluations < o_.search_budget) {
    improved = false;
    for (int u = 0; u < n_ && evaluations < o_.search_budget; ++u) {
      const int current = s_.choice[u];
      int best_p = current;
      s_.trial = s_.choice;
      for (int p = 0; p < s_.plan_count[u] && evaluations < o_.search_budget; ++p) {
        if (p == current) continue;
        s_.trial[u] = p;
        ++evaluations;
        if (Evaluate(s_.trial, &k)) {
          best_key_ = k;
          best_p = p;
        }
      }
      if (best_p != current) {
        s_.choice[u] = best_p;
        improved = true;
      }
    }
  }
  s_.best_choice = s_.choice;
}

void Run::Send() {
  if (best_key_.violations > 0) ++unresolvable_;
  for (int u = 0; u < n_; ++u) {
    const int i = s_.members[u];
    const int pu = s_.best_choice[u];
    const int g = s_.plan_begin[u] + pu;
    // Exact below the cap; a pair bounded beyond it cannot come closer.
    double min_m = FixedExact(u, pu).min_m;
    for (const InternalPair& p : s_.pairs) {
      if (p.u != u && p.v != u) continue;
      const int a = s_.best_choice[p.u];
      const int b = s_.best_choice[p.v];
      const Entry& e = PairEntry(p, a, b);
      if (e.state == Entry::kExact || e.bounds.lower_m < cap_m_) {
        min_m = std::min(min_m, Exact(p, a, b).min_m);
      }
    }
    UavDecision& d = decision_.uavs[i];
    if (s_.changes[g] != 0) {
      SetAction(actions_, traffic_.uavs[i], ActionIndex(s_.first_action[g]), &d);
      d.shield_changed = true;
    }
    d.predicted_min_separation_m = min_m;
    // Components decided later see this UAV fly what was sent.
    s_.belief_cmd[i] = DecisionCommand(i);
    s_.belief_path_ok[i] = 0;
    s_.belief_plan[i] = -1;
  }
}

void Run::Component(const std::vector<int>& component) {
  s_.members.clear();
  for (int i : component) {
    if (Advised(i)) s_.members.push_back(i);
  }
  n_ = static_cast<int>(s_.members.size());
  if (n_ == 0) return;
  std::sort(s_.members.begin(), s_.members.end(), [&](int x, int y) {
    const std::string& a = traffic_.uavs[x].id;
    const std::string& b = traffic_.uavs[y].id;
    return a != b ? a < b : x < y;
  });
  for (int u = 0; u < n_; ++u) s_.local_of[s_.members[u]] = u;
  if (CheckProposal()) {
    for (int i : s_.members) decision_.uavs[i].predicted_min_separation_m = s_.min_sep_m[i];
  } else {
    BuildPlans();
    BuildTables();
    // P^n against the budget, without overflow.
    double joints = 1.0;
    for (int u = 0; u < n_; ++u) joints *= s_.plan_count[u];
    if (joints <= o_.search_budget) {
      Exhaustive();
    } else {
      Bounded();
    }
    Send();
  }
  for (int i : s_.members) s_.local_of[i] = -1;
}

}  // namespace

ShieldPolicy::ShieldPolicy(std::shared_ptr<const Policy> inner, ShieldOptions options)
    : inner_(std::move(inner)), options_(options) {
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("ShieldOptions: " + what);
  };
  if (inner_ == nullptr) throw std::invalid_argument("ShieldPolicy: inner policy is null");
  const ShieldOptions& o = options_;
  if (o.max_turns < 1 || o.max_turns > kMaxTurnsLimit) {
    fail("max_turns=" + std::to_string(o.max_turns) + " must lie in [1, " +
         std::to_string(kMaxTurnsLimit) + "]");
  }
  if (!(o.decision_interval_s > 0.0) || !std::isfinite(o.decision_interval_s)) {
    fail("decision_interval_s=" + std::to_string(o.decision_interval_s) + " must be positive");
  }
  for (const auto& [name, h] : {std::pair<const char*, double>{"horizon_s", o.horizon_s},
                                {"non_cooperative_horizon_s", o.non_cooperative_horizon_s}}) {
    if (!(h > (o.max_turns - 1) * o.decision_interval_s) || !std::isfinite(h)) {
      fail(std::string(name) + "=" + std::to_string(h) + " must exceed (max_turns - 1) decisions");
    }
    if (std::ceil(h / o.decision_interval_s - 1e-9) + 1 > kMaxSamples) {
      fail(std::string(name) + "=" + std::to_string(h) + " spans more than " +
           std::to_string(kMaxSamples - 1) + " decisions");
    }
  }
  if (!(o.yaw_rate_deg_per_s > 0.0)) {
    fail("yaw_rate_deg_per_s=" + std::to_string(o.yaw_rate_deg_per_s) + " must be positive");
  }
  if (o.search_budget < 1) {
    fail("search_budget=" + std::to_string(o.search_budget) + " must be positive");
  }
  if (!(o.extra_reach_m >= 0.0) || !std::isfinite(o.extra_reach_m)) {
    fail("extra_reach_m=" + std::to_string(o.extra_reach_m) + " must be finite, >= 0");
  }
  if (!(o.comfort_margin_m >= 0.0) || !std::isfinite(o.comfort_margin_m)) {
    fail("comfort_margin_m=" + std::to_string(o.comfort_margin_m) + " must be finite, >= 0");
  }
}

std::shared_ptr<const ShieldPolicy> MakeShielded(std::shared_ptr<const Policy> inner) {
  return std::make_shared<const ShieldPolicy>(std::move(inner));
}

void RegisterShielded(PolicyRegistry* registry) {
  const auto base = std::make_shared<const PolicyRegistry>(*registry);
  for (const std::string& name : base->Names()) {
    registry->Register(name + std::string(kShieldSuffix),
                       [base, name](const SeparationParams& separation) {
                         return std::make_unique<ShieldPolicy>(
                             std::shared_ptr<const Policy>(base->Make(name, separation)));
                       });
  }
}

std::string ShieldPolicy::Name() const { return inner_->Name() + "+shield"; }

Decision ShieldPolicy::Decide(const ConflictGraph& graph, const Traffic& traffic) const {
  return Verify(graph, traffic, inner_->Decide(graph, traffic));
}

Decision ShieldPolicy::Verify(const ConflictGraph& graph, const Traffic& traffic,
                              Decision proposal) const {
  return Verify(graph, traffic, std::move(proposal), nullptr);
}

Decision ShieldPolicy::Verify(const ConflictGraph& graph, const Traffic& traffic, Decision proposal,
                              const ParallelRunner* runner, int min_advised) const {
  Decision decision = std::move(proposal);
  if (decision.uavs.size() != traffic.uavs.size()) {
    throw std::logic_error("ShieldPolicy: " + inner_->Name() + " returned " +
                           std::to_string(decision.uavs.size()) + " decisions for " +
                           std::to_string(traffic.uavs.size()) + " UAVs");
  }
  const std::vector<std::vector<int>> components = graph.Components();
  if (components.empty()) return decision;
  const SeparationParams& sep = graph.separation();
  // A run that may spread prepares apart from the scratch its own thread then uses for a
  // cluster. Taken after the inner policy ran, so a shield inside a shield does not share it.
  const bool may_spread = runner != nullptr && *runner;
  Scratch& prepared = may_spread ? ThreadPrepared() : ThreadScratch();
  ShieldOptions options = options_;
  if (traffic.non_cooperative() > 0) options.horizon_s = options_.non_cooperative_horizon_s;
  Run run(options, inner_->actions(), sep, traffic, decision, prepared);
  run.Prepare(components);
  if (!may_spread || run.advised() < min_advised) {
    for (int c : run.order()) run.Component(components[c]);
    decision.unresolvable_components += run.unresolvable();
    return decision;
  }
  const std::vector<std::vector<int>> clusters = run.Clusters(components);
  std::vector<int> unresolvable(clusters.size(), 0);
  const uint64_t call = next_parallel_call.fetch_add(1, std::memory_order_relaxed);
  const ActionSet& actions = inner_->actions();
  const int slots = run.slots();
  (*runner)(static_cast<int>(clusters.size()), [&](int k) {
    // Every thread's scratch starts from the prepared state once per call; clusters after
    // the first on a thread find it as the sequential run would (they share no UAV within
    // reach with the clusters before them).
    Scratch& mine = ThreadScratch();
    if (ThreadPreparedCall() != call) {
      CopyPrepared(prepared, slots, options, &mine);
      ThreadPreparedCall() = call;
    }
    Run cluster_run(options, actions, sep, traffic, decision, mine);
    for (int c : clusters[k]) cluster_run.Component(components[c]);
    unresolvable[k] = cluster_run.unresolvable();
  });
  for (int u : unresolvable) decision.unresolvable_components += u;
  return decision;
}

Decision ShieldPolicy::DecideOverlapped(const ConflictGraph& graph, const Traffic& traffic,
                                        const ParallelRunner* runner, OverlapTiming* timing,
                                        int min_advised) const {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point t0 = Clock::now();
  const auto since = [t0] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  OverlapTiming unused;
  OverlapTiming& out = timing != nullptr ? *timing : unused;
  out = OverlapTiming{};
  const auto in_turn = [&] {
    Decision proposal = inner_->Decide(graph, traffic);
    out.policy_s = since();
    Decision d = Verify(graph, traffic, std::move(proposal), runner, min_advised);
    out.total_s = since();
    return d;
  };
  if (runner == nullptr || !*runner || !inner_->DecidesByComponent() || inner_->continuous()) {
    return in_turn();
  }
  // Counted before anything is allocated: most snapshots (every Algorithm 1 encounter) fall
  // below the threshold and go the way they went before.
  int advised = 0;
  for (int i = 0; i < std::min(graph.num_nodes(), traffic.size()); ++i) {
    advised += traffic.uavs[i].cooperative && graph.Degree(i) > 0;  // AdvisedMask's rule
  }
  if (advised == 0 || advised < min_advised) return in_turn();
  const std::vector<bool> mask = AdvisedMask(graph, traffic);
  const std::vector<std::vector<int>> components = graph.Components();
  const int components_n = static_cast<int>(components.size());

  const ActionSet& actions = inner_->actions();
  Decision proposal = HoldAll(traffic, actions.size());
  Decision decision;  // the former's, from HoldAll too
  ShieldOptions options = options_;
  if (traffic.non_cooperative() > 0) options.horizon_s = options_.non_cooperative_horizon_s;
  const SeparationParams& sep = graph.separation();
  // The clusters are formed (body 1) while the policy decides (body 0), in the calling
  // thread's scratch whichever thread forms them: a runner's threads may end with their
  // bodies, and their thread-locals with them.
  Scratch& prepared = ThreadPrepared();
  std::optional<Run> run;
  std::vector<std::vector<int>> clusters;
  std::atomic<int> formed{0};  // 1 once `run` and `clusters` may be read
  // Clusters 0 .. ready - 1 are decided; components_n + 1 once all are, or the policy has
  // failed, whatever the clusters (all_ready). One counter, raised once per cluster, so that
  // a check waiting for its cluster wakes once, not once per component (each wake-up a
  // futex round trip).
  std::atomic<int> ready{0};
  // Whichever of the policy and the former finishes second while the policy has decided
  // every component before the clusters were formed marks them all ready.
  constexpr int kPolicyDone = 1, kFormed = 2;
  std::atomic<int> finished{0};
  std::atomic<bool> refused{false};
  std::exception_ptr policy_failure, prepare_failure;
  double policy_s = 0.0;
  const uint64_t call = next_parallel_call.fetch_add(1, std::memory_order_relaxed);
  const auto all_ready = [&] {
    ready.store(components_n + 1, std::memory_order_release);
    ready.notify_all();
  };
  // Body 0 is the policy: components in the graph's order until the clusters are formed,
  // then the rest cluster after cluster, largest first. Body 1 forms the clusters. Body k >= 2
  // checks cluster k - 2, if there is one, once it is decided. The runner starts bodies in
  // index order, so bodies 0 and 1 run before (or while) any body waits for them; on one
  // thread, body 0 decides every component and body 1 marks them ready.
  std::vector<int> unresolvable(components.size(), 0);
  (*runner)(components_n + 2, [&](int k) {
    if (k == 0) {
      try {
        // Components 0 .. before - 1 are decided before the clusters are formed.
        int before = 0;
        for (; before < components_n && formed.load(std::memory_order_acquire) == 0; ++before) {
          inner_->DecideComponent(graph, traffic, components[before], &proposal);
        }
        out.decided_before_clusters = before;
        if (before < components_n) {
          for (size_t c = 0; c < clusters.size(); ++c) {
            for (int member : clusters[c]) {
              if (member >= before) {
                inner_->DecideComponent(graph, traffic, components[member], &proposal);
              }
            }
            ready.store(static_cast<int>(c) + 1, std::memory_order_release);
            ready.notify_all();
          }
        } else if (finished.fetch_or(kPolicyDone, std::memory_order_acq_rel) & kFormed) {
          all_ready();
        }
      } catch (...) {
        policy_failure = std::current_exception();
        refused.store(true, std::memory_order_relaxed);
        all_ready();
      }
      policy_s = since();
      return;
    }
    if (k == 1) {
      try {
        decision = HoldAll(traffic, actions.size());
        run.emplace(options, actions, sep, traffic, decision, prepared);
        run->Prepare(components, &mask);
        clusters = run->Clusters(components);
      } catch (...) {
        prepare_failure = std::current_exception();
        refused.store(true, std::memory_order_relaxed);
        clusters.clear();
      }
      out.prepare_s = since();
      formed.store(1, std::memory_order_release);
      formed.notify_all();
      if (finished.fetch_or(kFormed, std::memory_order_acq_rel) & kPolicyDone) all_ready();
      return;
    }
    formed.wait(0, std::memory_order_acquire);
    const int c = k - 2;
    if (c >= static_cast<int>(clusters.size())) return;
    for (int seen = ready.load(std::memory_order_acquire); seen <= c;
         seen = ready.load(std::memory_order_acquire)) {
      ready.wait(seen, std::memory_order_acquire);
    }
    // A refusal of another cluster may be seen late; this cluster's verdict is then checked
    // for nothing (and discarded).
    if (refused.load(std::memory_order_relaxed)) return;
    for (int member : clusters[c]) {
      for (int i : components[member]) {
        if (!run->Admits(i, proposal.uavs[i])) {
          refused.store(true, std::memory_order_relaxed);
          return;
        }
      }
    }
    Scratch& mine = ThreadScratch();
    if (ThreadPreparedCall() != call) {
      CopyPrepared(prepared, run->slots(), options, &mine);
      ThreadPreparedCall() = call;
    }
    Run cluster_run(options, actions, sep, traffic, decision, mine);
    for (int member : clusters[c]) cluster_run.TakeProposal(components[member], proposal);
    for (int member : clusters[c]) cluster_run.Component(components[member]);
    unresolvable[c] = cluster_run.unresolvable();
  });
  if (policy_failure) std::rethrow_exception(policy_failure);
  if (prepare_failure) std::rethrow_exception(prepare_failure);
  out.policy_s = policy_s;
  if (refused.load(std::memory_order_relaxed)) {
    Decision d = Verify(graph, traffic, std::move(proposal), runner, min_advised);
    out.total_s = since();
    return d;
  }
  for (int u : unresolvable) decision.unresolvable_components += u;
  out.clusters = static_cast<int>(clusters.size());
  out.overlapped = true;
  out.total_s = since();
  return decision;
}

}  // namespace uavcr
