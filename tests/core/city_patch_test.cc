#include "core/city_patch.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "core/angles.h"
#include "core/cpa.h"
#include "core/episode.h"
#include "core/mvp.h"
#include "core/simulator.h"

namespace uavcr {
namespace {

TEST(CityPatchTest, PlacesTheUavsInADiscOfTheDensitysArea) {
  PatchParams p;
  p.uavs = 10;
  p.density_per_km2 = 4.0;
  // 10 UAVs at 4 a square kilometre: 2.5 km^2, a disc of 892 m radius.
  const double disc_m = std::sqrt(2.5e6 / kPi);
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const Scenario s = GeneratePatch(p, seed);
    ASSERT_EQ(s.traffic.size(), 10);
    EXPECT_EQ(s.name.rfind("patch-n10-", 0), 0u) << s.name;
    for (const UavState& u : s.traffic.uavs) {
      EXPECT_LE(std::hypot(u.east_m, u.north_m), disc_m + 1e-9);
      EXPECT_GE(u.speed_mps, p.spd_min_mps);
      EXPECT_LT(u.speed_mps, p.spd_max_mps);
      EXPECT_EQ(u.alt_m, p.reference.alt_m);
      EXPECT_EQ(u.intended_track_deg, u.track_deg);
      ASSERT_EQ(u.route.size(), 1u);
    }
  }
}

TEST(CityPatchTest, NoPairStartsInConflictWithinTheClearTime) {
  PatchParams p;
  p.uavs = 12;
  p.density_per_km2 = kPatchMaxDensityPerKm2;
  SeparationParams check;
  check.lookahead_s = p.clear_s;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const Scenario s = GeneratePatch(p, seed);
    for (int a = 0; a < s.traffic.size(); ++a) {
      for (int b = a + 1; b < s.traffic.size(); ++b) {
        const PairGeometry g = ComputePair(s.traffic.uavs[a], s.traffic.uavs[b], check);
        EXPECT_FALSE(g.conflict) << "seed " << seed << " pair " << a << "," << b;
        EXPECT_GE(g.distance_m, p.radius_m);
      }
    }
  }
}

TEST(CityPatchTest, SameSeedSameTrafficAndTheLastUavsAreNonCooperative) {
  PatchParams p;
  p.uavs = 5;
  p.non_cooperative = 2;
  const Scenario a = GeneratePatch(p, 77);
  const Scenario b = GeneratePatch(p, 77);
  const Scenario c = GeneratePatch(p, 78);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(a.traffic.uavs[i].east_m, b.traffic.uavs[i].east_m);
    EXPECT_EQ(a.traffic.uavs[i].track_deg, b.traffic.uavs[i].track_deg);
    EXPECT_EQ(a.traffic.uavs[i].cooperative, i < 3);
  }
  EXPECT_NE(a.traffic.uavs[0].east_m, c.traffic.uavs[0].east_m);
}

// The point of a patch: unplanned conflicts. Unmitigated, most patches of the default density
// lose separation within an episode.
TEST(CityPatchTest, MostPatchesOfTheDefaultDensityLoseSeparationUnmitigated) {
  PatchParams p;
  p.uavs = 6;
  int with_los = 0;
  const NonePolicy none;
  for (uint64_t seed = 1; seed <= 100; ++seed) {
    const EpisodeStats st = RunEpisode(GeneratePatch(p, seed).traffic, none, SimOptions{}).stats;
    with_los += st.los_events > 0 ? 1 : 0;
  }
  EXPECT_GT(with_los, 50);
}

TEST(CityPatchTest, RefusesInconsistentParameters) {
  PatchParams p;
  p.uavs = 1;
  EXPECT_THROW(GeneratePatch(p, 1), std::invalid_argument);
  p.uavs = 4;
  p.density_per_km2 = kPatchMaxDensityPerKm2 * 2;
  EXPECT_THROW(GeneratePatch(p, 1), std::invalid_argument);
  p.density_per_km2 = 0.0;
  EXPECT_THROW(GeneratePatch(p, 1), std::invalid_argument);
  p.density_per_km2 = 4.0;
  p.non_cooperative = 5;
  EXPECT_THROW(GeneratePatch(p, 1), std::invalid_argument);
}

}  // namespace
}  // namespace uavcr
