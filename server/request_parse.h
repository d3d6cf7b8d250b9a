#pragma once

// How PlanTrajectory's request bytes become a PlanRequest. gRPC's own handler for a callback
// method answers bytes that do not parse with UNIMPLEMENTED and no message, before the service
// sees the call (so nothing logs it), and protobuf logs a string field's bad UTF-8 on stderr by
// itself. This handler parses the bytes itself and hands a call whose bytes do not parse to the
// service as an empty request with the reason (UnparsedRequestReason), so that the call ends
// INVALID_ARGUMENT with a message naming what is wrong (the field, for bad UTF-8), and is logged
// like any refused call. Calls whose bytes parse take gRPC's path unchanged.

#include <functional>
#include <memory>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "grpcpp/impl/codegen/proto_utils.h"  // before the handlers: their SerializationTraits
#include "grpcpp/impl/codegen/server_callback_handlers.h"
#include "mspddp/planner/v1/planner.pb.h"

namespace mspddp::server {

// Why the bytes are not a PlanRequest (InvalidArgument), OK when they are one (into *request).
absl::Status ParsePlanRequest(absl::string_view bytes, ::mspddp::planner::v1::PlanRequest* request);

// While the service's PlanTrajectory runs for a call whose bytes did not parse: the reason, as
// ParsePlanRequest said it (the request it is given is then empty); null otherwise.
const char* UnparsedRequestReason();

class PlanRequestHandler final : public grpc::internal::MethodHandler {
 public:
  using Request = ::mspddp::planner::v1::PlanRequest;
  using Event = ::mspddp::planner::v1::PlanEvent;
  using GetReactor =
      std::function<grpc::ServerWriteReactor<Event>*(grpc::CallbackServerContext*, const Request*)>;

  explicit PlanRequestHandler(GetReactor get_reactor);

  void RunHandler(const HandlerParameter& param) override;
  void* Deserialize(grpc_call* call, grpc_byte_buffer* request, grpc::Status* status,
                    void** handler_data) override;

 private:
  // gRPC's handler does the rest: the reactor's setup, its writes and its end.
  grpc::internal::CallbackServerStreamingHandler<Request, Event> handler_;
};

}  // namespace mspddp::server
