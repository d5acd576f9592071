#include "simclient/bluesky_scn.h"

#include <gtest/gtest.h>

#include <cmath>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "core/angles.h"
#include "core/route.h"
#include "simclient/atmosphere.h"
#include "simclient/fly.h"

namespace uavcr::sim {
namespace {

TEST(IsaTest, SeaLevelValuesAndCasTasRoundTrip) {
  const Atmosphere a = IsaAt(0.0);
  EXPECT_NEAR(a.pressure_pa, 101325.0, 1e-6);
  EXPECT_NEAR(a.density_kg_m3, 1.225, 1e-3);
  EXPECT_NEAR(a.temperature_k, 288.15, 1e-9);
  EXPECT_NEAR(TasToCas(15.0, 0.0), 15.0, 1e-3);
  // At 1000 m the ISA density ratio is 0.9075: CAS ~ TAS * sqrt(0.9075) at low speed.
  EXPECT_NEAR(TasToCas(15.0, 1000.0), 15.0 * std::sqrt(0.90748), 2e-3);
  for (double alt : {0.0, 100.0, 3000.0}) {
    for (double v : {0.0, 5.0, 15.0, 250.0}) {
      EXPECT_NEAR(CasToTas(TasToCas(v, alt), alt), v, 1e-9) << alt << " " << v;
    }
  }
  EXPECT_NEAR(MachToTas(1.0, 0.0), 340.294, 1e-2);
}

TEST(ScnTimeTest, FormatsAndParses) {
  EXPECT_EQ(ScnTime(0.0), "00:00:00.00");
  EXPECT_EQ(ScnTime(3723.45), "01:02:03.45");
  EXPECT_NEAR(*ParseScnTime("01:02:03.45"), 3723.45, 1e-9);
  EXPECT_NEAR(*ParseScnTime("00:10"), 600.0, 1e-9);
  EXPECT_FALSE(ParseScnTime("a:b").ok());
}

TEST(BlueSkyScnTest, ExportWritesCreLinesInBlueSkyUnits) {
  Scenario s;
  s.name = "one";
  s.traffic.origin = GeoPoint{41.4, 2.15, 0.0};
  UavState u;
  u.id = "U0";
  u.alt_m = 0.0;
  u.track_deg = 90.0;
  u.intended_track_deg = 90.0;
  u.speed_mps = 10.0 * kKnotMps;
  s.traffic.uavs.push_back(u);
  const std::string scn = *ScenarioToScn(s);
  // At sea level CAS == TAS: 10 kt.
  EXPECT_NE(scn.find("00:00:00.00>CRE U0,M600,41.40000000,2.15000000,90.000000,0.0000,10.000000"),
            std::string::npos)
      << scn;
  EXPECT_NE(scn.find("00:00:00.00>ASAS ON"), std::string::npos);
  EXPECT_NE(scn.find("00:00:00.00>ZONER 0.129590"), std::string::npos) << scn;
  EXPECT_NE(scn.find("00:00:00.00>DTLOOK 8"), std::string::npos);
  ScnExportOptions quiet;
  quiet.asas = false;
  quiet.reso = "MVP";
  const std::string scn2 = *ScenarioToScn(s, quiet);
  EXPECT_EQ(scn2.find("ASAS"), std::string::npos);
  EXPECT_NE(scn2.find(">RESO MVP"), std::string::npos);
}

TEST(BlueSkyScnTest, RoundTripWithinThePrintedPrecision) {
  std::vector<Scenario> scenarios = EvalScenarios(5, 4, 3, 2);
  scenarios[0].traffic.uavs[0].vertical_speed_mps = 2.0;
  scenarios[0].traffic.uavs[1].vertical_speed_mps = -1.0;
  scenarios[1].traffic.uavs[2].intended_track_deg = 12.5;
  scenarios[2].traffic.uavs[1].route.push_back(Waypoint{300.0, -4000.0, 150.0});
  scenarios[3].traffic.uavs[0].route.clear();
  // A route whose first leg is not along the intended track (= the heading): the comment
  // keeps it, as import would otherwise take the leg's track.
  UavState& off = scenarios[3].traffic.uavs[1];
  off.route = {Waypoint{off.east_m + 800.0, off.north_m, off.alt_m}};
  off.intended_track_deg = off.track_deg;
  for (const Scenario& s : scenarios) {
    auto exported = ScenarioToScn(s);
    ASSERT_TRUE(exported.ok()) << exported.status();
    const std::string& text = *exported;
    auto back = ScenarioFromScn(text, "test.scn");
    ASSERT_TRUE(back.ok()) << back.status() << "\n" << text;
    EXPECT_EQ(back->scenario.name, s.name);
    EXPECT_EQ(back->scenario.seed, s.seed);
    EXPECT_EQ(back->scenario.traffic.origin.lat_deg, s.traffic.origin.lat_deg);
    EXPECT_EQ(back->scenario.traffic.origin.lon_deg, s.traffic.origin.lon_deg);
    // ASAS ON, ZONER, ZONEDH, DTLOOK are not part of a scenario.
    EXPECT_EQ(back->ignored.size(), 4u);
    ASSERT_EQ(back->scenario.traffic.size(), s.traffic.size());
    for (int i = 0; i < s.traffic.size(); ++i) {
      const UavState& a = s.traffic.uavs[i];
      const UavState& b = back->scenario.traffic.uavs[i];
      EXPECT_EQ(a.id, b.id);
      // 1e-8 deg of latitude is 1.1 mm; altitude printed to 1e-4 ft.
      EXPECT_NEAR(a.east_m, b.east_m, 2e-3);
      EXPECT_NEAR(a.north_m, b.north_m, 2e-3);
      EXPECT_NEAR(a.alt_m, b.alt_m, 1e-4);
      EXPECT_NEAR(AngleDiffDeg(a.track_deg, b.track_deg), 0.0, 2e-6);
      EXPECT_NEAR(AngleDiffDeg(a.intended_track_deg, b.intended_track_deg), 0.0, 2e-6);
      // 1e-6 kt is 5e-7 m/s.
      EXPECT_NEAR(a.speed_mps, b.speed_mps, 1e-6);
      EXPECT_NEAR(a.vertical_speed_mps, b.vertical_speed_mps, 1e-7);
      EXPECT_EQ(a.cooperative, b.cooperative);
      ASSERT_EQ(a.route.size(), b.route.size()) << a.id;
      for (size_t w = 0; w < a.route.size(); ++w) {
        EXPECT_NEAR(a.route[w].east_m, b.route[w].east_m, 2e-3);
        EXPECT_NEAR(a.route[w].north_m, b.route[w].north_m, 2e-3);
        EXPECT_NEAR(a.route[w].alt_m, b.route[w].alt_m, 1e-4);
      }
    }
    ASSERT_EQ(back->scenario.intended.size(), s.intended.size());
    for (size_t c = 0; c < s.intended.size(); ++c) {
      EXPECT_EQ(back->scenario.intended[c].target, s.intended[c].target);
      EXPECT_EQ(back->scenario.intended[c].cpa_m, s.intended[c].cpa_m);
    }
  }
}

TEST(BlueSkyScnTest, AddwptAndDestPositionsBecomeTheRouteNamedOnesAreIgnored) {
  const std::string text =
      "00:00:00.00>CRE D1,M600,41.40000000,2.15000000,0,328.0840,20\n"
      "00:00:00.00>DEST D1,41.42,2.15\n"
      "00:00:00.00>ADDWPT D1,41.405,2.15,FL004\n"
      "00:00:00.00>ADDWPT D1 41.41 2.16\n"
      "00:00:00.00>ADDWPT D1,SPY\n";
  auto back = ScenarioFromScn(text, "wpt.scn");
  ASSERT_TRUE(back.ok()) << back.status();
  const UavState& u = back->scenario.traffic.uavs[0];
  ASSERT_EQ(u.route.size(), 3u);
  // ADDWPT in order, then DEST; altitude from the ADDWPT, else the UAV's.
  EXPECT_NEAR(u.route[0].north_m - u.north_m, 0.005 * 111e3, 20.0);
  EXPECT_NEAR(u.route[0].alt_m, 400 * 0.3048, 1e-6);
  EXPECT_GT(u.route[1].east_m - u.east_m, 800.0);
  EXPECT_NEAR(u.route[1].alt_m, u.alt_m, 1e-6);
  EXPECT_NEAR(u.route[2].north_m - u.north_m, 0.02 * 111e3, 50.0);
  ASSERT_EQ(back->ignored.size(), 1u);
  EXPECT_NE(back->ignored[0].find("ADDWPT D1,SPY"), std::string::npos);
  EXPECT_FALSE(ScenarioFromScn("00:00:00.00>ADDWPT X,41.4,2.15\n"
                               "00:00:00.00>CRE X,M600,41.4,2.15,0,300,20\n")
                   .ok());
}

TEST(BlueSkyScnTest, ImportsBlueSkyWrittenFilesWithoutOurComments) {
  const std::string text =
      "# a BlueSky scenario\n"
      "00:00:00.00>CRE KL204,B738,52.0,4.0,90,FL100,250\n"
      "00:00:00.00>CRE DR1 M600 52.001 4.001 180 328.084 20\n"
      "00:00:00.00>CRE DR2,M600,52.002,4.002,0,328.084,M.05\n"
      "00:00:00.00>RESOOFF KL204\n"
      "00:00:00.00>ALT DR1,428.084,500\n"
      "00:00:10.00>HDG DR1,200\n";
  auto r = ScenarioFromScn(text, "bs.scn");
  ASSERT_TRUE(r.ok()) << r.status();
  const Traffic& t = r->scenario.traffic;
  ASSERT_EQ(t.size(), 3);
  EXPECT_NEAR(t.uavs[0].alt_m, 10000 * 0.3048, 1e-9);
  EXPECT_NEAR(t.uavs[0].speed_mps, CasToTas(250 * kKnotMps, 3048.0), 1e-9);
  EXPECT_FALSE(t.uavs[0].cooperative);
  EXPECT_TRUE(t.uavs[1].cooperative);
  EXPECT_NEAR(t.uavs[1].alt_m, 100.0, 1e-3);
  EXPECT_NEAR(t.uavs[1].vertical_speed_mps, 500 * kFpmMps, 1e-12);
  EXPECT_NEAR(t.uavs[2].speed_mps, MachToTas(0.05, t.uavs[2].alt_m), 1e-9);
  // Origin = the mean position.
  EXPECT_NEAR(t.origin.lat_deg, 52.001, 1e-9);
  EXPECT_NEAR(t.origin.lon_deg, 4.001, 1e-9);
  ASSERT_EQ(r->ignored.size(), 1u);
  EXPECT_NE(r->ignored[0].find("HDG DR1,200"), std::string::npos);
}

TEST(BlueSkyScnTest, ErrorsNameTheLine) {
  auto r = ScenarioFromScn("00:00:00.00>CRE A,M600,52,4,0,100\n", "x.scn");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("x.scn:1: CRE needs"), std::string::npos) << r.status();
  r = ScenarioFromScn(
      "00:00:00.00>CRE A,M600,52,4,0,100,20\n00:01:00.00>CRE B,M600,52,4,0,100,20\n", "x.scn");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("x.scn:2: CRE at 00:01:00.00"), std::string::npos)
      << r.status();
  r = ScenarioFromScn("CRE A,M600,52,4,0,100,20\n", "x.scn");
  EXPECT_FALSE(r.ok());
  r = ScenarioFromScn("00:00:00.00>CRE A,M600,95,4,0,100,20\n", "x.scn");
  EXPECT_FALSE(r.ok());
  r = ScenarioFromScn("# nothing\n", "x.scn");
  EXPECT_FALSE(r.ok());
}

// A waypoint 101 deg of latitude from the origin, which the local projection would fold
// onto lat -37.185, is refused, naming the aircraft and the line.
TEST(BlueSkyScnTest, WaypointsBeyondTheServicesReachAreRefusedNamingAircraftAndLine) {
  auto r = ScenarioFromScn(
      "00:00:00.00>CRE A1,M600,41.400,2.150,90,328,20\n00:00:00.00>ADDWPT A1,-60,2.15\n", "m.scn");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("m.scn:2: ADDWPT A1: route[0] (-60, 2.15) is "),
            std::string::npos)
      << r.status();
  EXPECT_NE(r.status().message().find("more than the limit of 100 km"), std::string::npos)
      << r.status();
  // DEST too, and the same 100 km: 0.91 deg of latitude north (101.1 km) is refused, 0.89
  // (98.9 km) is not.
  r = ScenarioFromScn(
      "# uavcr origin 41.4,2.15,0\n00:00:00.00>CRE A1,M600,41.4,2.15,0,328,20\n"
      "00:00:00.00>DEST A1,42.31,2.15\n",
      "d.scn");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("d.scn:3: DEST A1: route[0] (42.31, 2.15) is 101"),
            std::string::npos)
      << r.status();
  EXPECT_TRUE(ScenarioFromScn("00:00:00.00>CRE A1,M600,41.4,2.15,0,328,20\n"
                              "00:00:00.00>DEST A1,42.29,2.15\n")
                  .ok());
}

// An empty field keeps its place (the speed 25 of "lat,lon,,25" is not an altitude of
// 25 ft), and an altitude of 1e9 ft is refused.
TEST(BlueSkyScnTest, EmptyFieldsKeepTheirPlaceAndWaypointAltitudesAreBounded) {
  auto r = ScenarioFromScn(
      "00:00:00.00>CRE A1,M600,41.4,2.15,90,328,20\n00:00:00.00>ADDWPT A1,41.4,2.16,,25\n"
      "00:00:00.00>ADDWPT A1 , 41.4 , 2.17 , , 25\n00:00:00.00>ADDWPT A1,41.4,2.18,500,\n",
      "e.scn");
  ASSERT_TRUE(r.ok()) << r.status();
  const UavState& u = r->scenario.traffic.uavs[0];
  ASSERT_EQ(u.route.size(), 3u);
  EXPECT_NEAR(u.alt_m, 328 * kFootM, 1e-9);
  EXPECT_NEAR(u.route[0].alt_m, 328 * kFootM, 1e-9);  // the UAV's, not 25 ft
  EXPECT_NEAR(u.route[1].alt_m, 328 * kFootM, 1e-9);
  EXPECT_NEAR(u.route[2].alt_m, 500 * kFootM, 1e-9);
  // An empty field in CRE is an error naming it, not a shift of the next one into its place.
  r = ScenarioFromScn("00:00:00.00>CRE A1,M600,41.4,2.15,,328,20,\n", "e.scn");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("e.scn:1: CRE A1: hdg \"\" is not degrees"),
            std::string::npos)
      << r.status();

  r = ScenarioFromScn(
      "00:00:00.00>CRE A1,M600,41.4,2.15,90,328,20\n00:00:00.00>ADDWPT A1,41.4,2.16,1e9\n",
      "a.scn");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find(
                "a.scn:2: ADDWPT A1: altitude_m=3.048e+08 is outside [-500, 20000] m"),
            std::string::npos)
      << r.status();
  // 20 km (65616.8 ft) is the service's ceiling: FL656 passes, FL657 does not.
  EXPECT_TRUE(ScenarioFromScn("00:00:00.00>CRE A1,M600,41.4,2.15,90,328,20\n"
                              "00:00:00.00>ADDWPT A1,41.4,2.16,FL656\n")
                  .ok());
  EXPECT_FALSE(ScenarioFromScn("00:00:00.00>CRE A1,M600,41.4,2.15,90,328,20\n"
                               "00:00:00.00>ADDWPT A1,41.4,2.16,FL657\n")
                   .ok());
}

// Ids with a space or a comma, which import would split, are refused by export.
TEST(BlueSkyScnTest, ExportRefusesIdsBlueSkyCannotName) {
  Scenario s = EvalScenarios(3, 1, 5, 0)[0];
  s.name = "ids";
  ASSERT_TRUE(ScenarioToScn(s).ok());
  for (const char* id : {"U 1", "U,1", "U\t1", "U#1", "", "u0"}) {
    Scenario bad = s;
    bad.traffic.uavs[1].id = id;
    auto r = ScenarioToScn(bad);
    ASSERT_FALSE(r.ok()) << "\"" << id << "\"";
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(r.status().message().find(
                  absl::StrCat("scenario \"ids\" uav[1] \"", absl::CHexEscape(id), "\": id ")),
              std::string::npos)
        << r.status();
  }
  // "u0" differs from uav[0]'s "U0" only in case, which BlueSky does not tell apart.
  Scenario twins = s;
  twins.traffic.uavs[1].id = "u0";
  EXPECT_NE(ScenarioToScn(twins).status().message().find("differs only in case from uav[0]"),
            std::string::npos);
}

// With a route the intended track is the first leg's, whatever the CRE heading.
TEST(BlueSkyScnTest, IntendedTrackIsTheTrackOfTheFirstLeg) {
  // Heading 0 (north), the first waypoint due east.
  auto r = ScenarioFromScn(
      "00:00:00.00>CRE A1,M600,41.4,2.15,0,328,20\n00:00:00.00>ADDWPT A1,41.4,2.2\n"
      "00:00:00.00>CRE B1,M600,41.41,2.15,0,328,20\n",
      "t.scn");
  ASSERT_TRUE(r.ok()) << r.status();
  const UavState& a = r->scenario.traffic.uavs[0];
  EXPECT_NEAR(a.track_deg, 0.0, 0.05);
  EXPECT_EQ(a.intended_track_deg, RouteTrack(a));
  // East along the parallel: 90 deg but for the convergence of meridians over 4 km.
  EXPECT_NEAR(a.intended_track_deg, 90.0, 0.05);
  // Without a route the heading stands in for it.
  const UavState& b = r->scenario.traffic.uavs[1];
  EXPECT_EQ(b.intended_track_deg, b.track_deg);
  // An intended_track comment (ours) wins over the derived track.
  r = ScenarioFromScn(
      "# uavcr intended_track A1,30\n00:00:00.00>CRE A1,M600,41.4,2.15,0,328,20\n"
      "00:00:00.00>ADDWPT A1,41.4,2.2\n");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_NEAR(r->scenario.traffic.uavs[0].intended_track_deg, 30.0, 1e-9);
}

// `addwpt a2` after `CRE A2` finds the aircraft: ids match in any case, as in BlueSky.
TEST(BlueSkyScnTest, AircraftIdsMatchWhateverTheirCase) {
  auto r = ScenarioFromScn(
      "# uavcr intended_track a2,45\n"
      "00:00:00.00>CRE A2,M600,41.4,2.15,0,328,20\n00:00:00.00>addwpt a2,41.41,2.15\n"
      "00:00:00.00>dest A2,41.42,2.15\n00:00:00.00>alt a2,428,500\n"
      "00:00:00.00>resooff a2\n",
      "c.scn");
  ASSERT_TRUE(r.ok()) << r.status();
  const UavState& u = r->scenario.traffic.uavs[0];
  EXPECT_EQ(u.id, "A2");  // as written at CRE
  EXPECT_EQ(u.route.size(), 2u);
  EXPECT_GT(u.vertical_speed_mps, 0.0);
  EXPECT_FALSE(u.cooperative);
  EXPECT_NEAR(u.intended_track_deg, 45.0, 1e-3);
  // One aircraft to BlueSky, so a second CRE is refused.
  r = ScenarioFromScn(
      "00:00:00.00>CRE A2,M600,41.4,2.15,0,328,20\n00:00:00.00>CRE a2,M600,41.5,2.15,0,328,20\n",
      "c.scn");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("c.scn:2: CRE a2: id already created (A2, line 1)"),
            std::string::npos)
      << r.status();
}

}  // namespace
}  // namespace uavcr::sim
