#include "io/scenario_file.h"

#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "absl/strings/str_cat.h"
#include "core/scenario.h"
#include "io/message_json.h"
#include "io/uav_mapping.h"
#include "tests/support/temp_dir.h"

namespace uavcr::io {
namespace {

using google::protobuf::util::MessageDifferencer;

std::vector<Scenario> SomeScenarios() {
  std::vector<Scenario> s = EvalScenarios(4, 3, 11, 1);
  s[0].traffic.uavs[1].vertical_speed_mps = 1.5;
  s[0].traffic.uavs[2].intended_track_deg = 33.0;
  // A two-leg route (generated UAVs carry one leg 10 km ahead) and one without a route.
  s[1].traffic.uavs[0].route.push_back(Waypoint{-700.0, 2500.0, 120.0});
  s[2].traffic.uavs[3].route.clear();
  return s;
}

TEST(ScenarioFileTest, ProtoToJsonToProtoIsExact) {
  for (const Scenario& s : SomeScenarios()) {
    const v1::Scenario proto = ScenarioToProto(s);
    v1::Scenario back;
    ASSERT_TRUE(JsonToMessage(MessageToJson(proto), &back).ok());
    EXPECT_TRUE(MessageDifferencer::Equals(proto, back)) << MessageToJson(proto);
  }
}

TEST(ScenarioFileTest, FileRoundTripKeepsEveryStateToTheProjectionsPrecision) {
  test_support::ScopedTempDir dir("uavcr-proto-io");
  const std::string path = (dir.path() / "set.json").string();
  const std::vector<Scenario> in = SomeScenarios();
  ASSERT_TRUE(WriteScenarioFile(path, in).ok());
  auto out = ReadScenarioFile(path);
  ASSERT_TRUE(out.ok()) << out.status();
  ASSERT_EQ(out->size(), in.size());
  for (size_t k = 0; k < in.size(); ++k) {
    const Scenario& a = in[k];
    const Scenario& b = (*out)[k];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.seed, b.seed);
    EXPECT_EQ(a.traffic.origin.lat_deg, b.traffic.origin.lat_deg);
    EXPECT_EQ(a.traffic.origin.lon_deg, b.traffic.origin.lon_deg);
    ASSERT_EQ(a.traffic.size(), b.traffic.size());
    for (int i = 0; i < a.traffic.size(); ++i) {
      const UavState& u = a.traffic.uavs[i];
      const UavState& v = b.traffic.uavs[i];
      EXPECT_EQ(u.id, v.id);
      EXPECT_NEAR(u.east_m, v.east_m, 1e-6);
      EXPECT_NEAR(u.north_m, v.north_m, 1e-6);
      EXPECT_NEAR(u.alt_m, v.alt_m, 1e-6);
      EXPECT_NEAR(u.track_deg, v.track_deg, 1e-9);
      EXPECT_NEAR(u.intended_track_deg, v.intended_track_deg, 1e-9);
      EXPECT_EQ(u.speed_mps, v.speed_mps);
      EXPECT_EQ(u.vertical_speed_mps, v.vertical_speed_mps);
      EXPECT_EQ(u.cooperative, v.cooperative);
      ASSERT_EQ(u.route.size(), v.route.size()) << u.id;
      for (size_t w = 0; w < u.route.size(); ++w) {
        EXPECT_NEAR(u.route[w].east_m, v.route[w].east_m, 1e-6);
        EXPECT_NEAR(u.route[w].north_m, v.route[w].north_m, 1e-6);
        EXPECT_NEAR(u.route[w].alt_m, v.route[w].alt_m, 1e-6);
      }
    }
    ASSERT_EQ(a.intended.size(), b.intended.size());
    for (size_t c = 0; c < a.intended.size(); ++c) {
      EXPECT_EQ(a.intended[c].target, b.intended[c].target);
      EXPECT_EQ(a.intended[c].intruder, b.intended[c].intruder);
      EXPECT_EQ(a.intended[c].severity, b.intended[c].severity);
      EXPECT_EQ(a.intended[c].cpa_m, b.intended[c].cpa_m);
    }
  }
  EXPECT_EQ((*out)[1].traffic.uavs[0].route.size(), 2u);
  EXPECT_TRUE((*out)[2].traffic.uavs[3].route.empty());
  // The last UAV of each scenario was generated non-cooperative.
  EXPECT_FALSE((*out)[0].traffic.uavs.back().cooperative);
  EXPECT_TRUE((*out)[0].traffic.uavs.front().cooperative);
}

TEST(ScenarioFileTest, ASingleScenarioFileIsAccepted) {
  const Scenario s = SomeScenarios()[1];
  auto out = ScenariosFromJson(MessageToJson(ScenarioToProto(s)));
  ASSERT_TRUE(out.ok()) << out.status();
  ASSERT_EQ(out->size(), 1u);
  EXPECT_EQ((*out)[0].traffic.size(), s.traffic.size());
}

TEST(ScenarioFileTest, ErrorsNameTheScenarioUavAndField) {
  v1::Scenario p = ScenarioToProto(SomeScenarios()[0]);
  p.set_name("bad");
  p.mutable_uavs(2)->set_ground_speed_mps(-2.0);
  auto r = ScenarioFromProto(p);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(
      r.status().message().find("scenario \"bad\" uav[2] \"U2\": ground_speed_mps=-2 is negative"),
      std::string::npos)
      << r.status();

  p = ScenarioToProto(SomeScenarios()[0]);
  p.mutable_uavs(1)->set_id("U0");
  r = ScenarioFromProto(p);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("repeats uav[0]"), std::string::npos) << r.status();

  p = ScenarioToProto(SomeScenarios()[0]);
  p.mutable_intended(0)->set_target_id("nobody");
  EXPECT_FALSE(ScenarioFromProto(p).ok());

  EXPECT_FALSE(ScenariosFromJson("{\"scenarios\": [{\"bogus\": 1}]}").ok());
  EXPECT_FALSE(ScenariosFromJson("not json").ok());
  // A single scenario with a typo is reported as a Scenario, naming the bad field.
  const auto typo = ScenariosFromJson(R"({"name": "x", "uavz": []})");
  ASSERT_FALSE(typo.ok());
  EXPECT_NE(typo.status().message().find("uavcr.v1.Scenario:"), std::string::npos) << typo.status();
  EXPECT_NE(typo.status().message().find("uavz"), std::string::npos) << typo.status();
  EXPECT_FALSE(ReadScenarioFile("/nonexistent/file.json").ok());
}

// Routes of a scenario file are validated as the server's are: latitude 91, NaN, 1e7 m, a
// waypoint 400 km away, 1,001 waypoints and an empty waypoint {} (0,0) are refused; so are a
// latitude or longitude of the UAV itself out of range.
struct BadRoute {
  const char* name;
  std::function<void(v1::UavState*)> spoil;
  const char* message;
};
void PrintTo(const BadRoute& b, std::ostream* os) { *os << b.name; }

class ScenarioFileRouteTest : public testing::TestWithParam<BadRoute> {};

TEST_P(ScenarioFileRouteTest, IsRefusedNamingScenarioUavWaypointAndField) {
  // Two scenarios, the bad route in the second one's uav[2], as a file may have it; and
  // the same in the first one, whose errors carry the same prefix.
  for (int bad : {1, 0}) {
    v1::ScenarioSet set;
    for (const Scenario& s : SomeScenarios()) *set.add_scenarios() = ScenarioToProto(s);
    v1::Scenario* p = set.mutable_scenarios(bad);
    p->set_name("bad");
    v1::UavState* u = p->mutable_uavs(2);
    ASSERT_EQ(u->route_size(), 1);
    GetParam().spoil(u);
    auto r = ScenariosFromJson(MessageToJson(set));
    ASSERT_FALSE(r.ok()) << GetParam().name;
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(r.status().message().find(
                  absl::StrCat("scenario \"bad\" uav[2] \"U2\": ", GetParam().message)),
              std::string::npos)
        << r.status();
  }
}

v1::GeoPoint* AddWaypoint(v1::UavState* u, double lat, double lon, double alt) {
  v1::GeoPoint* w = u->add_route();
  w->set_latitude_deg(lat);
  w->set_longitude_deg(lon);
  w->set_altitude_m(alt);
  return w;
}

INSTANTIATE_TEST_SUITE_P(
    BadRoutes, ScenarioFileRouteTest,
    testing::Values(
        BadRoute{"Lat91", [](v1::UavState* u) { AddWaypoint(u, 91.0, 2.2, 100.0); },
                 "route[1].latitude_deg=91 is outside [-90, 90] degrees"},
        BadRoute{"NanLon",
                 [](v1::UavState* u) { u->mutable_route(0)->set_longitude_deg(std::nan("")); },
                 "route[0].longitude_deg=nan is not finite"},
        BadRoute{"Alt1e7", [](v1::UavState* u) { u->mutable_route(0)->set_altitude_m(1e7); },
                 "route[0].altitude_m=1e+07 is outside [-500, 20000] m"},
        // 3.6 deg of latitude north of the origin (41.4, 2.15): about 400 km.
        BadRoute{"Far", [](v1::UavState* u) { AddWaypoint(u, 45.0, 2.15, 100.0); },
                 "route[1] is 399.9 km from the frame origin (lat 41.4, lon 2.15), more "
                 "than the limit of 100 km"},
        BadRoute{"Empty", [](v1::UavState* u) { u->add_route(); },
                 "route[1] is 4"},  // 0,0 is ~4,600 km from the origin
        BadRoute{"Many",
                 [](v1::UavState* u) {
                   for (int k = 0; k < 1000; ++k) *u->add_route() = u->route(0);
                 },
                 "route has 1001 waypoints, more than the limit of 1000"},
        // The state's own position, in the same words.
        BadRoute{"StateLat91", [](v1::UavState* u) { u->set_latitude_deg(91.0); },
                 "latitude_deg=91 is outside [-90, 90] degrees"},
        BadRoute{"StateLon200", [](v1::UavState* u) { u->set_longitude_deg(200.0); },
                 "longitude_deg=200 is outside [-180, 180] degrees"}),
    [](const testing::TestParamInfo<BadRoute>& info) { return std::string(info.param.name); });

TEST(ScenarioFileTest, RoutesAtTheLimitsLoad) {
  v1::Scenario p = ScenarioToProto(SomeScenarios()[0]);
  v1::UavState* u = p.mutable_uavs(2);
  while (u->route_size() < 1000) *u->add_route() = u->route(0);
  u->mutable_route(1)->set_altitude_m(20000.0);
  u->mutable_route(2)->set_altitude_m(-500.0);
  // 99 km north of the origin.
  const GeoPoint north = VincentyDirect(GeoFromProto(p.origin()), 0.0, 99e3);
  u->mutable_route(3)->set_latitude_deg(north.lat_deg);
  u->mutable_route(3)->set_longitude_deg(north.lon_deg);
  auto r = ScenarioFromProto(p);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->traffic.uavs[2].route.size(), 1000u);
}

TEST(MessageJsonTest, UnknownFieldsAreRejectedUnlessAskedToIgnore) {
  v1::GeoPoint p;
  const std::string json = R"({"latitude_deg": 41.5, "altitude_ft": 3})";
  const absl::Status strict = JsonToMessage(json, &p);
  EXPECT_EQ(strict.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(strict.message().find("uavcr.v1.GeoPoint"), std::string::npos) << strict;
  ASSERT_TRUE(JsonToMessage(json, &p, UnknownFields::kIgnore).ok());
  EXPECT_EQ(p.latitude_deg(), 41.5);
}

}  // namespace
}  // namespace uavcr::io
