// The shield's plans as flown (core/shield.h): the store of each advised UAV's plans of
// commands, flown piece by piece, and what two plans do to each other over the horizon, exact
// (PlanPassage) or bounded from the plans' samples (PairBounds). Internal to core/shield.cc.
#ifndef UAVCR_CORE_SHIELD_PLANS_H_
#define UAVCR_CORE_SHIELD_PLANS_H_

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/cpa.h"
#include "core/flight_path.h"
#include "core/params.h"
#include "core/traffic.h"

namespace uavcr::shield_internal {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
// Slack on the distance bounds, for rounding.
inline constexpr double kBoundSlackM = 1e-6;
// Samples of a plan, at the decision times and the horizon: horizons up to 255 decisions.
inline constexpr int kMaxSamples = 256;

// What a pair (or a UAV against a set of UAVs) does over the horizon.
struct Outcome {
  double min_m = kInf;  // smallest horizontal distance while vertically overlapping
  // Pairs predicted to lose separation: to enter LoS after t = 0 or to come inside the NMAC
  // volume. A pair already in LoS now only counts when it leaves and re-enters: its loss of
  // separation has happened and no plan can undo it.
  int violations = 0;
};

inline bool Violates(const PairPassage& p) { return p.los_entries > 0 || p.nmac; }

// One piece of a pair's passage. Consecutive pieces count a stretch of LoS that crosses their
// boundary once (PairPassage::los_entries), so a pair violates when any piece does.
inline void Merge(const PairPassage& p, Outcome* o) {
  o->min_m = std::min(o->min_m, p.min_distance_m);
  o->violations = (o->violations > 0 || Violates(p)) ? 1 : 0;
}

// Combines the outcomes of different pairs.
inline void Combine(const Outcome& x, Outcome* o) {
  o->min_m = std::min(o->min_m, x.min_m);
  o->violations += x.violations;
}

// Plans as flown. A plan commands cmd[j] at decision j (time j * dt) for j < slots and holds
// the last command to the horizon. settle is the first slot from which the command no longer
// changes. seg[j] (j < slots - 1) is decision interval j; tail[m] (m >= settle) flies from
// time m * dt to the horizon. Two plans are compared over the common pieces: the intervals
// before both have settled, then one tail each, so a pair of straight flights costs one
// PassPair. Each plan also keeps its position at the sample times min(k dt, horizon), for
// the distance bound below. Plans are referred to by index: the store grows.
class PlanStore {
 public:
  // Empties the store for plans of `slots` commands over `horizon_s`; keeps the memory.
  void Reset(int slots, double dt_s, double horizon_s) {
    slots_ = slots;
    dt_s_ = dt_s;
    horizon_s_ = horizon_s;
    samples_ = static_cast<int>(std::ceil(horizon_s / dt_s - 1e-9)) + 1;
    size_ = 0;
    Fit(settle_.size());
  }
  int size() const { return size_; }
  int samples() const { return samples_; }
  double SampleTime(int k) const { return std::min(k * dt_s_, horizon_s_); }

  // A new plan's index; its commands are to be written to cmd() and then flown.
  int Add() {
    if (size_ == static_cast<int>(settle_.size())) Fit(std::max<size_t>(16, 2 * settle_.size()));
    flown_[size_] = 0;
    return size_++;
  }

  FlightCommand* cmd(int p) { return &cmd_[static_cast<size_t>(p) * slots_]; }
  const FlightCommand* cmd(int p) const { return &cmd_[static_cast<size_t>(p) * slots_]; }
  const FlightPathEval& seg(int p, int j) const {
    return seg_[static_cast<size_t>(p) * SegStride() + j];
  }
  const FlightPathEval& tail(int p, int m) const {
    return tail_[static_cast<size_t>(p) * slots_ + m];
  }
  // The plan whose flight seg(p, j) is, bit for bit: p itself, or the plan Fly took that
  // interval from (followed back to the first that flew it).
  int seg_owner(int p, int j) const { return seg_owner_[static_cast<size_t>(p) * SegStride() + j]; }
  int settle(int p) const { return settle_[p]; }
  // Whether Fly has run for plan p since Add.
  bool flown(int p) const { return flown_[p] != 0; }
  // The largest speed the plan flies at.
  double speed_mps(int p) const { return speed_[p]; }
  double alt_m(int p) const { return alt_[p]; }
  double vertical_speed_mps(int p) const { return vs_[p]; }
  // True when the plan commands no vertical speed: its altitude is alt + vs t throughout.
  bool vertical_linear(int p) const { return vertical_linear_[p] != 0; }
  const Eigen::Vector2d* positions(int p) const {
    return &position_[static_cast<size_t>(p) * samples_];
  }
  const double* altitudes(int p) const { return &altitude_[static_cast<size_t>(p) * samples_]; }

  // Flies plan p's commands (already in cmd(p)) from `start`, which must carry no id, so the
  // states handed between pieces never allocate. With `from` (a flown plan from the same start
  // whose first `common` commands are p's), the pieces of those decision intervals are taken
  // from it: they are the same flights, bit for bit, and their trigonometry is most of a
  // plan's cost (k turns of one action share k - 1 with k - 1 turns).
  void Fly(int p, const UavState& start, const FlightLimits& limits, int from = -1, int common = 0);

  // A lower bound on the distance between plan p and plan q of `other` at any two instants:
  // the gap between their boxes.
  double BoxGap(int p, const PlanStore& other, int q) const {
    const Eigen::Vector2d gap = (box_lo_[p] - other.box_hi_[q])
                                    .cwiseMax(other.box_lo_[q] - box_hi_[p])
                                    .cwiseMax(Eigen::Vector2d::Zero());
    return gap.norm();
  }

 private:
  int SegStride() const { return std::max(slots_ - 1, 1); }
  void Fit(size_t plans) {
    settle_.resize(plans);
    flown_.resize(plans);
    vertical_linear_.resize(plans);
    altitude_.resize(plans * samples_);
    speed_.resize(plans);
    alt_.resize(plans);
    vs_.resize(plans);
    cmd_.resize(plans * slots_);
    seg_.resize(plans * SegStride());
    seg_owner_.resize(plans * SegStride());
    tail_.resize(plans * slots_);
    position_.resize(plans * samples_);
    box_lo_.resize(plans);
    box_hi_.resize(plans);
  }

  int slots_ = 1;
  int samples_ = 1;
  double dt_s_ = 1.0;
  double horizon_s_ = 1.0;
  int size_ = 0;
  std::vector<int> settle_;
  std::vector<uint8_t> flown_;
  std::vector<uint8_t> vertical_linear_;
  std::vector<double> altitude_;
  std::vector<double> speed_;
  std::vector<double> alt_;
  std::vector<double> vs_;
  std::vector<FlightCommand> cmd_;
  std::vector<FlightPathEval> seg_;
  std::vector<int> seg_owner_;
  std::vector<FlightPathEval> tail_;
  std::vector<Eigen::Vector2d> position_;
  std::vector<Eigen::Vector2d> box_lo_;
  std::vector<Eigen::Vector2d> box_hi_;
};

// One decision interval's passage of two plans' flights, kept for the other plans that fly
// the same two flights in that interval (the k turns of an action share their first k - 1
// intervals with the k - 1 turns): valid while stamp is the component's.
struct SegMemo {
  uint32_t stamp = 0;
  Outcome piece;
};

// Where PlanPassage keeps its interval passages for one pair of UAVs: the table of the
// pair's intervals j, indexed by the owners (PlanStore::seg_owner, local to each UAV's plans).
struct SegMemoView {
  SegMemo* table = nullptr;
  int plans_a = 0, plans_b = 0;  // the two UAVs' plan counts
  int first_a = 0, first_b = 0;  // the stores' index of each UAV's first plan
  uint32_t stamp = 0;
  SegMemo& At(const PlanStore& a, int pa, const PlanStore& b, int pb, int j) const {
    const size_t oa = static_cast<size_t>(a.seg_owner(pa, j) - first_a);
    const size_t ob = static_cast<size_t>(b.seg_owner(pb, j) - first_b);
    return table[(static_cast<size_t>(j) * plans_a + oa) * plans_b + ob];
  }
};

// Passage of plan pa (in store a) against plan pb (in store b) over [0, horizon]. A piece
// that the sample bound of PairBounds below keeps at cap_m or beyond can neither lose
// separation nor lower a minimum that the ranking caps at cap_m: it is not flown, and adds
// that bound as its minimum. So the outcome is PassPair's, piece by piece, wherever the pair
// comes within cap_m, and a minimum at least cap_m elsewhere. With `memo`, an interval's
// PassPair is computed once per pair of flights (the same numbers: the same inputs).
Outcome PlanPassage(const PlanStore& a, int pa, const PlanStore& b, int pb,
                    const SeparationParams& sep, double cap_m, const SegMemoView* memo = nullptr);

// Bounds on PlanPassage's minimum from the plans' exact positions at the sample times, for a
// few square roots instead of PassPair's trigonometry.
//   lower: between samples tau apart the distance changes at most at the sum of the speeds,
//     so on [t_k, t_k+1] it stays above (d_k + d_k+1 - (v_a + v_b) tau) / 2;
//   upper: the smallest d_k at a sample where the pair overlaps vertically (the passage's
//     minimum is over such instants, and every sample is an instant of the passage);
//   certain violations: a pair outside the LoS volume at t = 0 and inside it at a later
//     sample has entered it (with a margin for PassPair's arc tolerance).
struct Bounds {
  double lower_m = kInf;
  double upper_m = kInf;
  int certain_violations = 0;
};

Bounds PairBounds(const PlanStore& a, int pa, const PlanStore& b, int pb,
                  const SeparationParams& sep);

}  // namespace uavcr::shield_internal

#endif  // UAVCR_CORE_SHIELD_PLANS_H_
