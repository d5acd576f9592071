// Our detector against BlueSky's own state-based detector (SPEC §2): 30 snapshots in
// ../shared/testdata/bluesky_statebased_vectors.json, read at test time (skipped when the
// shared folder is absent, as in a user's clone).
//
// The file's "about": BlueSky measures distance on a flat earth (radius 6371 km, cosine of
// the mean latitude) and its tracks relative to true north; we project onto the WGS84
// tangent plane at the snapshot's centroid and convert tracks to the frame's grid. The two
// differ by well under a metre over these snapshots; pairs marked borderline lie within 1 m
// of R or 0.1 s of the look-ahead or of t = 0 and may go either way.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <utility>

#include "core/angles.h"
#include "core/detection.h"
#include "core/geodesy.h"
#include "tests/support/json_lite.h"

namespace uavcr {
namespace {

using test_support::Json;
using IdPair = std::pair<std::string, std::string>;

constexpr char kVectorsPath[] = UAVCR_SHARED_DIR "/testdata/bluesky_statebased_vectors.json";

IdPair Ordered(const std::string& a, const std::string& b) {
  return a < b ? IdPair{a, b} : IdPair{b, a};
}

// Centroid of a snapshot: mean latitude, circular mean of the longitudes (a snapshot across
// the antimeridian has its centre near +-180, not near 0).
GeoPoint Centroid(const Json& uavs) {
  double lat = 0.0, s = 0.0, c = 0.0;
  for (const Json& u : uavs.AsArray()) {
    lat += u["lat_deg"].AsNumber();
    s += std::sin(u["lon_deg"].AsNumber() * kDegToRad);
    c += std::cos(u["lon_deg"].AsNumber() * kDegToRad);
  }
  return {lat / uavs.size(), std::atan2(s, c) * kRadToDeg, 0.0};
}

Traffic ToTraffic(const Json& uavs) {
  Traffic t;
  t.origin = Centroid(uavs);
  const LocalFrame frame(t.origin);
  for (const Json& u : uavs.AsArray()) {
    const GeoPoint at{u["lat_deg"].AsNumber(), u["lon_deg"].AsNumber(), u["alt_m"].AsNumber()};
    const LocalPoint p = frame.ToLocal(at);
    UavState s;
    s.id = u["id"].AsString();
    s.east_m = p.east_m;
    s.north_m = p.north_m;
    s.alt_m = p.alt_m;
    s.track_deg = frame.TrackToLocal(at, u["track_deg"].AsNumber());
    s.intended_track_deg = s.track_deg;
    s.speed_mps = u["ground_speed_mps"].AsNumber();
    s.vertical_speed_mps = u["vertical_speed_mps"].AsNumber();
    t.uavs.push_back(s);
  }
  return t;
}

// Relative geometry of one pair as BlueSky computes it (geo.kwikqdrdist): a flat earth of
// radius 6371 km with the cosine of the pair's mean latitude, true tracks. Emulated here only,
// to check that ComputePair applies BlueSky's rules; the library uses the WGS84 frame.
constexpr double kBlueSkyEarthRadiusM = 6371000.0;

UavState TrueTrackUav(const Json& u, double east_m, double north_m) {
  UavState s;
  s.id = u["id"].AsString();
  s.east_m = east_m;
  s.north_m = north_m;
  s.alt_m = u["alt_m"].AsNumber();
  s.track_deg = u["track_deg"].AsNumber();
  s.speed_mps = u["ground_speed_mps"].AsNumber();
  s.vertical_speed_mps = u["vertical_speed_mps"].AsNumber();
  return s;
}

std::pair<UavState, UavState> BlueSkyFlatPair(const Json& a, const Json& b) {
  const double dlat = (b["lat_deg"].AsNumber() - a["lat_deg"].AsNumber()) * kDegToRad;
  const double dlon = WrapDeg180(b["lon_deg"].AsNumber() - a["lon_deg"].AsNumber()) * kDegToRad;
  const double cos_mean =
      std::cos(0.5 * (a["lat_deg"].AsNumber() + b["lat_deg"].AsNumber()) * kDegToRad);
  return {TrueTrackUav(a, 0.0, 0.0),
          TrueTrackUav(b, kBlueSkyEarthRadiusM * dlon * cos_mean, kBlueSkyEarthRadiusM * dlat)};
}

// Largest relative error of BlueSky's sphere against the WGS84 meridional (M) and prime
// vertical (N) radii of curvature at a latitude: 0.56% north-south at the equator.
double SphereScaleError(double lat_deg) {
  const double e2 = kWgs84F * (2.0 - kWgs84F);
  const double s = std::sin(lat_deg * kDegToRad);
  const double w = 1.0 - e2 * s * s;
  const double m = kWgs84A * (1.0 - e2) / (w * std::sqrt(w));
  const double n = kWgs84A / std::sqrt(w);
  return std::max(std::abs(kBlueSkyEarthRadiusM / m - 1.0),
                  std::abs(kBlueSkyEarthRadiusM / n - 1.0));
}

// The same pair built from exact WGS84 geodesics (Vincenty) instead: b placed at the
// geodesic distance and azimuth from a, and b's track turned into a's north by the meridian
// convergence along the geodesic (the forward azimuth at b minus the one at a).
std::pair<UavState, UavState> GeodesicPair(const Json& a, const Json& b) {
  const GeoPoint ga{a["lat_deg"].AsNumber(), a["lon_deg"].AsNumber(), 0.0};
  const GeoPoint gb{b["lat_deg"].AsNumber(), b["lon_deg"].AsNumber(), 0.0};
  double s = 0.0, az_ab = 0.0, az_ba = 0.0;
  EXPECT_TRUE(VincentyInverse(ga, gb, &s, &az_ab));
  EXPECT_TRUE(VincentyInverse(gb, ga, nullptr, &az_ba));
  const double convergence = AngleDiffDeg(az_ba + 180.0, az_ab);
  UavState ub = TrueTrackUav(b, s * std::sin(az_ab * kDegToRad), s * std::cos(az_ab * kDegToRad));
  ub.track_deg = WrapDeg360(ub.track_deg - convergence);
  return {TrueTrackUav(a, 0.0, 0.0), ub};
}

class BlueSkyVectorsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::ifstream in(kVectorsPath);
    if (!in) GTEST_SKIP() << "no shared test data at " << kVectorsPath;
    std::stringstream text;
    text << in.rdbuf();
    root_ = Json::Parse(text.str());
  }
  Json root_;
};

TEST_F(BlueSkyVectorsTest, FileDescribesItsDistanceModel) {
  const std::string about = root_["about"].AsString();
  EXPECT_NE(about.find("flat earth"), std::string::npos);
  EXPECT_NE(about.find("borderline"), std::string::npos);
  EXPECT_EQ(root_["cases"].size(), 30u);
}

struct Expected {
  double t_cpa_s, d_cpa_m, t_in_s;
  bool borderline;
};

struct Case {
  std::string name;
  SeparationParams params;
  std::map<std::string, const Json*> uav_by_id;
  std::map<IdPair, Expected> conflicts;
  std::set<IdPair> los;

  bool Borderline(const IdPair& key) const {
    const auto it = conflicts.find(key);
    return it != conflicts.end() && it->second.borderline;
  }
};

Case ReadCase(const Json& cs) {
  Case c;
  c.name = cs["name"].AsString();
  c.params.radius_m = cs["r_m"].AsNumber();
  c.params.half_height_m = cs["half_height_m"].AsNumber();
  c.params.lookahead_s = cs["lookahead_s"].AsNumber();
  for (const Json& u : cs["uavs"].AsArray()) c.uav_by_id[u["id"].AsString()] = &u;
  for (const Json& x : cs["conflicts"].AsArray()) {
    c.conflicts[Ordered(x["a"].AsString(), x["b"].AsString())] = {
        x["t_cpa_s"].AsNumber(), x["d_cpa_m"].AsNumber(), x["t_in_s"].AsNumber(),
        x["borderline"].AsBool()};
  }
  for (const Json& p : cs["los_pairs"].AsArray())
    c.los.insert(Ordered(p[0].AsString(), p[1].AsString()));
  return c;
}

std::string Name(const IdPair& key) { return key.first + "-" + key.second; }

// The whole pipeline (WGS84 frame at the centroid, TrackToLocal, grid detection) finds the
// conflicts and LoS pairs BlueSky finds.
TEST_F(BlueSkyVectorsTest, SameConflictAndLosPairsAsBlueSky) {
  int conflicts = 0, los = 0;
  for (const Json& cs : root_["cases"].AsArray()) {
    const Case c = ReadCase(cs);
    SCOPED_TRACE(c.name);
    const Traffic traffic = ToTraffic(cs["uavs"]);
    std::set<IdPair> ours, our_los;
    for (const Conflict& x : DetectConflicts(traffic, c.params)) {
      ours.insert(Ordered(traffic.uavs[x.a].id, traffic.uavs[x.b].id));
    }
    for (const Conflict& x : DetectLos(traffic, c.params)) {
      our_los.insert(Ordered(traffic.uavs[x.a].id, traffic.uavs[x.b].id));
    }
    for (const IdPair& key : ours) {
      EXPECT_TRUE(c.conflicts.count(key)) << "conflict " << Name(key) << " not BlueSky's";
    }
    for (const auto& [key, e] : c.conflicts) {
      EXPECT_TRUE(ours.count(key) || e.borderline) << "BlueSky conflict " << Name(key) << " missed";
    }
    for (const IdPair& key : our_los) {
      EXPECT_TRUE(c.los.count(key) || c.Borderline(key)) << "LoS " << Name(key) << " not BlueSky's";
    }
    for (const IdPair& key : c.los) {
      EXPECT_TRUE(our_los.count(key) || c.Borderline(key))
          << "BlueSky LoS " << Name(key) << " missed";
    }
    conflicts += static_cast<int>(ours.size());
    los += static_cast<int>(our_los.size());
  }
  EXPECT_GT(conflicts, 580);  // the file has 593 conflicts (4 borderline) and 283 LoS pairs
  EXPECT_GT(los, 270);
}

// ComputePair applies BlueSky's rules: given BlueSky's own relative geometry for every pair of
// every snapshot, it reproduces BlueSky's verdicts and numbers.
TEST_F(BlueSkyVectorsTest, CpaRulesReproduceBlueSkyOnItsOwnDistanceModel) {
  double worst[3] = {0, 0, 0};
  int compared = 0;
  for (const Json& cs : root_["cases"].AsArray()) {
    const Case c = ReadCase(cs);
    SCOPED_TRACE(c.name);
    for (auto i = c.uav_by_id.begin(); i != c.uav_by_id.end(); ++i) {
      for (auto j = std::next(i); j != c.uav_by_id.end(); ++j) {
        const IdPair key = Ordered(i->first, j->first);
        const auto [a, b] = BlueSkyFlatPair(*i->second, *j->second);
        const PairGeometry g = ComputePair(a, b, c.params);
        const auto it = c.conflicts.find(key);
        if (it == c.conflicts.end()) {
          EXPECT_FALSE(g.conflict) << Name(key);
          EXPECT_FALSE(g.los) << Name(key);
          continue;
        }
        const Expected& e = it->second;
        if (!e.borderline) {
          EXPECT_TRUE(g.conflict) << Name(key);
          EXPECT_EQ(g.los, c.los.count(key) > 0) << Name(key);
        }
        EXPECT_NEAR(g.t_cpa_s, e.t_cpa_s, 0.05) << Name(key);
        EXPECT_NEAR(g.d_cpa_m, e.d_cpa_m, 1.0) << Name(key);
        EXPECT_NEAR(g.t_in_s, e.t_in_s, 0.05) << Name(key);
        worst[0] = std::max(worst[0], std::abs(g.t_cpa_s - e.t_cpa_s));
        worst[1] = std::max(worst[1], std::abs(g.d_cpa_m - e.d_cpa_m));
        worst[2] = std::max(worst[2], std::abs(g.t_in_s - e.t_in_s));
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 593);
  std::printf("BlueSky distance model: worst |dt_cpa| %.4f s, |dd_cpa| %.4f m, |dt_in| %.4f s\n",
              worst[0], worst[1], worst[2]);
}

// The numbers of the pipeline, against the same rules on exact WGS84 geodesics (Vincenty).
// Not against the file's numbers directly: BlueSky's sphere of 6371 km is up to 0.56% off
// the WGS84 radii of curvature at these latitudes (SphereScaleError), so
// its relative positions of UAVs a few km apart are off by metres: up to 2.8 m in d_cpa and
// 0.9 s in t_in on this file (the file's "well under a metre" holds for separations of a
// few hundred metres only). The test above shows that, on BlueSky's geometry, our rules
// give BlueSky's numbers; this one that our geometry is the exact one.
TEST_F(BlueSkyVectorsTest, CpaNumbersMatchGeodesicReference) {
  double worst[3] = {0, 0, 0}, worst_file[3] = {0, 0, 0};
  for (const Json& cs : root_["cases"].AsArray()) {
    const Case c = ReadCase(cs);
    SCOPED_TRACE(c.name);
    const Traffic traffic = ToTraffic(cs["uavs"]);
    for (const Conflict& x : DetectConflicts(traffic, c.params)) {
      const IdPair key = Ordered(traffic.uavs[x.a].id, traffic.uavs[x.b].id);
      const auto [a, b] = GeodesicPair(*c.uav_by_id.at(traffic.uavs[x.a].id),
                                       *c.uav_by_id.at(traffic.uavs[x.b].id));
      const PairGeometry ref = ComputePair(a, b, c.params);
      const PairGeometry& g = x.geometry;
      EXPECT_NEAR(g.t_cpa_s, ref.t_cpa_s, 0.01) << Name(key);
      EXPECT_NEAR(g.d_cpa_m, ref.d_cpa_m, 0.05) << Name(key);
      EXPECT_NEAR(g.t_in_s, ref.t_in_s, 0.01) << Name(key);
      worst[0] = std::max(worst[0], std::abs(g.t_cpa_s - ref.t_cpa_s));
      worst[1] = std::max(worst[1], std::abs(g.d_cpa_m - ref.d_cpa_m));
      worst[2] = std::max(worst[2], std::abs(g.t_in_s - ref.t_in_s));
      const Expected& e = c.conflicts.at(key);
      // What is left against the file is BlueSky's scale error: a relative position off by
      // a fraction k moves the miss distance by at most k times the distance.
      const double k = SphereScaleError(traffic.origin.lat_deg);
      EXPECT_LE(std::abs(g.d_cpa_m - e.d_cpa_m), k * g.distance_m + 0.05) << Name(key);
      worst_file[0] = std::max(worst_file[0], std::abs(g.t_cpa_s - e.t_cpa_s));
      worst_file[1] = std::max(worst_file[1], std::abs(g.d_cpa_m - e.d_cpa_m));
      worst_file[2] = std::max(worst_file[2], std::abs(g.t_in_s - e.t_in_s));
    }
  }
  std::printf("geodesic reference: worst |dt_cpa| %.4f s, |dd_cpa| %.4f m, |dt_in| %.4f s\n",
              worst[0], worst[1], worst[2]);
  std::printf("BlueSky file:       worst |dt_cpa| %.4f s, |dd_cpa| %.4f m, |dt_in| %.4f s\n",
              worst_file[0], worst_file[1], worst_file[2]);
}

}  // namespace
}  // namespace uavcr
