// Scenario files: the JSON form (protobuf JSON mapping, proto field names) of a
// uavcr.v1.ScenarioSet or of a single uavcr.v1.Scenario. `uavcr-sim scenarios` writes them,
// `uavcr-sim fly --scenarios` and `uavcr-train eval --scenarios` read them.
//
// A core Scenario lives in the local frame around its origin; the file holds WGS84 positions
// and true tracks (io/uav_mapping.h does the conversion). proto -> JSON -> proto
// is exact (doubles are printed in their shortest exact form); core -> file -> core is
// exact up to the projection's round trip (about 1e-9 m).
//
// Pure functions (the file ones do I/O); thread-safe.
#ifndef UAVCR_IO_SCENARIO_FILE_H_
#define UAVCR_IO_SCENARIO_FILE_H_

#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/scenario.h"
#include "uavcr/v1/scenario.pb.h"

namespace uavcr::io {

v1::Scenario ScenarioToProto(const Scenario& scenario);
// Checks what a simulator needs: at least one UAV, ids non-empty and unique, finite
// numbers, latitudes in [-90, 90], speeds >= 0, routes within the service's bounds
// (io/route_check.h: at most 1,000 waypoints, each a WGS84 point with altitude in
// [-500, 20000] m within 100 km of the origin), intended conflicts naming existing UAVs.
// Errors name the scenario and UAV (and the waypoint), e.g.
// `scenario "eval-3" uav[2] "UAV2": route[1].latitude_deg=91 is outside [-90, 90] degrees`.
absl::StatusOr<Scenario> ScenarioFromProto(const v1::Scenario& scenario);

// JSON of a ScenarioSet holding `scenarios`.
std::string ScenariosToJson(const std::vector<Scenario>& scenarios);
// Accepts a ScenarioSet or a single Scenario (unknown fields are an error).
absl::StatusOr<std::vector<Scenario>> ScenariosFromJson(std::string_view json);

absl::Status WriteScenarioFile(const std::string& path, const std::vector<Scenario>& scenarios);
absl::StatusOr<std::vector<Scenario>> ReadScenarioFile(const std::string& path);

}  // namespace uavcr::io

#endif  // UAVCR_IO_SCENARIO_FILE_H_
