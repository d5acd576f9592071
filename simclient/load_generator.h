// The load generator (`uavcr-sim load`), in the manner of ghz: C requests in flight over K
// connections, closed loop (each reply immediately sends the next request) or open loop at a
// fixed rate, for a warm-up then a measured duration; per-second progress; a final report
// with counts by status code, throughput and latency percentiles.
//
// Efficient by construction, since client and server share two cores: requests are
// pre-serialized (request_pool.h) and sent as raw bytes through the generic stub's callback
// API, with no client threads of our own besides the progress loop (and the pacer in open
// loop); replies are not parsed unless asked (swap drill: the model version of each reply).
//
// Accounting: a request belongs to the measurement when it *started* in
// [warm-up end, warm-up end + duration); it is counted when it completes (the run waits for
// the ones in flight). requests == ok + errors always. Open loop measures latency from the
// scheduled send time, so a client that falls behind shows it in the latency instead of
// hiding it (coordinated omission). Streams (`stream`): each in-flight slot is one
// StreamAdvisories call carrying one request at a time; the per-request deadline does not
// apply to stream messages (the stream has the run's deadline) and open loop is refused.
//
// Thread safety: RunLoad is blocking and may be called from one thread at a time per pool.
#ifndef UAVCR_SIMCLIENT_LOAD_GENERATOR_H_
#define UAVCR_SIMCLIENT_LOAD_GENERATOR_H_

#include <grpcpp/grpcpp.h>

#include <cstdint>
#include <map>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "report/json_writer.h"
#include "simclient/latency_histogram.h"
#include "simclient/request_pool.h"

namespace uavcr::sim {

struct LoadOptions {
  int concurrency = 8;       // requests in flight (closed loop) / at most in flight (open)
  double rps = 0.0;          // > 0: open loop at this rate
  double duration_s = 10.0;  // measured
  double warmup_s = 1.0;     // before the measurement, not counted
  double deadline_ms = 0.0;  // per request; 0 = the end of the run + 10 s
  // Parse GetAdvisoriesResponse replies (advisories, stream) and count the
  // DecisionSource.model_version and policy they carry.
  bool parse_responses = false;
  std::ostream* progress = nullptr;  // a line a second when set
};

struct LoadReport {
  std::string method;
  std::string source;  // of the snapshots
  int uavs = 0;
  int concurrency = 0;
  int connections = 0;
  double target_rps = 0.0;  // 0 = closed loop
  double duration_s = 0.0;  // measured window actually run
  double warmup_s = 0.0;
  int64_t requests = 0;
  int64_t ok = 0;
  int64_t errors = 0;
  std::map<std::string, int64_t> errors_by_code;  // "INVALID_ARGUMENT" -> n
  int64_t invalid_sent = 0;                       // deliberately invalid requests among `requests`
  double rps = 0.0;                               // requests / duration_s
  LatencyHistogram latency;                       // of every measured request, ok or not
  LatencyHistogram latency_ok;
  std::map<int64_t, int64_t> versions_seen;      // model_version -> replies (parse_responses)
  std::map<std::string, int64_t> policies_seen;  // DecisionSource.policy -> replies
  int64_t fallback_replies = 0;
  int64_t stream_restarts = 0;  // streams that ended early and were reopened
  int64_t sent_total = 0;       // including warm-up
};

// `channels` are the K connections (slot i uses channel i % K).
absl::StatusOr<LoadReport> RunLoad(const std::vector<std::shared_ptr<grpc::Channel>>& channels,
                                   const RequestPool& pool, const LoadOptions& options);

// Adds `part` (a later run of the same method and pool) to `total`: counts, maps and
// histograms summed, durations added, rps recomputed. An empty `total` (no method yet)
// becomes a copy of `part`.
void MergeLoadReport(const LoadReport& part, LoadReport* total);

// Upper-case name of a gRPC status code ("DEADLINE_EXCEEDED").
std::string StatusCodeName(grpc::StatusCode code);

// Human-readable report: counts, codes, throughput, percentiles, ASCII histogram.
std::string FormatLoadReport(const LoadReport& report);
// The report's fields (at least method, requests, ok, errors, rps,
// latency_ms{p50, p90, p99, p99_9, max, mean, min}, errors_by_code) into the current JSON
// object; WriteLoadReportJson wraps them in an object of their own.
void WriteLoadReportFields(const LoadReport& r, report::JsonWriter* json);
void WriteLoadReportJson(const LoadReport& r, report::JsonWriter* json);

}  // namespace uavcr::sim

#endif  // UAVCR_SIMCLIENT_LOAD_GENERATOR_H_
