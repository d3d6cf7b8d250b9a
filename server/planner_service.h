#pragma once

// The TrajectoryPlanner service on gRPC's callback API. Each PlanTrajectory call is a PlanCall
// (server/plan_call.h); the service owns what the calls share: the options, the worker pool's
// address, the registry of calls in flight and the drain policy.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>

#include "mspddp/planner/v1/planner.grpc.pb.h"
#include "server/call_registry.h"
#include "server/drain_policy.h"
#include "server/memory_budget.h"
#include "server/server_config.h"
#include "server/validate.h"
#include "server/worker_pool.h"

namespace mspddp::server {

class Metrics;

// What the service runs with: the server's config (its instance_id filled in) and the version.
struct ServiceOptions {
  ServerConfig config;
  std::string version;
};

class PlannerService final : public ::mspddp::planner::v1::TrajectoryPlanner::CallbackService {
 public:
  // metrics: where calls report their end; null = none. It outlives the service.
  PlannerService(ServiceOptions options, WorkerPool* pool, Metrics* metrics = nullptr);

  grpc::ServerWriteReactor<::mspddp::planner::v1::PlanEvent>* PlanTrajectory(
      grpc::CallbackServerContext* context,
      const ::mspddp::planner::v1::PlanRequest* request) override;
  grpc::ServerUnaryReactor* GetServerInfo(
      grpc::CallbackServerContext* context,
      const ::mspddp::planner::v1::GetServerInfoRequest* request,
      ::mspddp::planner::v1::ServerInfo* info) override;

  // For the server's shutdown: the calls in flight, and how a drain treats them.
  CallRegistry& calls() { return calls_; }
  DrainPolicy& drain() { return drain_; }

 private:
  std::string NextRequestId();

  const ServiceOptions options_;
  WorkerPool* const pool_;
  Metrics* const metrics_;
  std::atomic<uint64_t> next_call_{1};
  CallRegistry calls_;
  DrainPolicy drain_;
  MemoryBudget memory_;
};

}  // namespace mspddp::server
