// The shield's plans as flown (core/shield_plans.h): the cheap bounds bracket the exact
// passage of two plans, the cap changes no flag and no minimum below it, and a plan flown
// from another's shared pieces is the plan flown afresh.
#include "core/shield_plans.h"

#include <random>
#include <vector>

#include "core/random.h"
#include "gtest/gtest.h"
#include "tests/support/uav_builder.h"

namespace uavcr::shield_internal {
namespace {

constexpr int kSlots = 5;
constexpr double kDtS = 2.0;
constexpr double kHorizonS = 15.0;

UavState RandomState(std::mt19937_64& rng) {
  // Drawn in this order, whatever the order in which arguments are evaluated.
  const double east = UniformReal(rng, -400.0, 400.0);
  const double north = UniformReal(rng, -400.0, 400.0);
  const double alt = UniformReal(rng, 90.0, 130.0);
  const double track = UniformReal(rng, 0.0, 360.0);
  const double speed = UniformReal(rng, 5.0, 15.0);
  UavState u = test_support::LevelUav("", east, north, track, speed, alt);
  u.vertical_speed_mps = UniformIndex(rng, 3) == 0 ? UniformReal(rng, -2.0, 2.0) : 0.0;
  return u;
}

// Turns of 15 or 45 degrees, speed steps of 3 m/s and now and then a climb or descent at
// random decisions, as the shield's plans have them.
void RandomCommands(const UavState& u, std::mt19937_64& rng, FlightCommand* cmd) {
  double track = u.track_deg;
  double speed = u.speed_mps;
  for (int j = 0; j < kSlots; ++j) {
    const int kind = static_cast<int>(UniformIndex(rng, 6));
    if (kind == 1) track += 15.0;
    if (kind == 2) track -= 45.0;
    if (kind == 3) speed = std::min(15.0, speed + 3.0);
    if (kind == 4) speed = std::max(5.0, speed - 3.0);
    cmd[j] = FlightCommand{.track_deg = track, .speed_mps = speed};
    if (kind == 5 && UniformIndex(rng, 2) == 0)
      cmd[j].vertical_speed_mps = UniformReal(rng, -2.5, 2.5);
  }
}

// Two UAVs' random plans in one store: plan 2 k is UAV a's, 2 k + 1 UAV b's.
struct Pairs {
  PlanStore store;
  std::vector<UavState> a, b;
};

Pairs RandomPairs(int count, uint64_t seed) {
  std::mt19937_64 rng(seed);
  Pairs p;
  p.store.Reset(kSlots, kDtS, kHorizonS);
  for (int k = 0; k < count; ++k) {
    for (std::vector<UavState>* side : {&p.a, &p.b}) {
      side->push_back(RandomState(rng));
      const int plan = p.store.Add();
      RandomCommands(side->back(), rng, p.store.cmd(plan));
      p.store.Fly(plan, side->back(), FlightLimits{});
    }
  }
  return p;
}

TEST(ShieldPlans, BoundsBracketTheExactPassage) {
  const SeparationParams sep;
  const Pairs p = RandomPairs(400, 7);
  int bounded_above = 0, certain = 0;
  for (int k = 0; k < 400; ++k) {
    const int a = 2 * k, b = 2 * k + 1;
    const Outcome exact = PlanPassage(p.store, a, p.store, b, sep, kInf);
    const Bounds bounds = PairBounds(p.store, a, p.store, b, sep);
    const double box = p.store.BoxGap(a, p.store, b);
    SCOPED_TRACE(k);
    EXPECT_LE(bounds.lower_m, exact.min_m + kArcDistanceTolM);
    EXPECT_LE(box, exact.min_m + kArcDistanceTolM);
    if (std::isfinite(bounds.upper_m)) {
      ++bounded_above;
      EXPECT_GE(bounds.upper_m + kArcDistanceTolM, exact.min_m);
    }
    if (bounds.certain_violations > 0) {
      ++certain;
      EXPECT_GT(exact.violations, 0);
    }
  }
  // The draw reaches every branch: pairs that overlap vertically, and certain violations.
  EXPECT_GT(bounded_above, 100);
  EXPECT_GT(certain, 5);
}

TEST(ShieldPlans, AboveTheCapPassagesAreBoundedNotFlown) {
  const SeparationParams sep;
  const Pairs p = RandomPairs(400, 8);
  for (int k = 0; k < 400; ++k) {
    const Outcome exact = PlanPassage(p.store, 2 * k, p.store, 2 * k + 1, sep, kInf);
    // A cap just above the minimum: the pieces skipped are those the floor puts beyond it,
    // so a floor that overstates the distance skips the piece with the minimum.
    const double cap_m = std::isfinite(exact.min_m)
                             ? std::max(exact.min_m + 0.5, sep.radius_m + 1.0)
                             : sep.radius_m + 30.0;
    const Outcome capped = PlanPassage(p.store, 2 * k, p.store, 2 * k + 1, sep, cap_m);
    SCOPED_TRACE(k);
    EXPECT_EQ(capped.violations, exact.violations);
    if (exact.min_m < cap_m) {
      EXPECT_EQ(capped.min_m, exact.min_m);
    } else {
      EXPECT_GE(capped.min_m, cap_m - kArcDistanceTolM);
    }
  }
}

// A plan of k turns takes its first k - 1 intervals from the plan of k - 1 turns: the same
// flights, so the same samples, boxes and passages as the plan flown on its own.
TEST(ShieldPlans, APlanFlownFromSharedPiecesIsThePlanFlownAfresh) {
  const SeparationParams sep;
  std::mt19937_64 rng(9);
  PlanStore store;
  store.Reset(kSlots, kDtS, kHorizonS);
  for (int trial = 0; trial < 100; ++trial) {
    const UavState u = RandomState(rng);
    const UavState other = RandomState(rng);
    const int base = store.Add();
    RandomCommands(u, rng, store.cmd(base));
    store.Fly(base, u, FlightLimits{});
    const int common = 1 + static_cast<int>(UniformIndex(rng, kSlots - 1));
    const int shared = store.Add();
    const int fresh = store.Add();
    RandomCommands(u, rng, store.cmd(shared));
    for (int j = 0; j < common; ++j) store.cmd(shared)[j] = store.cmd(base)[j];
    for (int j = 0; j < kSlots; ++j) store.cmd(fresh)[j] = store.cmd(shared)[j];
    store.Fly(shared, u, FlightLimits{}, base, common);
    store.Fly(fresh, u, FlightLimits{});
    const int intruder = store.Add();
    RandomCommands(other, rng, store.cmd(intruder));
    store.Fly(intruder, other, FlightLimits{});
    SCOPED_TRACE(trial);
    for (int k = 0; k < store.samples(); ++k) {
      EXPECT_EQ(store.positions(shared)[k], store.positions(fresh)[k]);
      EXPECT_EQ(store.altitudes(shared)[k], store.altitudes(fresh)[k]);
    }
    EXPECT_EQ(store.settle(shared), store.settle(fresh));
    for (int j = store.settle(fresh); j < kSlots; ++j) {
      for (const double t : {0.0, 0.7, 3.0, kHorizonS - j * kDtS}) {
        EXPECT_EQ(store.tail(shared, j).At(t), store.tail(fresh, j).At(t)) << j << " " << t;
      }
    }
    for (int j = 0; j < common; ++j) EXPECT_EQ(store.seg_owner(shared, j), base);
    const Outcome x = PlanPassage(store, shared, store, intruder, sep, kInf);
    const Outcome y = PlanPassage(store, fresh, store, intruder, sep, kInf);
    EXPECT_EQ(x.min_m, y.min_m);
    EXPECT_EQ(x.violations, y.violations);
    EXPECT_EQ(store.BoxGap(shared, store, intruder), store.BoxGap(fresh, store, intruder));
  }
}

}  // namespace
}  // namespace uavcr::shield_internal
