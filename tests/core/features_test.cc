#include "core/features.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/angles.h"
#include "core/geodesy.h"
#include "core/scenario.h"

namespace uavcr {
namespace {

UavState Uav(double east, double north, double track, double speed, double intended) {
  UavState u;
  u.east_m = east;
  u.north_m = north;
  u.alt_m = 100.0;
  u.track_deg = track;
  u.speed_mps = speed;
  u.intended_track_deg = intended;
  return u;
}

TEST(FeaturesTest, NamesAndDimensions) {
  EXPECT_EQ(FeatureSetName(FeatureSet::kPaper), "paper");
  EXPECT_EQ(FeatureSetName(FeatureSet::kRelative), "relative");
  EXPECT_EQ(ParseFeatureSet("paper"), FeatureSet::kPaper);
  EXPECT_EQ(ParseFeatureSet("relative"), FeatureSet::kRelative);
  EXPECT_FALSE(ParseFeatureSet("absolute").has_value());
  EXPECT_EQ(FeatureDim(FeatureSet::kPaper), 4);
  EXPECT_EQ(FeatureDim(FeatureSet::kRelative), 5 + kRelativeSlots * 9);
}

TEST(FeaturesTest, PaperFeaturesAtTheOrigin) {
  Traffic traffic;
  traffic.origin = {41.4, 2.15, 0.0};
  traffic.uavs = {Uav(0.0, 0.0, 90.0, 15.0, 90.0), Uav(1000.0, 0.0, 0.0, 7.5, 0.0)};
  const ConflictGraph graph(2, {});
  const FeatureMatrix f = ComputeFeatures(FeatureSet::kPaper, graph, traffic, {0, 1}, {});
  ASSERT_EQ(f.rows(), 2);
  EXPECT_NEAR(f(0, 0), 41.4 / 180.0 + 0.5, 1e-6);
  EXPECT_NEAR(f(0, 1), 2.15 / 360.0 + 0.5, 1e-6);
  EXPECT_NEAR(f(0, 2), 0.25, 1e-6);
  EXPECT_NEAR(f(0, 3), 1.0, 1e-6);
  // 1 km east: about 0.012 deg of longitude further.
  EXPECT_NEAR((f(1, 1) - f(0, 1)) * 360.0, 1000.0 / (111320.0 * std::cos(41.4 * kDegToRad)), 2e-4);
  EXPECT_NEAR(f(1, 3), 0.5, 1e-6);
}

TEST(FeaturesTest, RelativeFeaturesOfAHandComputedCase) {
  // Ownship flies east; a head-on intruder 500 m ahead, and one 100 m to its right, a bit
  // faster, already in LoS (t_cpa = 0).
  Traffic traffic;
  traffic.uavs = {Uav(0.0, 0.0, 90.0, 10.0, 80.0), Uav(500.0, 0.0, 270.0, 10.0, 270.0),
                  Uav(0.0, -100.0, 90.0, 11.0, 90.0)};
  traffic.uavs[1].cooperative = false;
  SeparationParams sep;
  sep.lookahead_s = 30.0;
  const ConflictGraph graph = BuildConflictGraph(traffic, sep);
  ASSERT_EQ(graph.Degree(0), 2);
  const FeatureMatrix f = ComputeFeatures(FeatureSet::kRelative, graph, traffic, {0}, sep);
  ASSERT_EQ(f.rows(), 1);
  ASSERT_EQ(f.cols(), FeatureDim(FeatureSet::kRelative));
  const float expected_own[5] = {10.0f / 15.0f, static_cast<float>(std::sin(10.0 * kDegToRad)),
                                 static_cast<float>(std::cos(10.0 * kDegToRad)), 0.5f, 0.0f};
  for (int c = 0; c < 5; ++c) EXPECT_NEAR(f(0, c), expected_own[c], 1e-6) << c;
  // Slot 0: the LoS pair (t_cpa 0 < 25).
  const float slot0[9] = {
      0.0f, 100.0f / 240.0f, 1.0f / 15.0f, 0.0f, 0.0f, 100.0f / 240.0f, 1.0f, 0.0f, 1.0f};
  // Slot 1: head-on, closing at 20 m/s, CPA 0 m after 25 s; non-cooperative.
  const float slot1[9] = {
      500.0f / 240.0f, 0.0f, -20.0f / 15.0f, 0.0f, 25.0f / 30.0f, 0.0f, 0.0f, 1.0f, 1.0f};
  for (int c = 0; c < 9; ++c) {
    EXPECT_NEAR(f(0, 5 + c), slot0[c], 1e-5) << "slot 0 col " << c;
    EXPECT_NEAR(f(0, 14 + c), slot1[c], 1e-5) << "slot 1 col " << c;
  }
  for (int c = 23; c < f.cols(); ++c) EXPECT_EQ(f(0, c), 0.0f) << c;
}

TEST(FeaturesTest, SlotsKeepTheEarliestConflictsInOrder) {
  // Six intruders converging on the ownship at different times: four slots, by t_cpa.
  Traffic traffic;
  traffic.uavs = {Uav(0.0, 0.0, 0.0, 10.0, 0.0)};
  const double distances[6] = {700.0, 300.0, 900.0, 500.0, 400.0, 800.0};
  for (int k = 0; k < 6; ++k) {
    const double bearing = 30.0 + 55.0 * k;
    const Eigen::Vector2d p = VelocityFromTrack(bearing, distances[k]);
    // Aim at where the ownship will be when the intruder arrives at 12 m/s.
    const double t = distances[k] / 12.0;
    const Eigen::Vector2d aim = Eigen::Vector2d(0.0, 10.0 * t) - p;
    traffic.uavs.push_back(Uav(p.x(), p.y(), TrackFromVelocity(aim), aim.norm() / t, 0.0));
  }
  SeparationParams sep;
  sep.lookahead_s = 120.0;
  const ConflictGraph graph = BuildConflictGraph(traffic, sep);
  ASSERT_EQ(graph.Degree(0), 6);
  const FeatureMatrix f = ComputeFeatures(FeatureSet::kRelative, graph, traffic, {0}, sep);
  for (int s = 0; s < kRelativeSlots; ++s) EXPECT_EQ(f(0, 5 + 9 * s + 8), 1.0f);
  for (int s = 1; s < kRelativeSlots; ++s) {
    EXPECT_LT(f(0, 5 + 9 * (s - 1) + 4), f(0, 5 + 9 * s + 4)) << s;
  }
  // The four nearest (300, 400, 500, 700 m) are kept.
  EXPECT_NEAR(std::hypot(f(0, 5 + 9 * 3), f(0, 5 + 9 * 3 + 1)) * 240.0, 700.0, 0.1);
}

// A compound conflict of six UAVs in a scene frame (east/north metres around the scene
// centre): conflicts at several times, one pair in LoS, deviations from the intended tracks.
std::vector<UavState> Scene() {
  std::vector<UavState> scene;
  UavState own = Uav(0.0, 0.0, 20.0, 12.0, 5.0);
  scene.push_back(own);
  scene.push_back(*CreConf(own, 90.0, 50.0, 6.0, 240.0, 9.0));
  scene.push_back(*CreConf(own, 180.0, 100.0, 10.0, 240.0, 14.0));
  scene.push_back(*CreConf(own, -45.0, 150.0, 3.0, 240.0, 11.0));
  scene.push_back(*CreConf(scene[1], 135.0, 20.0, 8.0, 240.0, 6.0));
  const Eigen::Vector2d p = VelocityFromTrack(250.0, 150.0);
  scene.push_back(Uav(p.x(), p.y(), 300.0, 8.0, 330.0));
  scene[1].intended_track_deg = scene[1].track_deg + 25.0;
  scene[3].cooperative = false;
  return scene;
}

// The scene placed at `center`, turned clockwise by `rotation_deg`, given in WGS84 and read
// back in a local frame whose origin is 3 km from the scene (as a service reference point).
Traffic Place(const GeoPoint& center, double rotation_deg) {
  const LocalFrame scene_frame(center);
  const GeoPoint origin = VincentyDirect(center, 40.0, 3000.0);
  const LocalFrame frame(origin);
  Traffic traffic;
  traffic.origin = origin;
  for (const UavState& s : Scene()) {
    const Eigen::Vector2d p(s.east_m, s.north_m);
    const Eigen::Vector2d q = VelocityFromTrack(TrackFromVelocity(p) + rotation_deg, p.norm());
    const GeoPoint geo = scene_frame.ToGeo({q.x(), q.y(), s.alt_m});
    const double track_true = scene_frame.TrackToTrue(geo, s.track_deg + rotation_deg);
    const double intended_true = scene_frame.TrackToTrue(geo, s.intended_track_deg + rotation_deg);
    const LocalPoint local = frame.ToLocal(geo);
    UavState u = s;
    u.east_m = local.east_m;
    u.north_m = local.north_m;
    u.alt_m = local.alt_m;
    u.track_deg = WrapDeg360(frame.TrackToLocal(geo, track_true));
    u.intended_track_deg = WrapDeg360(frame.TrackToLocal(geo, intended_true));
    traffic.uavs.push_back(u);
  }
  return traffic;
}

struct PlaceCase {
  std::string name;
  GeoPoint center;
  double rotation_deg;
};

TEST(FeaturesTest, RelativeFeaturesAreInvariantToPlaceAndRotation) {
  SeparationParams sep;
  sep.lookahead_s = 20.0;
  const std::vector<int> nodes = {0, 1, 2, 3, 4, 5};
  const Traffic reference_traffic = Place({41.39, 2.17, 0.0}, 0.0);
  const ConflictGraph reference_graph = BuildConflictGraph(reference_traffic, sep);
  ASSERT_GE(reference_graph.Degree(0), 4);  // the ownship's slots are all used
  bool some_los = false;
  for (const Conflict& c : reference_graph.edges()) some_los |= c.geometry.los;
  ASSERT_TRUE(some_los);
  const FeatureMatrix reference =
      ComputeFeatures(FeatureSet::kRelative, reference_graph, reference_traffic, nodes, sep);
  const FeatureMatrix reference_paper =
      ComputeFeatures(FeatureSet::kPaper, reference_graph, reference_traffic, nodes, sep);

  const std::vector<PlaceCase> cases = {
      {"Barcelona rotated 37", {41.39, 2.17, 0.0}, 37.0},
      {"Sydney", {-33.87, 151.21, 0.0}, 0.0},
      {"Sydney rotated 250", {-33.87, 151.21, 0.0}, 250.0},
      {"69N", {69.0, 18.9, 0.0}, 0.0},
      {"69N rotated 123", {69.0, 18.9, 0.0}, 123.0},
      {"antimeridian", {10.0, 179.999, 0.0}, 301.0},
      {"equator", {0.0, -60.0, 0.0}, 90.0},
  };
  for (const PlaceCase& pc : cases) {
    const Traffic traffic = Place(pc.center, pc.rotation_deg);
    const ConflictGraph graph = BuildConflictGraph(traffic, sep);
    ASSERT_EQ(graph.edges().size(), reference_graph.edges().size()) << pc.name;
    for (size_t e = 0; e < graph.edges().size(); ++e) {
      ASSERT_EQ(graph.edges()[e].a, reference_graph.edges()[e].a) << pc.name;
      ASSERT_EQ(graph.edges()[e].b, reference_graph.edges()[e].b) << pc.name;
    }
    const FeatureMatrix f = ComputeFeatures(FeatureSet::kRelative, graph, traffic, nodes, sep);
    ASSERT_EQ(f.rows(), reference.rows());
    for (int r = 0; r < f.rows(); ++r) {
      for (int c = 0; c < f.cols(); ++c) {
        EXPECT_NEAR(f(r, c), reference(r, c), 1e-4) << pc.name << " row " << r << " col " << c;
      }
    }
    // The paper's set is tied to the place (or the heading): it must change.
    if (pc.center.lat_deg != 41.39) {
      const FeatureMatrix p = ComputeFeatures(FeatureSet::kPaper, graph, traffic, nodes, sep);
      EXPECT_GT((p - reference_paper).cwiseAbs().maxCoeff(), 1e-2) << pc.name;
    }
  }
}

TEST(FeaturesTest, RowsFollowTheUavNotItsIndex) {
  SeparationParams sep;
  sep.lookahead_s = 20.0;
  const Traffic traffic = Place({41.39, 2.17, 0.0}, 0.0);
  Traffic reversed = traffic;
  std::reverse(reversed.uavs.begin(), reversed.uavs.end());
  const int n = traffic.size();
  std::vector<int> nodes(n);
  for (int i = 0; i < n; ++i) nodes[i] = i;
  const FeatureMatrix a =
      ComputeFeatures(FeatureSet::kRelative, BuildConflictGraph(traffic, sep), traffic, nodes, sep);
  const FeatureMatrix b = ComputeFeatures(FeatureSet::kRelative, BuildConflictGraph(reversed, sep),
                                          reversed, nodes, sep);
  for (int i = 0; i < n; ++i) {
    for (int c = 0; c < a.cols(); ++c) EXPECT_NEAR(a(i, c), b(n - 1 - i, c), 1e-6) << i << " " << c;
  }
  // Deterministic.
  const FeatureMatrix again =
      ComputeFeatures(FeatureSet::kRelative, BuildConflictGraph(traffic, sep), traffic, nodes, sep);
  EXPECT_EQ((a - again).cwiseAbs().maxCoeff(), 0.0f);
}

TEST(FeaturesTest, RejectsBadNodes) {
  Traffic traffic;
  traffic.uavs = {Uav(0, 0, 0, 10, 0)};
  const ConflictGraph graph(1, {});
  EXPECT_THROW(ComputeFeatures(FeatureSet::kRelative, graph, traffic, {1}, {}), std::out_of_range);
  EXPECT_THROW(ComputeFeatures(FeatureSet::kRelative, ConflictGraph(2, {}), traffic, {0}, {}),
               std::invalid_argument);
}

}  // namespace
}  // namespace uavcr
