// The verifying shield (issue 11): a Policy that wraps another one and sends its proposal only
// when the proposal is predicted to keep every pair separated; otherwise it sends the first
// decision of the best alternative plan it finds.
//
// Prediction. Per connected component of the conflict graph, the component's advised UAVs
// fly the inner policy's proposal: the proposed target track (and target speed and vertical
// speed where the decision sets them) commanded at t = 0, then held.
// Every other UAV flies its current belief, also one command held: the sent command of a
// component decided earlier in this call, the proposal of one not decided yet, the current
// track for unadvised and non-cooperative UAVs. Motion is the simulator's own
// (core/flight_path.h: yaw-rate-limited arcs, then straight; speed changes at the acceleration
// limit, vertical commands levelling off at the altitude band) over [0, horizon_s], cut at the
// decision times 0, 2, 4, ... s; each pair's passage over every piece comes from PassPair, in
// continuous time. The traffic looked at is every UAV whose straight path comes within reach
// of an advised UAV over the horizon: the grid broad phase of core/detection.h
// (DetectConflictsInvolving), the radius of each pair enlarged by how far the plans of each of
// its advised UAVs can drift from their straight paths, so that pairs outside it can neither
// lose separation nor change the ranking below. Not only the component.
//
// A pair "loses separation" when it is predicted to enter the LoS volume after t = 0 or to
// come inside the NMAC volume, both radii widened by 1 mm (so that a pass that reaches the
// radius exactly, as Algorithm 1 builds its encounters, is not decided by rounding). A pair already
// in LoS counts only if it leaves and re-enters: that loss has happened and no plan can undo it
// (the simulator counts it once, at entry).
//
// Verdict. The proposal is kept, bit for bit, when no pair with an advised UAV of the
// component loses separation. Otherwise the shield searches joint plans of the component's
// advised UAVs, with the inner policy's action set (Policy::actions(), core/action_set.h).
// Each UAV's plans: its proposal (one command held), hold (NONE), and "k decisions of action
// a, then NONE" for k = 1..max_turns and every action a of the set other than NONE (for the
// paper's set: k turns of 15 deg to one side, one per decision, then straight); plans
// identical to the proposal are merged into it, and so is a plan identical to an earlier one
// (a speed step that the UAV's speed limits turn into no change flies what the plan before
// it flies: the earlier one stands for both). Joint plans are ranked
// lexicographically:
//   1. the fewest pairs (with an advised UAV of the component) that lose separation: none
//      first;
//   2. the largest predicted minimum separation, capped at radius + comfort_margin_m (beyond
//      it every plan is as good, so the next criteria decide), rounded to 1 cm;
//   3. the fewest UAVs whose first command differs from the proposal's;
//   4. the least deviation: sum over UAVs of |final track - intended track|, rounded to
//      0.001 deg;
//   5. ties: the first joint plan the search meets. The search visits the UAVs in
//      (id, index) order and each UAV's plans in the order: proposal, plans whose first
//      command is the proposal's, then hold, then k = 1, 2, ... of each other action in set
//      order (paper: L1, R1, L2, R2, ...). So ties break by UAV id, not by position in the
//      traffic.
//
// Search and budget, per component of n advised UAVs with P plans each (P = 1 + (A - 1)
// max_turns for a set of A actions, + 1 for a proposal that is not a discrete plan; 9 or 10
// for the paper's set by default, 17 or 18 for five actions, at most 25 or 26 for seven,
// fewer where speed steps are merged):
//   - seeds first: the proposal, then "every UAV on the same discrete plan" (all hold, all
//     L1, all R1, ...), which often solves a compound conflict at once;
//   - P^n <= search_budget: exhaustive, depth-first over the UAVs with branch and bound (each
//     criterion only worsens as UAVs are added, so a partial plan that does not beat the best
//     complete one is cut): the optimum of the ranking over all P^n joint plans;
//   - above: bounded, deterministic: from the best seed, best-response sweeps over the UAVs
//     in id order (each UAV takes its best plan given the others) until a sweep improves
//     nothing or search_budget joint plans have been evaluated.
// A pair of plans costs PassPair only when cheap bounds cannot decide it: first the gap
// between the boxes that hold each plan's whole flight; then, from the plans' positions at
// the decision times, a lower bound on their distance (speeds bound how fast it changes), an
// upper bound (the closest sample) and a certain loss of separation (a sample inside the LoS
// volume when t = 0 is not). The proposal check skips a pair whose straight paths' closest
// approach, less how far each belief can drift from its straight path, stays beyond
// radius + comfort_margin_m. Within a pair's passage, a decision interval (or a sub-stepped
// turn) that its ends and the speeds keep beyond radius + comfort_margin_m is not flown in
// detail (PassPair's exact_below_m). None of these changes a verdict: beyond that distance
// no pair loses separation and the ranking caps the separation there. Outcomes are computed
// once, on first use, and plans are flown when first needed; a decision interval that two
// pairs of plans fly alike (k turns share their first k - 1 intervals with k - 1 turns) is
// passed once for all of them. Measured (BM_Shield,
// BM_ShieldCheck): a kept proposal costs about 0.4 us per UAV; a search 12-50 us for 2-8
// UAVs.
//
// Only the first decision of the chosen plan is sent (the next request re-plans): an action
// of the set with what it commands (SetAction: target track WrapDeg360(track +
// track_change_deg), and speed and vertical speed where it sets them), also for continuous
// inner policies. When the chosen plan's first command is the proposal's, the proposal's
// UavDecision is sent unchanged. A component whose best joint plan still loses separation is
// counted in Decision::unresolvable_components and flies that plan (fewest losses, then the
// largest minimum separation).
//
// Reported per advised UAV: shield_changed, and predicted_min_separation_m along the plan it
// got (the proposal held, or the chosen plan): exact when below radius + comfort_margin_m;
// otherwise a value at least that large (+infinity when no UAV comes within reach).
//
// Separation standard: the conflict graph's (ConflictGraph::separation()), the one detection
// used.
//
// Limits. The plans assume the UAV keeps its advisories; a UAV that drops out of the conflict
// graph before a multi-decision plan ends holds its track (SPEC §3), which can cut the plan
// short. The shield acts only on components of the graph, so the graph's look-ahead bounds
// how early it can act.
//
// Threads. Components interact only through UAVs within each other's reach (the broad phase
// above): a component decided earlier changes what a later one predicts only when one of its
// advised UAVs is among the later one's traffic looked at. Verify with a ParallelRunner
// groups the components into clusters closed under that relation, decides the clusters on
// the runner's threads, each cluster's components in the order above, and so gives the
// same Decision, bit for bit, as without one (a test checks this on city traffic).
//
// Thread safety and allocation: Decide is const and touches no shared mutable state; the
// inner policy must be thread-safe too (the Policy contract). Scratch space (plans, flight
// paths, outcome tables, search stacks) is thread_local and only grows. Everything a search
// touches is sized before it starts: the plan store and the belief plans of the traffic
// around the component are filled, the outcome tables allocated, the search vectors sized to
// n. Evaluating a candidate then only reads and writes those (PassPair and the flight-path
// functions do not allocate, and the states handed between pieces carry no id string), so no
// candidate allocates. A warm thread allocates per call only the returned Decision, the inner
// policy's own allocations, the graph's component lists and the broad phase's result (and,
// spreading a large snapshot over threads, the cluster lists).
#ifndef UAVCR_CORE_SHIELD_H_
#define UAVCR_CORE_SHIELD_H_

#include <memory>
#include <string>

#include "core/conflict_graph.h"
#include "core/cpa.h"
#include "core/fork_join.h"
#include "core/params.h"
#include "core/policy.h"
#include "core/policy_registry.h"
#include "core/traffic.h"

namespace uavcr {

struct ShieldOptions {
  // Prediction horizon from the decision time. Must exceed (max_turns - 1) decisions.
  double horizon_s = 15.0;
  // The horizon instead when the snapshot holds a non-cooperative UAV, which will not turn
  // to help: the cooperative UAVs must see further to get out of its way alone. Ours, chosen
  // on the validation domain (1,000 episodes of 4 UAVs with 1 non-cooperative, dgn v8):
  // 15 s solved 0.841, 18 s 0.845, 20 s 0.850, 22 s 0.846. A snapshot without one is
  // predicted over horizon_s, as before: at 20 s for everyone, 8 and 10 cooperative UAVs
  // lost 5 and 6 episodes in 1,000. Same rules as horizon_s.
  double non_cooperative_horizon_s = 20.0;
  // K: the longest turning plan, in 15 deg turns (one per decision).
  int max_turns = 4;
  // Complete joint candidates per component: exhaustive while P^n fits, bounded search above.
  int search_budget = 4096;
  // Minimum separations beyond radius + this rank equal (criterion 2 above).
  double comfort_margin_m = 30.0;
  double decision_interval_s = kDecisionIntervalS;
  double yaw_rate_deg_per_s = kMaxYawRateDegPerS;
  // Added to each advised UAV's reach in the broad phase (see Prediction). The drift bound
  // already suffices, so no verdict changes with it; it exists so that a test can check that
  // claim against a wider look (a reach too small would drop traffic that matters).
  double extra_reach_m = 0.0;
  // A decision interval that several pairs of plans fly alike is passed once (see the
  // header). It changes no figure; off exists so that a test can check that claim.
  bool share_intervals = true;
};

// Verify spreads clusters over a runner only when this many advised UAVs or more are in the
// snapshot's components: below it (every Algorithm 1 encounter, most requests) handing work
// to other threads costs more than it saves.
inline constexpr int kShieldParallelMinAdvised = 128;

class ShieldPolicy final : public Policy {
 public:
  // Throws std::invalid_argument for a null inner policy or unusable options (non-positive
  // times, yaw rate or budget, max_turns outside [1, 12], a horizon not beyond
  // max_turns - 1 decisions, a negative margin or extra reach).
  ShieldPolicy(std::shared_ptr<const Policy> inner, ShieldOptions options = {});

  // The inner policy's name + "+shield", e.g. "dgn+shield".
  std::string Name() const override;
  // The inner policy's: a kept proposal is sent as the inner policy made it.
  bool continuous() const override { return inner_->continuous(); }
  const ActionSet& actions() const override { return inner_->actions(); }
  // The inner decision with the shield's verdict per component (see above). Every UAV gets
  // an entry; advised UAVs carry shield_changed and predicted_min_separation_m. Throws
  // std::logic_error when the inner policy returns a decision of the wrong size.
  Decision Decide(const ConflictGraph& graph, const Traffic& traffic) const override;
  // The shield alone: its verdict on `proposal`, one entry per UAV of `traffic` (a decision
  // of the inner policy, or of any policy, for `graph`). Decide(g, t) is exactly
  // Verify(g, t, inner().Decide(g, t)); a caller that times the two stages apart calls
  // them in turn. Throws std::logic_error when `proposal` has the wrong size.
  Decision Verify(const ConflictGraph& graph, const Traffic& traffic, Decision proposal) const;
  // The same verdict, its clusters spread over `runner` (see Threads above) when the snapshot
  // has at least `min_advised` advised UAVs in conflict; null runs on the calling thread.
  Decision Verify(const ConflictGraph& graph, const Traffic& traffic, Decision proposal,
                  const ParallelRunner* runner, int min_advised = kShieldParallelMinAdvised) const;

  // How DecideOverlapped spent its time (steady clock, seconds).
  struct OverlapTiming {
    bool overlapped = false;  // false: it ran Verify(g, t, inner().Decide(g, t), runner) instead
    double prepare_s = 0.0;   // overlapped: from the start until the clusters were formed
                              // (beside the policy)
    int clusters = 0;         // overlapped: the clusters the components were grouped into
    int decided_before_clusters = 0;  // overlapped: components the policy decided (in the
                                      // graph's order) before the clusters were formed
    double policy_s = 0.0;            // from the start until the inner policy's last component
    double total_s = 0.0;             // from the start until the verdict
  };
  // Exactly Verify(g, t, inner().Decide(g, t), runner, min_advised), faster on a large
  // snapshot: the inner policy decides on one of the runner's threads (components in the
  // graph's order while another thread forms the clusters, see Threads above, then the rest
  // cluster after cluster) while the others check the clusters already decided. It
  // needs the cluster of every component before the proposal, so it takes two things for
  // granted, and checks them on each proposal as it comes: the inner policy advises exactly
  // AdvisedMask's UAVs, and no proposal reaches further than the plans of its action set
  // (true of every discrete action). A proposal that breaks either is verified afresh, all of
  // it, after the policy has decided the rest. Without a runner, with an inner policy that
  // does not decide by component (Policy::DecidesByComponent) or has continuous tracks, or
  // below `min_advised`, it is that Verify, run in turn. `timing` may be null.
  Decision DecideOverlapped(const ConflictGraph& graph, const Traffic& traffic,
                            const ParallelRunner* runner, OverlapTiming* timing = nullptr,
                            int min_advised = kShieldParallelMinAdvised) const;

  const Policy& inner() const { return *inner_; }
  const ShieldOptions& options() const { return options_; }

 private:
  std::shared_ptr<const Policy> inner_;
  ShieldOptions options_;
};

inline constexpr std::string_view kShieldSuffix = "+shield";

// `inner` wrapped by the shield with default options: the one way the service,
// `uavcr-train eval` and `uavcr-baselines` build their "+shield" policies.
std::shared_ptr<const ShieldPolicy> MakeShielded(std::shared_ptr<const Policy> inner);

// Registers after the names of `registry`, for each of them in order, NAME + "+shield":
// MakeShielded around NAME's policy ("dgn+shield", "mvp+shield", ...).
void RegisterShielded(PolicyRegistry* registry);

}  // namespace uavcr

#endif  // UAVCR_CORE_SHIELD_H_
