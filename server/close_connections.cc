#include "server/close_connections.h"

#include "grpc/grpc.h"

namespace mspddp::server {

// Why: after Shutdown, gRPC keeps a connection open until its client answers the GOAWAY or hangs
// up, or until Shutdown's deadline (the grace plus the backstop): a client that does not poll its
// channel holds the drain up that long. The C++ API cannot close a connection that has no call,
// and gRPC core's grpc_server_cancel_all_calls, despite its name, does: it sends each of the
// server's channels a disconnect, which also ends the calls on it.
//
// What it relies on: grpc::Server::c_server() (public, marked experimental) is the core server
// that this one wraps; the server's Shutdown has begun (the C API allows the call only then: the
// drain's thread starts just before Shutdown and waits DrainPolicy::kQuiet at least; core takes
// the server's lock for the call, so Shutdown may be under way on another thread). The calls it
// ends are gRPC's own (health watches, reflection), and past the grace PlanTrajectory calls
// whose clients stopped reading: otherwise the caller makes sure that no PlanTrajectory call is
// left, whose client would see UNAVAILABLE instead of its result.
void CloseAllConnections(grpc::Server& server) { grpc_server_cancel_all_calls(server.c_server()); }

}  // namespace mspddp::server
