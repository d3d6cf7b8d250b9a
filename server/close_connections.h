#pragma once

// The server's one call into gRPC core's C API, kept here so that it is found and reasoned about
// in one place.

#include "grpcpp/server.h"

namespace mspddp::server {

// Closes every connection of `server` at once, ending any call still on one. Only for a drain's
// end (DrainPolicy::WaitUntilIdle): once no PlanTrajectory call is in flight, or past the grace
// once no solve is left (the calls left are stuck on clients that do not read; they end
// UNAVAILABLE, as at gRPC's own cancel).
void CloseAllConnections(grpc::Server& server);

}  // namespace mspddp::server
