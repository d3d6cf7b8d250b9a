#pragma once

// Runs the planner service: the worker pool, the gRPC server (health, reflection) and an
// in-process channel. Used by mspddp-server, the client's --embedded mode and the tests.

#include <atomic>
#include <memory>
#include <mutex>
#include <string>

#include "absl/status/statusor.h"
#include "grpcpp/channel.h"
#include "grpcpp/server.h"
#include "server/server_config.h"

namespace mspddp::server {

class AcceptWatchdog;
class HealthPort;
class Metrics;
class PlannerService;
class WorkerPool;

class PlannerServer {
 public:
  // InvalidArgument for a bad config, Unavailable when the address cannot be bound.
  static absl::StatusOr<std::unique_ptr<PlannerServer>> Start(const ServerConfig& config);

  int port() const { return port_; }                  // the bound port (0 if in-process only)
  int metrics_port() const { return metrics_port_; }  // 0 without metrics_listen
  int health_port() const;                            // 0 without health_listen
  const std::string& instance_id() const { return instance_id_; }
  // gRPC stopped accepting connections on the port (server/accept_watchdog.h): health reads
  // NOT_SERVING; the owner should shut the server down so that it is replaced.
  bool accepting_stopped() const { return accepting_stopped_.load(); }
  std::shared_ptr<grpc::Channel> InProcessChannel();  // a channel to this server without a socket
  // NOT_SERVING; keep the port open for drain_linger_s (within grace_s, and while calls are in
  // flight) so that health probes read NOT_SERVING rather than a refused connection; stop
  // accepting, let in-flight calls finish within grace_s (then cancel them), close the connections
  // left idle, then stop. Idempotent; safe from any thread but a gRPC callback.
  void Shutdown();
  void Wait();
  ~PlannerServer();  // shuts down if still running

  PlannerServer(const PlannerServer&) = delete;
  PlannerServer& operator=(const PlannerServer&) = delete;

 private:
  PlannerServer() = default;
  void SetServing(bool serving);

  ServerConfig config_;
  std::string instance_id_;
  int port_ = 0;
  int metrics_port_ = 0;
  // Destroyed in reverse: the servers (every call over), the metrics' exposer (its scrapes read
  // the service and the pool), the service, the pool.
  std::unique_ptr<WorkerPool> pool_;
  std::unique_ptr<PlannerService> service_;
  std::unique_ptr<Metrics> metrics_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<HealthPort> health_port_;          // health_listen's; null without
  std::unique_ptr<AcceptWatchdog> accept_watchdog_;  // null without accept_check_s or a port
  std::atomic<bool> accepting_stopped_{false};
  std::once_flag shutdown_once_;
};

}  // namespace mspddp::server
