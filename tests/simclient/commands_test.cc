// The flag tables of uavcr-sim's commands, without a service: --deadline means the same in
// load and fly once it has a unit while a plain number keeps each one's old unit, the other
// durations take units, each flag has its UAVCR_SIM_<COMMAND>_* variable, and usage errors
// exit 2 naming the flag.
#include "simclient/commands.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/city.h"
#include "core/scenario.h"
#include "io/message_json.h"
#include "io/scenario_file.h"
#include "tests/support/temp_dir.h"

namespace uavcr::sim {
namespace {

template <typename Options>
absl::StatusOr<Options> Parse(const cli::FlagTable<Options>& table, std::vector<std::string> args,
                              std::map<std::string, std::string> env = {}) {
  args.insert(args.begin(), "command");
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  auto parsed = table.Parse(static_cast<int>(argv.size()), argv.data(), 1,
                            [env](const char* name) -> const char* {
                              auto it = env.find(name);
                              return it == env.end() ? nullptr : it->second.c_str();
                            });
  if (!parsed.ok()) return parsed.status();
  return parsed->options;
}

TEST(SimCommandFlags, DeadlinesWithUnitsMeanTheSameAndPlainNumbersWhatTheyAlwaysDid) {
  for (const char* d : {"5s", "500ms", "1m30s"}) {
    const auto load = Parse(LoadFlags(), {"--deadline", d});
    const auto fly = Parse(FlyFlags(), {"--deadline", d});
    ASSERT_TRUE(load.ok() && fly.ok()) << d;
    EXPECT_EQ(load->deadline, fly->deadline) << d;
  }
  // Plain numbers: milliseconds for load, seconds for fly, as the README always said.
  EXPECT_EQ(Parse(LoadFlags(), {"--deadline", "5000"})->deadline, absl::Seconds(5));
  EXPECT_EQ(Parse(FlyFlags(), {"--deadline", "10"})->deadline, absl::Seconds(10));
  EXPECT_EQ(Parse(LoadFlags(), {"--deadline=0"})->deadline, absl::ZeroDuration());
  // The defaults did not move: 5000 ms and 10 s.
  EXPECT_EQ(LoadFlags().defaults().deadline, absl::Seconds(5));
  EXPECT_EQ(FlyFlags().defaults().deadline, absl::Seconds(10));
}

TEST(SimCommandFlags, OtherDurationsTakeUnitsOrSeconds) {
  const auto load = Parse(LoadFlags(), {"--duration", "0.5", "--warmup=100ms", "--swap-every",
                                        "2", "--admin", "a:1", "--connect-timeout", "1m"});
  ASSERT_TRUE(load.ok()) << load.status();
  EXPECT_EQ(load->duration, absl::Milliseconds(500));
  EXPECT_EQ(load->warmup, absl::Milliseconds(100));
  EXPECT_EQ(load->swap_every, absl::Seconds(2));
  EXPECT_EQ(load->connect_timeout, absl::Minutes(1));
  const auto fly = Parse(FlyFlags(), {"--city", "--duration", "2m"});
  ASSERT_TRUE(fly.ok()) << fly.status();
  EXPECT_TRUE(fly->city);
  EXPECT_EQ(fly->city_duration, absl::Seconds(120));
}

TEST(SimCommandFlags, EachFlagHasItsVariableUnderTheFlag) {
  const auto load = Parse(LoadFlags(), {"--uavs", "8"},
                          {{"UAVCR_SIM_LOAD_UAVS", "6"}, {"UAVCR_SIM_LOAD_METHOD", "detect"},
                           {"UAVCR_SIM_LOAD_QUIET", "true"}, {"UAVCR_SIM_LOAD_TLS_CA", "ca.pem"}});
  ASSERT_TRUE(load.ok()) << load.status();
  EXPECT_EQ(load->pool.uavs, 8);
  EXPECT_EQ(load->method, LoadMethod::kDetect);
  EXPECT_TRUE(load->quiet);
  EXPECT_EQ(load->tls.tls_ca_file, "ca.pem");
  const auto fly = Parse(FlyFlags(), {}, {{"UAVCR_SIM_FLY_TARGET", "h:1"}});
  ASSERT_TRUE(fly.ok()) << fly.status();
  EXPECT_EQ(fly->target, "h:1");
}

TEST(SimCommandFlags, CrossFlagChecksAndIgnoredFlags) {
  EXPECT_EQ(Parse(LoadFlags(), {"--swap-every=2s"}).status().message(),
            "--swap-every needs --admin HOST:PORT");
  EXPECT_EQ(Parse(LoadFlags(), {"--method=ping"}).status().message(),
            "--method: \"ping\" is not one of advisories, stream, detect, health");
  // Flags the set does not use are refused, saying why (as uavcr-train eval does).
  EXPECT_EQ(Parse(FlyFlags(), {"--scenarios", "set.json", "--seed", "3"}).status().message(),
            "--seed does not apply with --scenarios: each scenario of the file has its own");
  EXPECT_EQ(Parse(FlyFlags(), {"--city", "--episode-length", "2m"}).status().message(),
            "--episode-length does not apply with --city: a city run lasts --duration");
  EXPECT_EQ(Parse(FlyFlags(), {"--city-routes"}).status().message(), "--city-routes needs --city");
  EXPECT_EQ(Parse(FlyFlags(), {"--uavs", "300"}).status().message(), "--uavs needs --city");
  EXPECT_TRUE(Parse(FlyFlags(), {"--city", "--city-routes", "--uavs", "300"}).ok());
  EXPECT_TRUE(Parse(FlyFlags(), {"--scenarios", "set.json", "--episodes", "5"}).ok());
}

TEST(SimCommandFlags, UsageErrorsExitTwoNamingTheFlag) {
  const char* argv[] = {"fly", "--episodes", "0"};
  std::ostringstream out, err;
  EXPECT_EQ(FlyCommand(3, argv, out, err), 2);
  EXPECT_NE(err.str().find("uavcr-sim fly: --episodes: \"0\" is below 1"), std::string::npos)
      << err.str();
  const char* typo[] = {"uavcr-sim", "load", "--concurency", "4"};
  std::ostringstream out2, err2;
  EXPECT_EQ(SimMain(4, typo, out2, err2), 2);
  EXPECT_NE(err2.str().find("unknown flag --concurency; did you mean --concurrency?"),
            std::string::npos)
      << err2.str();
  // The evaluation set's rule (io/eval_set.h) is a usage error too, found before connecting.
  const char* few[] = {"fly", "--agents", "1", "--target", "127.0.0.1:1"};
  std::ostringstream out4, err4;
  EXPECT_EQ(FlyCommand(5, few, out4, err4), 2);
  EXPECT_NE(err4.str().find("uavcr-sim fly: --agents=1 is below 2"), std::string::npos)
      << err4.str();
  const char* scn[] = {"scn", "import"};
  std::ostringstream out3, err3;
  EXPECT_EQ(ScnCommand(2, scn, out3, err3), 2);
  EXPECT_NE(err3.str().find("name one or more .scn files"), std::string::npos) << err3.str();
}

// `scn export` refuses a UAV id with a space, which its own import would split into two
// arguments, and a route with a waypoint at latitude 91.
TEST(ScnExportCommand, RefusesIdsBlueSkyCannotNameAndBadRoutesNamingScenarioAndUav) {
  test_support::ScopedTempDir dir("uavcr-scn-export");
  std::vector<Scenario> set = EvalScenarios(3, 2, 7, 0);
  set[1].name = "spaced";
  set[1].traffic.uavs[2].id = "U 2";
  const std::string ids = (dir.path() / "ids.json").string();
  ASSERT_TRUE(io::WriteScenarioFile(ids, set).ok());
  const std::string out_dir = (dir.path() / "scn").string();
  const char* argv[] = {"scn", "export", "--scenarios", ids.c_str(), "--out", out_dir.c_str()};
  std::ostringstream out, err;
  EXPECT_EQ(ScnCommand(6, argv, out, err), 1);
  EXPECT_NE(err.str().find(ids + ": scenario \"spaced\" uav[2] \"U 2\": id contains whitespace"),
            std::string::npos)
      << err.str();

  set[1].traffic.uavs[2].id = "U2";
  v1::ScenarioSet protos;
  for (const Scenario& s : set) *protos.add_scenarios() = io::ScenarioToProto(s);
  v1::GeoPoint* w = protos.mutable_scenarios(1)->mutable_uavs(2)->add_route();
  w->set_latitude_deg(91.0);
  w->set_longitude_deg(2.2);
  const std::string lat91 = (dir.path() / "lat91.json").string();
  {
    std::ofstream f(lat91);
    f << io::MessageToJson(protos);
  }
  std::ostringstream out2, err2;
  const char* argv2[] = {"scn", "export", "--scenarios", lat91.c_str(), "--out", out_dir.c_str()};
  EXPECT_EQ(ScnCommand(6, argv2, out2, err2), 1);
  EXPECT_NE(err2.str().find("uav[2] \"U2\": route[1].latitude_deg=91 is outside [-90, 90]"),
            std::string::npos)
      << err2.str();
}

}  // namespace
}  // namespace uavcr::sim

namespace uavcr::sim {
namespace {

// `scenarios --city --city-routes` writes fly's city runs as a scenario file: run i is
// GenerateCityTraffic of fly's mix with ScenarioSeed(kEval, seed, i), every UAV on a route of
// 2 to 5 legs; the city flags need --city, and --agents does not apply with it.
TEST(ScenariosCommand, CityRunsWithRoutesGoToAFile) {
  test_support::ScopedTempDir dir;
  const std::string file = (dir.path() / "city.json").string();
  const std::vector<std::string> args = {"scenarios", "--city", "--city-routes", "--uavs", "200",
                                         "--count",   "2",      "--seed",        "3",      "--out",
                                         file};
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  std::ostringstream out, err;
  ASSERT_EQ(ScenariosCommand(static_cast<int>(argv.size()), argv.data(), out, err), 0) << err.str();
  EXPECT_NE(out.str().find("2.50 per km2"), std::string::npos) << out.str();
  absl::StatusOr<std::vector<Scenario>> read = io::ReadScenarioFile(file);
  ASSERT_TRUE(read.ok()) << read.status();
  ASSERT_EQ(read->size(), 2u);
  CityParams city;
  city.uavs = 200;
  city.start_apart = true;
  city.min_legs = 2;
  city.max_legs = 5;
  city.side_m = 20000.0 * std::sqrt(200 / 1000.0);
  for (int i = 0; i < 2; ++i) {
    const Traffic want = GenerateCityTraffic(city, ScenarioSeed(SeedDomain::kEval, 3, i));
    const Traffic& got = (*read)[static_cast<size_t>(i)].traffic;
    ASSERT_EQ(got.uavs.size(), want.uavs.size());
    for (size_t k = 0; k < want.uavs.size(); ++k) {
      EXPECT_EQ(got.uavs[k].id, want.uavs[k].id);
      EXPECT_NEAR(got.uavs[k].east_m, want.uavs[k].east_m, 1e-6);
      EXPECT_NEAR(got.uavs[k].north_m, want.uavs[k].north_m, 1e-6);
      EXPECT_EQ(got.uavs[k].route.size(), want.uavs[k].route.size());
      EXPECT_GE(got.uavs[k].route.size(), 2u);
    }
  }
  for (const std::vector<std::string>& bad :
       {std::vector<std::string>{"scenarios", "--uavs", "200", "--out", file},
        std::vector<std::string>{"scenarios", "--city", "--agents", "5", "--out", file}}) {
    std::vector<const char*> v;
    for (const std::string& a : bad) v.push_back(a.c_str());
    std::ostringstream o2, e2;
    EXPECT_EQ(ScenariosCommand(static_cast<int>(v.size()), v.data(), o2, e2), 2) << bad[1];
  }
}

}  // namespace
}  // namespace uavcr::sim
