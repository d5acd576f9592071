// The time source of the server's parts: absl::Now in production, a test's clock through the
// `clock` of Server::Options (handed to the registry, the source, the admin service and the
// pipeline), so that timestamps and time-dependent behaviour are deterministic in tests.
// Waits and gRPC deadlines stay on real time.
#ifndef UAVCR_SERVER_CLOCK_H_
#define UAVCR_SERVER_CLOCK_H_

#include <functional>

#include "absl/time/clock.h"
#include "absl/time/time.h"

namespace uavcr::server {

// Null = the real clock (absl::Now). Called from any thread: a test clock must be thread-safe.
using ClockFn = std::function<absl::Time()>;

inline absl::Time NowFrom(const ClockFn& clock) { return clock ? clock() : absl::Now(); }

}  // namespace uavcr::server

#endif  // UAVCR_SERVER_CLOCK_H_
