#include "simclient/request_pool.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/city.h"
#include "io/uav_mapping.h"
#include "core/scenario.h"
#include "simclient/traffic_mapping.h"
#include "uavcr/v1/advisory_service.pb.h"

namespace uavcr::sim {
namespace {

grpc::ByteBuffer ToBuffer(const std::string& bytes) {
  grpc::Slice slice(bytes);
  return grpc::ByteBuffer(&slice, 1);
}

}  // namespace

std::string_view MethodName(LoadMethod method) {
  switch (method) {
    case LoadMethod::kAdvisories:
      return "advisories";
    case LoadMethod::kStream:
      return "stream";
    case LoadMethod::kDetect:
      return "detect";
    case LoadMethod::kHealth:
      return "health";
  }
  return "?";
}

std::optional<LoadMethod> ParseMethod(std::string_view name) {
  for (LoadMethod m :
       {LoadMethod::kAdvisories, LoadMethod::kStream, LoadMethod::kDetect, LoadMethod::kHealth}) {
    if (MethodName(m) == name) return m;
  }
  return std::nullopt;
}

const char* MethodPath(LoadMethod method) {
  switch (method) {
    case LoadMethod::kAdvisories:
      return "/uavcr.v1.ResolutionAdvisory/GetAdvisories";
    case LoadMethod::kStream:
      return "/uavcr.v1.ResolutionAdvisory/StreamAdvisories";
    case LoadMethod::kDetect:
      return "/uavcr.v1.ResolutionAdvisory/DetectConflicts";
    case LoadMethod::kHealth:
      return "/grpc.health.v1.Health/Check";
  }
  return "";
}

absl::StatusOr<RequestPool> BuildRequestPool(LoadMethod method, const PoolOptions& options) {
  RequestPool pool;
  pool.method = method;
  if (method == LoadMethod::kHealth) {
    // grpc.health.v1.HealthCheckRequest{service: ""} serializes to zero bytes.
    pool.requests.push_back(ToBuffer(std::string()));
    pool.invalid.push_back(false);
    pool.source = "none";
    return pool;
  }
  if (options.uavs < 2) {
    return absl::InvalidArgumentError(absl::StrCat("--uavs=", options.uavs, " must be >= 2"));
  }
  const bool city = options.city || options.uavs > kMaxGeneratedUavs;
  const int size = options.size > 0 ? options.size : (city ? 8 : 256);
  pool.source = city ? "city" : "scenario";
  pool.uavs_per_request = options.uavs;

  for (int i = 0; i < size; ++i) {
    Traffic traffic;
    if (city) {
      CityParams params;
      const double default_side = params.side_m * std::sqrt(options.uavs / double(params.uavs));
      params.uavs = options.uavs;
      params.side_m = options.city_side_m > 0.0 ? options.city_side_m : default_side;
      traffic = GenerateCityTraffic(params, options.seed + static_cast<uint64_t>(i));
    } else {
      ScenarioParams params;
      params.target = options.uavs;
      traffic = GenerateScenario(params, ScenarioSeed(SeedDomain::kEval, options.seed, i)).traffic;
    }
    v1::RequestOptions request_options;
    request_options.set_policy(options.policy);
    request_options.set_omit_graph(options.omit_graph);
    request_options.set_shield(options.shield);
    *request_options.mutable_frame_origin() = io::GeoToProto(traffic.origin);
    v1::TrafficSnapshot snapshot;
    io::TrafficToSnapshot(traffic, &snapshot);
    const bool invalid =
        options.invalid_every > 0 && i % options.invalid_every == options.invalid_every - 1;
    if (invalid) {
      snapshot.mutable_uavs(0)->set_ground_speed_mps(-1.0);
      ++pool.invalid_requests;
    }
    pool.invalid.push_back(invalid);
    std::string bytes;
    if (method == LoadMethod::kDetect) {
      v1::DetectConflictsRequest request;
      *request.mutable_snapshot() = std::move(snapshot);
      *request.mutable_options() = std::move(request_options);
      request.SerializeToString(&bytes);
    } else {
      v1::GetAdvisoriesRequest request;
      *request.mutable_snapshot() = std::move(snapshot);
      *request.mutable_options() = std::move(request_options);
      request.set_request_id(absl::StrCat("sim-", i));
      request.SerializeToString(&bytes);
    }
    pool.total_bytes += bytes.size();
    pool.requests.push_back(ToBuffer(bytes));
  }
  return pool;
}

}  // namespace uavcr::sim
