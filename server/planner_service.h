#pragma once

// The TrajectoryPlanner service on gRPC's callback API. Calls are validated on arrival, then
// queued on the WorkerPool; solver progress is coalesced so that a slow reader never blocks a
// solver (the newest unsent Progress replaces the older one); the result is always delivered.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <unordered_set>

#include "mspddp/planner/v1/planner.grpc.pb.h"
#include "server/connection_ages.h"
#include "server/validate.h"
#include "server/worker_pool.h"

namespace mspddp::server {

struct ServiceOptions {
  RequestLimits limits;
  int default_progress_every = 1;
  int max_request_bytes = 0;                     // reported in GetServerInfo; gRPC enforces it
  std::chrono::milliseconds drain_linger{1000};  // see ServerConfig::drain_linger_s
  double max_connection_age_s = 0;               // as in ServerConfig (0 = never)
  double max_connection_age_grace_s = 600;
  std::string version;
  std::string instance_id;
};

class PlannerService final : public ::mspddp::planner::v1::TrajectoryPlanner::CallbackService {
 public:
  PlannerService(ServiceOptions options, WorkerPool* pool);
  ~PlannerService();

  grpc::ServerWriteReactor<::mspddp::planner::v1::PlanEvent>* PlanTrajectory(
      grpc::CallbackServerContext* context,
      const ::mspddp::planner::v1::PlanRequest* request) override;
  grpc::ServerUnaryReactor* GetServerInfo(
      grpc::CallbackServerContext* context,
      const ::mspddp::planner::v1::GetServerInfoRequest* request,
      ::mspddp::planner::v1::ServerInfo* info) override;

  const ServiceOptions& options() const { return options_; }
  WorkerPool* pool() const { return pool_; }
  std::string NextRequestId();

  // Stops every call in flight (queued ones when a worker takes them): each ends CANCELLED. For a
  // shutdown past its grace; gRPC's own cancellation at that point reaches clients as UNAVAILABLE.
  void CancelAll();
  bool shutting_down() const { return shutting_down_.load(); }
  // From here on, calls hold their final status back after their result (until LingerEnd).
  void BeginDrain(std::chrono::system_clock::time_point grace_deadline);
  bool draining() const { return draining_.load(); }
  // A call from `peer` (a connection) has started.
  void CallStarted(const std::string& peer);
  // Whether a call from `peer` that ends now should hold its status back after its result: in a
  // drain, or when its connection may have been sent max_connection_age's GOAWAY.
  bool HoldsStatusBack(const std::string& peer) const;
  // Now plus drain_linger, at most the grace's end.
  std::chrono::system_clock::time_point LingerEnd() const;
  // A call's cancel flag, set by CancelAll while registered.
  void Register(std::atomic<bool>* cancel);
  void Unregister(std::atomic<bool>* cancel);
  // True once no PlanTrajectory call has been registered for `quiet` on end (each has reached
  // OnDone, none came); false if calls are still in flight at `deadline`.
  bool WaitForQuiet(std::chrono::milliseconds quiet,
                    std::chrono::system_clock::time_point deadline);

 private:
  const ServiceOptions options_;
  WorkerPool* const pool_;
  std::atomic<uint64_t> next_call_{1};
  std::atomic<bool> shutting_down_{false};
  std::chrono::system_clock::time_point drain_deadline_;  // written before draining_ is set
  std::atomic<bool> draining_{false};
  ConnectionAges connection_ages_;
  std::mutex calls_mu_;
  std::condition_variable calls_cv_;  // a call registered or unregistered
  std::unordered_set<std::atomic<bool>*> cancels_;
  uint64_t registrations_ = 0;
};

}  // namespace mspddp::server
