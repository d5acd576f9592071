// The requests of a load test, generated and serialized before the run so that the client's
// own CPU during the run goes to gRPC alone.
//
// Snapshots come from the scenario generator (paper Algorithm 1) for small N, or from the
// dense city mix (core/city.h) for `city` or N > kMaxGeneratedUavs; city areas keep the
// default city density (1000 UAVs on 20 km x 20 km) unless a side is given.
#ifndef UAVCR_SIMCLIENT_REQUEST_POOL_H_
#define UAVCR_SIMCLIENT_REQUEST_POOL_H_

#include <grpcpp/support/byte_buffer.h>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "uavcr/v1/advisory_service.pb.h"

namespace uavcr::sim {

enum class LoadMethod { kAdvisories, kStream, kDetect, kHealth };

std::string_view MethodName(LoadMethod method);  // "advisories", "stream", "detect", "health"
std::optional<LoadMethod> ParseMethod(std::string_view name);
// Full gRPC method path, e.g. "/uavcr.v1.ResolutionAdvisory/GetAdvisories".
const char* MethodPath(LoadMethod method);

inline constexpr int kMaxGeneratedUavs = 12;

struct PoolOptions {
  int uavs = 4;
  bool city = false;
  int size = 0;  // distinct requests; 0 = 256 (generator) or 8 (city)
  uint64_t seed = 1;
  double city_side_m = 0.0;  // 0 = keep the default city density
  std::string policy;        // RequestOptions.policy ("" = the active model)
  bool omit_graph = false;
  v1::ShieldMode shield = v1::SHIELD_MODE_UNSPECIFIED;  // RequestOptions.shield
  // Every n-th request (n > 0) carries a negative ground speed, which the service must refuse
  // with INVALID_ARGUMENT: exercises the error path and the per-code counting.
  int invalid_every = 0;
};

struct RequestPool {
  LoadMethod method = LoadMethod::kHealth;
  std::vector<grpc::ByteBuffer> requests;  // serialized request messages
  std::vector<bool> invalid;               // per request: made invalid on purpose
  std::string source;                      // "scenario", "city" or "none" (health)
  int uavs_per_request = 0;
  int invalid_requests = 0;
  size_t total_bytes = 0;
};

absl::StatusOr<RequestPool> BuildRequestPool(LoadMethod method, const PoolOptions& options);

}  // namespace uavcr::sim

#endif  // UAVCR_SIMCLIENT_REQUEST_POOL_H_
