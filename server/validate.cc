#include "server/validate.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "core/dgn_eigen.h"
#include "core/policy_registry.h"
#include "io/field_check.h"
#include "io/route_check.h"
#include "server/proto_time.h"

namespace uavcr::server {
namespace {

using io::CheckFinite;
using io::CheckRange;

// Tracks: [0, 360).
absl::Status CheckTrack(absl::string_view where, absl::string_view field, double value) {
  if (absl::Status s = CheckFinite(where, field, value); !s.ok()) return s;
  if (value >= 0.0 && value < 360.0) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat(where, field, "=", value, " is outside [0, 360) degrees"));
}

std::string Seconds(absl::Duration d) { return absl::StrCat(absl::ToDoubleSeconds(d), " s"); }

absl::Status ValidateState(const uavcr::v1::UavState& s, int index, const ValidationLimits& limits,
                           absl::Time snapshot_time) {
  const std::string where = absl::StrCat(UavLabel(index, s.id()), ": ");
  if (s.id().empty()) {
    return absl::InvalidArgumentError(absl::StrCat("uavs[", index, "]: id is empty"));
  }
  if (static_cast<int64_t>(s.id().size()) > limits.max_id_bytes) {
    return absl::InvalidArgumentError(
        absl::StrCat(where, "id is ", s.id().size(), " bytes, more than ", limits.max_id_bytes));
  }
  absl::Status st = CheckRange(where, "latitude_deg", s.latitude_deg(), -90.0, 90.0, " degrees");
  if (st.ok()) {
    st = CheckRange(where, "longitude_deg", s.longitude_deg(), -180.0, 180.0, " degrees");
  }
  if (st.ok()) {
    st = CheckRange(where, "altitude_m", s.altitude_m(), limits.min_altitude_m,
                    limits.max_altitude_m, " m");
  }
  if (st.ok()) st = CheckTrack(where, "track_deg", s.track_deg());
  if (!st.ok()) return st;
  if (st = CheckFinite(where, "ground_speed_mps", s.ground_speed_mps()); !st.ok()) return st;
  if (s.ground_speed_mps() < 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat(where, "ground_speed_mps=", s.ground_speed_mps(), " is negative"));
  }
  if (s.ground_speed_mps() > limits.max_ground_speed_mps) {
    return absl::InvalidArgumentError(absl::StrCat(where, "ground_speed_mps=", s.ground_speed_mps(),
                                                   " is above the limit of ",
                                                   limits.max_ground_speed_mps, " m/s"));
  }
  if (s.has_vertical_speed_mps()) {
    st = CheckRange(where, "vertical_speed_mps", s.vertical_speed_mps(),
                    -limits.max_vertical_speed_mps, limits.max_vertical_speed_mps, " m/s");
    if (!st.ok()) return st;
  }
  if (s.has_intended_track_deg()) {
    if (st = CheckTrack(where, "intended_track_deg", s.intended_track_deg()); !st.ok()) return st;
  }
  if (s.route_size() > io::RouteLimits{}.max_waypoints) {
    return absl::InvalidArgumentError(
        absl::StrCat(where, "route has ", s.route_size(), " waypoints, more than the limit of ",
                     io::RouteLimits{}.max_waypoints, ": send the waypoints ahead only"));
  }
  // The waypoint rules of scenario files and .scn import (io/route_check.h), with this
  // server's altitude limits.
  io::RouteLimits route_limits;
  route_limits.min_altitude_m = limits.min_altitude_m;
  route_limits.max_altitude_m = limits.max_altitude_m;
  for (int k = 0; k < s.route_size(); ++k) {
    st = io::CheckWaypoint(s.route(k), absl::StrCat("route[", k, "]."), route_limits);
    if (!st.ok()) return absl::InvalidArgumentError(absl::StrCat(where, st.message()));
  }
  if (s.has_measured_at()) {
    if (!IsValidTimestamp(s.measured_at())) {
      return absl::InvalidArgumentError(absl::StrCat(
          where, "measured_at=", FormatProtoTime(s.measured_at()), " is not a valid timestamp"));
    }
    const absl::Duration age = snapshot_time - FromProtoTime(s.measured_at());
    if (age > limits.max_state_age) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, "measured_at=", FormatProtoTime(s.measured_at()), " is ",
                       Seconds(age), " before the snapshot time, older than the limit of ",
                       Seconds(limits.max_state_age), " (--max-state-age)"));
    }
    if (-age > limits.max_clock_skew) {
      return absl::InvalidArgumentError(absl::StrCat(
          where, "measured_at=", FormatProtoTime(s.measured_at()), " is ", Seconds(-age),
          " after the snapshot time, more than the allowed clock skew of ",
          Seconds(limits.max_clock_skew), " (--max-clock-skew)"));
    }
  }
  return absl::OkStatus();
}

absl::Status CheckUniqueIds(const uavcr::v1::TrafficSnapshot& snapshot) {
  const int n = snapshot.uavs_size();
  auto duplicate = [&](int later, int earlier) {
    return absl::InvalidArgumentError(absl::StrCat(UavLabel(later, snapshot.uavs(later).id()),
                                                   ": id duplicates uavs[", earlier, "]"));
  };
  // Small snapshots (the common case) without allocating.
  if (n <= 16) {
    for (int i = 1; i < n; ++i) {
      for (int j = 0; j < i; ++j) {
        if (snapshot.uavs(i).id() == snapshot.uavs(j).id()) return duplicate(i, j);
      }
    }
    return absl::OkStatus();
  }
  std::unordered_map<std::string_view, int> seen;
  seen.reserve(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const auto [it, inserted] = seen.emplace(snapshot.uavs(i).id(), i);
    if (!inserted) return duplicate(i, it->second);
  }
  return absl::OkStatus();
}

}  // namespace

bool IsKnownPolicyName(std::string_view name) {
  return name.empty() || name == kDgnPolicyName || PolicyRegistry::Baselines().Contains(name);
}

std::string UavLabel(int index, absl::string_view id) {
  constexpr size_t kShown = 64;
  const bool cut = id.size() > kShown;
  return absl::StrCat("uavs[", index, "] \"", absl::CHexEscape(id.substr(0, kShown)),
                      cut ? "...\"" : "\"");
}

absl::Status ValidateOptions(const uavcr::v1::RequestOptions& options,
                             const ValidationLimits& limits) {
  if (!IsKnownPolicyName(options.policy())) {
    std::string known = absl::StrCat("\"\" (the active model), \"", kDgnPolicyName, "\"");
    for (const std::string& name : PolicyRegistry::Baselines().Names()) {
      absl::StrAppend(&known, ", \"", name, "\"");
    }
    return absl::InvalidArgumentError(absl::StrCat("options.policy=\"",
                                                   absl::CHexEscape(options.policy().substr(0, 64)),
                                                   "\" is not one of ", known));
  }
  if (!uavcr::v1::ShieldMode_IsValid(options.shield())) {
    return absl::InvalidArgumentError(
        absl::StrCat("options.shield=", static_cast<int>(options.shield()),
                     " is not SHIELD_MODE_UNSPECIFIED (0), SHIELD_MODE_ON (1) or "
                     "SHIELD_MODE_OFF (2)"));
  }
  if (!uavcr::v1::ResumeMode_IsValid(options.resume())) {
    return absl::InvalidArgumentError(
        absl::StrCat("options.resume=", static_cast<int>(options.resume()),
                     " is not RESUME_MODE_UNSPECIFIED (0), RESUME_MODE_ON (1) or "
                     "RESUME_MODE_OFF (2)"));
  }
  if (options.has_separation()) {
    const auto& sep = options.separation();
    const std::string where = "options.separation.";
    absl::Status st;
    if (sep.has_radius_m()) {
      st = CheckRange(where, "radius_m", sep.radius_m(), limits.min_radius_m, limits.max_radius_m,
                      " m");
      if (!st.ok()) return st;
    }
    if (sep.has_half_height_m()) {
      st = CheckRange(where, "half_height_m", sep.half_height_m(), limits.min_half_height_m,
                      limits.max_half_height_m, " m");
      if (!st.ok()) return st;
    }
    if (sep.has_lookahead_s()) {
      st = CheckRange(where, "lookahead_s", sep.lookahead_s(), limits.min_lookahead_s,
                      limits.max_lookahead_s, " s");
      if (!st.ok()) return st;
    }
  }
  if (options.has_frame_origin()) {
    const auto& o = options.frame_origin();
    const std::string where = "options.frame_origin.";
    absl::Status st = CheckRange(where, "latitude_deg", o.latitude_deg(), -90.0, 90.0, " degrees");
    if (st.ok()) {
      st = CheckRange(where, "longitude_deg", o.longitude_deg(), -180.0, 180.0, " degrees");
    }
    if (st.ok()) st = CheckFinite(where, "altitude_m", o.altitude_m());
    if (!st.ok()) return st;
  }
  return absl::OkStatus();
}

absl::Status ValidateSnapshot(const uavcr::v1::TrafficSnapshot& snapshot,
                              const ValidationLimits& limits, absl::Time now) {
  absl::Time snapshot_time = now;
  if (snapshot.has_time()) {
    if (!IsValidTimestamp(snapshot.time())) {
      return absl::InvalidArgumentError(absl::StrCat(
          "snapshot.time=", FormatProtoTime(snapshot.time()), " is not a valid timestamp"));
    }
    snapshot_time = FromProtoTime(snapshot.time());
    const absl::Duration off = absl::AbsDuration(snapshot_time - now);
    if (limits.max_snapshot_skew > absl::ZeroDuration() && off > limits.max_snapshot_skew) {
      return absl::InvalidArgumentError(absl::StrCat(
          "snapshot.time=", FormatProtoTime(snapshot.time()), " is ", Seconds(off),
          snapshot_time < now ? " before" : " after", " the server clock, more than ",
          Seconds(limits.max_snapshot_skew),
          " (--max-snapshot-skew); send a time near now, or leave it unset for the receive time"));
    }
  }
  if (snapshot.uavs_size() > limits.max_uavs) {
    return absl::ResourceExhaustedError(absl::StrCat("snapshot has ", snapshot.uavs_size(),
                                                     " UAVs, more than the limit of ",
                                                     limits.max_uavs, " (--max-uavs)"));
  }
  for (int i = 0; i < snapshot.uavs_size(); ++i) {
    if (absl::Status st = ValidateState(snapshot.uavs(i), i, limits, snapshot_time); !st.ok()) {
      return st;
    }
  }
  return CheckUniqueIds(snapshot);
}

absl::Status ValidateExtent(const uavcr::v1::TrafficSnapshot& snapshot, const GeoPoint& origin,
                            const ValidationLimits& limits) {
  const double max_from_origin_m = 0.5 * limits.max_extent_m;
  const Eigen::Vector3d o = GeoToEcef(GeoPoint{origin.lat_deg, origin.lon_deg, 0.0});
  for (int i = 0; i < snapshot.uavs_size(); ++i) {
    const auto& s = snapshot.uavs(i);
    const Eigen::Vector3d p = GeoToEcef(GeoPoint{s.latitude_deg(), s.longitude_deg(), 0.0});
    const double d = (p - o).norm();
    // The chord is shorter than the geodesic by under 0.1 m at 100 km: a fine bound here.
    if (!(d <= max_from_origin_m)) {
      return absl::InvalidArgumentError(absl::StrCat(
          UavLabel(i, s.id()), ": is ", std::round(d / 100.0) / 10.0,
          " km from the frame origin (lat ", origin.lat_deg, ", lon ", origin.lon_deg,
          "); a snapshot may span at most ", limits.max_extent_m / 1000.0,
          " km across (--max-extent-m), within which the local projection's error stays far "
          "below a metre: split the snapshot by region"));
    }
    for (int k = 0; k < s.route_size(); ++k) {
      const auto& w = s.route(k);
      const double dw = (GeoToEcef(GeoPoint{w.latitude_deg(), w.longitude_deg(), 0.0}) - o).norm();
      if (!(dw <= max_from_origin_m)) {
        return absl::InvalidArgumentError(absl::StrCat(
            UavLabel(i, s.id()), ": route[", k, "] is ", std::round(dw / 100.0) / 10.0,
            " km from the frame origin (lat ", origin.lat_deg, ", lon ", origin.lon_deg,
            "), beyond half the --max-extent-m of ", limits.max_extent_m / 1000.0,
            " km: send only the waypoints ahead within it"));
      }
    }
  }
  return absl::OkStatus();
}

absl::Status ValidatePairBudget(const Traffic& traffic, const SeparationParams& separation,
                                const ValidationLimits& limits) {
  const int64_t n = traffic.size();
  if (n * (n - 1) / 2 <= limits.max_candidate_pairs) return absl::OkStatus();
  double max_speed = 0.0;
  for (const UavState& u : traffic.uavs) max_speed = std::max(max_speed, u.speed_mps);
  // Two UAVs further apart than this cannot come within the radius inside the look-ahead.
  const double reach_m = separation.radius_m + 2.0 * max_speed * separation.lookahead_s;
  const double cell_m = std::max(reach_m, 1.0);
  std::unordered_map<int64_t, int64_t> cells;
  cells.reserve(static_cast<size_t>(n));
  auto key = [](int64_t cx, int64_t cy) { return (cx << 32) ^ (cy & 0xffffffff); };
  for (const UavState& u : traffic.uavs) {
    ++cells[key(static_cast<int64_t>(std::floor(u.east_m / cell_m)),
                static_cast<int64_t>(std::floor(u.north_m / cell_m)))];
  }
  // Pairs in the same cell plus pairs with the 4 "forward" neighbours (each adjacent pair of
  // cells counted once): an upper bound of the pairs within reach.
  int64_t pairs = 0;
  for (const UavState& u : traffic.uavs) {
    const auto cx = static_cast<int64_t>(std::floor(u.east_m / cell_m));
    const auto cy = static_cast<int64_t>(std::floor(u.north_m / cell_m));
    static constexpr int kForward[4][2] = {{1, -1}, {1, 0}, {1, 1}, {0, 1}};
    for (const auto& d : kForward) {
      const auto it = cells.find(key(cx + d[0], cy + d[1]));
      if (it != cells.end()) pairs += it->second;
    }
  }
  for (const auto& [k, c] : cells) pairs += c * (c - 1) / 2;
  if (pairs <= limits.max_candidate_pairs) return absl::OkStatus();
  return absl::ResourceExhaustedError(absl::StrCat(
      "snapshot too dense: about ", pairs, " pairs of its ", n,
      " UAVs lie within conflict reach of each other (radius + look-ahead x 2 x fastest speed = ",
      std::round(reach_m), " m), more than the limit of ", limits.max_candidate_pairs,
      " (--max-candidate-pairs); send smaller regions or a shorter look-ahead"));
}

}  // namespace uavcr::server
