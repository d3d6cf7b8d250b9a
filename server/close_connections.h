#pragma once

// The server's one call into gRPC core's C API, kept here so that it is found and reasoned about
// in one place.

#include "grpcpp/server.h"

namespace mspddp::server {

// Closes every connection of `server` at once, ending any call still on one. Only for a drain's
// end, once no PlanTrajectory call is in flight (DrainPolicy::WaitUntilIdle).
void CloseAllConnections(grpc::Server& server);

}  // namespace mspddp::server
