#pragma once

// How large a PlanResult can be at a server's limits, for ServerInfo (issue 20): a result larger
// than a client's receive limit (gRPC's default is 4 MiB) ends RESOURCE_EXHAUSTED on the client
// side after the server solved and sent it, so clients need the bound before they ask. Upper
// bounds, measured on messages with every field set (doubles are 8 bytes whatever their value,
// integers at their widest), so that they stay true as fields are added.

#include <cstdint>

#include "server/validate.h"

namespace mspddp::server {

// gRPC's default receive limit for a client's messages (GRPC_DEFAULT_MAX_RECV_MESSAGE_LENGTH).
inline constexpr int64_t kDefaultClientReceiveBytes = 4 * 1024 * 1024;

struct ResultSizeBound {
  int64_t point_bytes = 0;    // one TrajectoryPoint in a result, its tag and length included
  int64_t segment_bytes = 0;  // one Segment and its WaypointResult
  int64_t fixed_bytes = 0;    // the rest: status, numbers, message, request_id, every zone
  // A returned warm start (PlanRequest.return_warm_start): per step, and per segment.
  int64_t warm_start_step_bytes = 0;
  int64_t warm_start_segment_bytes = 0;
};

// The bound for results of a server with these limits.
ResultSizeBound BoundResultSize(const RequestLimits& limits);

// The largest PlanEvent carrying a result: max_total_steps + segments + 1 trajectory points (a
// stride of 1) at the most segments, and a returned warm start.
int64_t MaxResultBytes(const RequestLimits& limits);

// The most trajectory points a result can carry and still fit in `receive_bytes`, whatever its
// segments (at most the limit's) and zones.
int64_t TrajectoryPointsWithin(const RequestLimits& limits, int64_t receive_bytes);

}  // namespace mspddp::server
