// uavcr.v1.ResolutionAdvisory over gRPC (callback API): thin handlers around
// server/pipeline.h that count each request in the metrics and convert its status in one
// place (status_util).
//
// Where the work runs: a snapshot of at most `inline_max_uavs` UAVs (the common case) is
// answered on the gRPC thread that received it, as the health service is, with no thread
// hop; a larger one goes to the WorkPool so that it never holds up gRPC's own threads (and
// with them the small requests and the health checks).
//
// StreamAdvisories answers each message in order with the model active when that message
// arrived (a stream spans hot swaps). An invalid message ends the stream with its error,
// prefixed "message <k> (request_id "..."): ". While the server drains, a stream is ended
// with UNAVAILABLE after the answer in progress (or at its next message), so the client
// reconnects elsewhere; a message counts as in flight until its answer is written.
#ifndef UAVCR_SERVER_ADVISORY_SERVICE_H_
#define UAVCR_SERVER_ADVISORY_SERVICE_H_

#include <atomic>

#include "server/metrics.h"
#include "server/pipeline.h"
#include "server/work_pool.h"
#include "uavcr/v1/advisory_service.grpc.pb.h"

namespace uavcr::server {

class AdvisoryService final : public uavcr::v1::ResolutionAdvisory::CallbackService {
 public:
  struct Options {
    int inline_max_uavs = 64;
  };

  // `pipeline` must outlive the service; `metrics` and `pool` may be null (no pool: all
  // inline) and must outlive it too.
  AdvisoryService(const AdvisoryPipeline* pipeline, Metrics* metrics, WorkPool* pool,
                  Options options);

  grpc::ServerUnaryReactor* GetAdvisories(grpc::CallbackServerContext* context,
                                          const uavcr::v1::GetAdvisoriesRequest* request,
                                          uavcr::v1::GetAdvisoriesResponse* response) override;
  grpc::ServerBidiReactor<uavcr::v1::GetAdvisoriesRequest, uavcr::v1::GetAdvisoriesResponse>*
  StreamAdvisories(grpc::CallbackServerContext* context) override;
  grpc::ServerUnaryReactor* DetectConflicts(grpc::CallbackServerContext* context,
                                            const uavcr::v1::DetectConflictsRequest* request,
                                            uavcr::v1::DetectConflictsResponse* response) override;

  // Streams end after their current answer from now on.
  void SetDraining() { draining_.store(true); }
  bool draining() const { return draining_.load(); }

 private:
  class StreamReactor;
  // Runs `task` inline or on the pool, by snapshot size.
  template <typename F>
  void Dispatch(int uavs, F&& task);

  const AdvisoryPipeline* const pipeline_;
  Metrics* const metrics_;
  WorkPool* const pool_;
  const Options options_;
  std::atomic<bool> draining_{false};
};

}  // namespace uavcr::server

#endif  // UAVCR_SERVER_ADVISORY_SERVICE_H_
