// Request validation as pure functions (the RPC-level table is in advisory_service_test.cc).
#include "server/validate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "core/geodesy.h"
#include "server/proto_time.h"

namespace uavcr::server {
namespace {

uavcr::v1::TrafficSnapshot TwoUavs() {
  uavcr::v1::TrafficSnapshot s;
  for (const char* id : {"A", "B"}) {
    auto* u = s.add_uavs();
    u->set_id(id);
    u->set_latitude_deg(41.4);
    u->set_longitude_deg(2.15);
    u->set_altitude_m(100);
    u->set_track_deg(90);
    u->set_ground_speed_mps(10);
  }
  s.mutable_uavs(1)->set_longitude_deg(2.16);
  return s;
}

const absl::Time kNow = absl::FromUnixSeconds(1700000000);

TEST(ValidateSnapshot, AcceptsAPlainSnapshotAndAnEmptyOne) {
  const ValidationLimits limits;
  EXPECT_TRUE(ValidateSnapshot(TwoUavs(), limits, kNow).ok());
  EXPECT_TRUE(ValidateSnapshot(uavcr::v1::TrafficSnapshot(), limits, kNow).ok());
}

TEST(ValidateSnapshot, NamesTheUavAndTheField) {
  auto s = TwoUavs();
  s.mutable_uavs(1)->set_id("DR-17");
  s.mutable_uavs(1)->set_ground_speed_mps(-2);
  const absl::Status st = ValidateSnapshot(s, ValidationLimits(), kNow);
  EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(st.message(), "uavs[1] \"DR-17\": ground_speed_mps=-2 is negative");
}

TEST(ValidateSnapshot, RouteWaypointsAreCheckedNamingUavWaypointAndField) {
  auto s = TwoUavs();
  s.mutable_uavs(1)->set_id("DR-17");
  for (double lat : {41.41, 41.42, 41.43}) {
    auto* w = s.mutable_uavs(1)->add_route();
    w->set_latitude_deg(lat);
    w->set_longitude_deg(2.16);
    w->set_altitude_m(100);
  }
  EXPECT_TRUE(ValidateSnapshot(s, ValidationLimits(), kNow).ok());
  s.mutable_uavs(1)->mutable_route(2)->set_latitude_deg(95);
  absl::Status st = ValidateSnapshot(s, ValidationLimits(), kNow);
  EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(st.message(),
            "uavs[1] \"DR-17\": route[2].latitude_deg=95 is outside [-90, 90] degrees");
  s.mutable_uavs(1)->mutable_route(2)->set_latitude_deg(41.43);
  s.mutable_uavs(1)->mutable_route(1)->set_longitude_deg(std::nan(""));
  st = ValidateSnapshot(s, ValidationLimits(), kNow);
  EXPECT_EQ(st.message(), "uavs[1] \"DR-17\": route[1].longitude_deg=nan is not finite");
  s.mutable_uavs(1)->mutable_route(1)->set_longitude_deg(2.16);
  s.mutable_uavs(1)->mutable_route(0)->set_altitude_m(1e6);
  st = ValidateSnapshot(s, ValidationLimits(), kNow);
  EXPECT_NE(st.message().find("uavs[1] \"DR-17\": route[0].altitude_m=1e+06 is outside"),
            std::string::npos)
      << st.message();
  // Far waypoints are refused by the extent check, naming the waypoint.
  s.mutable_uavs(1)->mutable_route(0)->set_altitude_m(100);
  s.mutable_uavs(1)->mutable_route(1)->set_latitude_deg(43.0);
  const absl::Status far = ValidateExtent(s, GeoPoint{41.4, 2.15, 0.0}, ValidationLimits());
  EXPECT_EQ(far.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(far.message().find("uavs[1] \"DR-17\": route[1] is 177.7 km"), std::string::npos)
      << far.message();
}

TEST(ValidateSnapshot, BoundariesAreInclusiveWhereTheProtoSaysSo) {
  auto s = TwoUavs();
  s.mutable_uavs(0)->set_latitude_deg(90);
  s.mutable_uavs(0)->set_longitude_deg(-180);
  s.mutable_uavs(0)->set_track_deg(0);
  s.mutable_uavs(0)->set_ground_speed_mps(150);
  s.mutable_uavs(1)->set_track_deg(359.999);
  s.mutable_uavs(1)->set_vertical_speed_mps(-50);
  EXPECT_TRUE(ValidateSnapshot(s, ValidationLimits(), kNow).ok());
  s.mutable_uavs(1)->set_track_deg(360);
  EXPECT_FALSE(ValidateSnapshot(s, ValidationLimits(), kNow).ok());
}

TEST(ValidateSnapshot, TooManyUavsIsResourceExhausted) {
  ValidationLimits limits;
  limits.max_uavs = 1;
  const absl::Status st = ValidateSnapshot(TwoUavs(), limits, kNow);
  EXPECT_EQ(st.code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(st.message().find("--max-uavs"), absl::string_view::npos) << st;
}

TEST(ValidateSnapshot, DuplicateIdsAreFoundInLargeSnapshotsToo) {
  uavcr::v1::TrafficSnapshot s;
  for (int i = 0; i < 100; ++i) {
    *s.add_uavs() = TwoUavs().uavs(0);
    s.mutable_uavs(i)->set_id(absl::StrCat("U", i));
  }
  EXPECT_TRUE(ValidateSnapshot(s, ValidationLimits(), kNow).ok());
  s.mutable_uavs(73)->set_id("U12");
  EXPECT_EQ(ValidateSnapshot(s, ValidationLimits(), kNow).message(),
            "uavs[73] \"U12\": id duplicates uavs[12]");
}

TEST(ValidateSnapshot, StateAgeIsMeasuredFromTheSnapshotTime) {
  auto s = TwoUavs();
  ToProtoTime(kNow - absl::Seconds(100), s.mutable_time());  // an old, replayed snapshot
  ToProtoTime(kNow - absl::Seconds(109), s.mutable_uavs(0)->mutable_measured_at());
  EXPECT_TRUE(ValidateSnapshot(s, ValidationLimits(), kNow).ok());
  ToProtoTime(kNow - absl::Seconds(111), s.mutable_uavs(0)->mutable_measured_at());
  const absl::Status st = ValidateSnapshot(s, ValidationLimits(), kNow);
  EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("uavs[0] \"A\": measured_at="), absl::string_view::npos) << st;
  EXPECT_NE(st.message().find("11 s before the snapshot time"), absl::string_view::npos) << st;
}

TEST(ValidateSnapshot, SnapshotSkewZeroDisablesTheClockCheck) {
  auto s = TwoUavs();
  ToProtoTime(absl::FromUnixSeconds(0), s.mutable_time());
  EXPECT_FALSE(ValidateSnapshot(s, ValidationLimits(), kNow).ok());
  ValidationLimits limits;
  limits.max_snapshot_skew = absl::ZeroDuration();
  EXPECT_TRUE(ValidateSnapshot(s, limits, kNow).ok());
}

TEST(ValidateOptions, OverridesAreBoundedAndUnknownPoliciesRefused) {
  const ValidationLimits limits;
  uavcr::v1::RequestOptions o;
  EXPECT_TRUE(ValidateOptions(o, limits).ok());
  o.mutable_separation()->set_radius_m(10);
  o.mutable_separation()->set_lookahead_s(0);
  EXPECT_TRUE(ValidateOptions(o, limits).ok());
  o.mutable_separation()->set_radius_m(std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(ValidateOptions(o, limits).message(), "options.separation.radius_m=nan is not finite");
  o.clear_separation();
  o.set_policy("greedy");
  EXPECT_EQ(ValidateOptions(o, limits).code(), absl::StatusCode::kInvalidArgument);
  for (const char* p : {"", "dgn", "mvp", "mvp_continuous", "none"}) {
    o.set_policy(p);
    EXPECT_TRUE(ValidateOptions(o, limits).ok()) << p;
  }
}

TEST(ValidateExtent, RefusesUavsFarFromTheOriginAndSaysWhy) {
  auto s = TwoUavs();
  const ValidationLimits limits;
  EXPECT_TRUE(ValidateExtent(s, GeoPoint{41.4, 2.155, 0}, limits).ok());
  s.mutable_uavs(1)->set_latitude_deg(42.5);  // ~122 km north
  const absl::Status st = ValidateExtent(s, GeoPoint{41.4, 2.15, 0}, limits);
  EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("uavs[1] \"B\": is 12"), absl::string_view::npos) << st;
  EXPECT_NE(st.message().find("far below a metre"), absl::string_view::npos) << st;
}

TEST(ValidatePairBudget, CountsPairsWithinReachNotAllPairs) {
  ValidationLimits limits;
  limits.max_candidate_pairs = 10;
  SeparationParams sep;  // 240 m, 8 s
  Traffic spread;
  // 20 UAVs 10 km apart in a row: 190 pairs in all, none within reach.
  for (int i = 0; i < 20; ++i) {
    UavState u;
    u.id = std::to_string(i);
    u.east_m = 10000.0 * i;
    u.speed_mps = 15;
    spread.uavs.push_back(u);
  }
  EXPECT_TRUE(ValidatePairBudget(spread, sep, limits).ok());
  Traffic stacked = spread;
  for (UavState& u : stacked.uavs) u.east_m = 0;  // all on one spot: 190 pairs
  const absl::Status st = ValidatePairBudget(stacked, sep, limits);
  EXPECT_EQ(st.code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(st.message().find("190 pairs"), absl::string_view::npos) << st;
}

TEST(UavLabel, EscapesAndShortensIds) {
  EXPECT_EQ(UavLabel(3, "DR-17"), "uavs[3] \"DR-17\"");
  EXPECT_EQ(UavLabel(0, "a\"b\n"), "uavs[0] \"a\\\"b\\n\"");
  EXPECT_EQ(UavLabel(1, std::string(100, 'x')), "uavs[1] \"" + std::string(64, 'x') + "...\"");
}

}  // namespace
}  // namespace uavcr::server
