#pragma once

// A plaintext port serving grpc.health.v1 alone (mspddp-server --health_listen): Kubernetes' gRPC
// probes cannot present a client certificate, so with mutual TLS on the main port they need a
// port of their own. It tells what the main port's health service tells: the server sets both.

#include <atomic>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "grpcpp/server.h"

namespace mspddp::server {

class HealthPort {
 public:
  // Listens on `address` (host:port; port 0 = any), NOT_SERVING until SetServing(true).
  // Unavailable naming --health_listen when it cannot be bound.
  static absl::StatusOr<std::unique_ptr<HealthPort>> Start(const std::string& address);
  ~HealthPort();

  int port() const { return port_; }
  // For the whole server ("") and for the planner's service name; any other name is NOT_FOUND.
  void SetServing(bool serving) { serving_.store(serving); }
  void Shutdown();  // closes the port now; idempotent

  HealthPort(const HealthPort&) = delete;
  HealthPort& operator=(const HealthPort&) = delete;

 private:
  class Service;
  HealthPort();

  std::atomic<bool> serving_{false};
  std::unique_ptr<Service> service_;
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;
};

}  // namespace mspddp::server
