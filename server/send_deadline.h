#pragma once

// A bound on how long a call's final item (its result, or its status behind progress nobody
// reads) may take to reach its client (--max_send_s): past it the call is cancelled,
// so that a client that stops reading cannot hold the result's memory, and its share of the
// memory budget (server/memory_budget.h), for longer. The share is given back at the call's
// OnDone, which the cancel brings.
//
// The alarm's callback runs on gRPC's executor and may race the call's OnDone, after which the
// call's context is freed: the two meet in a state the callback owns a share of, and OnDone waits
// for a cancel in progress on another thread (never for one on its own thread: gRPC may run
// OnDone inline in the cancel).

#include <chrono>
#include <memory>

#include "grpcpp/alarm.h"
#include "grpcpp/server_context.h"

namespace mspddp::server {

class SendDeadline {
 public:
  explicit SendDeadline(grpc::CallbackServerContext* context);
  ~SendDeadline();  // after Done
  SendDeadline(const SendDeadline&) = delete;
  SendDeadline& operator=(const SendDeadline&) = delete;

  // The final item has been handed to gRPC: the call is cancelled at `deadline` unless Done
  // comes first. Once; later calls do nothing. Not concurrently with Done.
  void Arm(std::chrono::system_clock::time_point deadline);
  // From the call's OnDone: the context is never touched after it returns.
  void Done();
  // The deadline passed and the call was cancelled for it (meaningful after Done).
  bool expired() const;

 private:
  struct Shared;
  std::shared_ptr<Shared> shared_;
  std::unique_ptr<grpc::Alarm> alarm_;  // made by Arm
};

}  // namespace mspddp::server
