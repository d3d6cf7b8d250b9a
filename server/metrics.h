#pragma once

// Prometheus metrics of the service, served by prometheus-cpp's pull exposer on their own HTTP
// port (mspddp-server --metrics_listen). The service reports each PlanTrajectory call's end here;
// the load gauges are sampled from the server when scraped, so calls pay nothing for them.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "absl/status/statusor.h"

namespace prometheus {
class Exposer;
class Registry;
class Counter;
class Histogram;
template <typename T>
class Family;
}  // namespace prometheus

namespace mspddp::server {

class Metrics {
 public:
  // What the load gauges read at each scrape.
  struct Load {
    int queued_calls = 0;   // waiting for a worker
    int running_calls = 0;  // PlanTrajectory calls in flight, from arrival to their end
    int busy_workers = 0;   // workers solving
    // Half-iterations an idle worker ran for another's solve (WorkerPool::helped).
    int64_t segment_parallel_tasks = 0;
  };
  using LoadSampler = std::function<Load()>;

  // One PlanTrajectory call's end.
  struct CallEnd {
    std::string code;         // the gRPC status code's name ("OK", "INVALID_ARGUMENT", ...)
    std::string algorithm;    // the request's algorithm's name
    std::string plan_status;  // the result's status's name; "" when no result was sent
    bool queued = false;      // reached a worker: queue_ms is meaningful
    bool solved = false;      // the solver ran: solve_ms and iterations are meaningful
    double queue_ms = 0;
    double solve_ms = 0;
    int iterations = 0;
    size_t result_bytes = 0;  // the result message's size (with plan_status only)
  };

  // Listens on `listen_address` (host:port; port 0 = any). InvalidArgument naming
  // --metrics_listen when it is malformed, Unavailable when it cannot be bound.
  static absl::StatusOr<std::unique_ptr<Metrics>> Start(const std::string& listen_address,
                                                        const std::string& version, int workers);
  // Serves /metrics from now on (404 before), the load gauges read from `sampler`: called from
  // the exposer's threads until the Metrics is destroyed. Once.
  void ServeWith(LoadSampler sampler);
  ~Metrics();  // stops the exposer first: no scrape samples the server afterwards

  int port() const { return port_; }
  void CallEnded(const CallEnd& end);

  Metrics(const Metrics&) = delete;
  Metrics& operator=(const Metrics&) = delete;

 private:
  class SampledRegistry;
  Metrics() = default;

  std::shared_ptr<prometheus::Registry> registry_;
  std::shared_ptr<SampledRegistry> collectable_;
  prometheus::Family<prometheus::Counter>* plans_ = nullptr;
  prometheus::Family<prometheus::Counter>* rpcs_ = nullptr;
  prometheus::Histogram* solve_seconds_ = nullptr;
  prometheus::Histogram* queue_seconds_ = nullptr;
  prometheus::Histogram* iterations_ = nullptr;
  prometheus::Histogram* result_bytes_ = nullptr;
  std::unique_ptr<prometheus::Exposer> exposer_;  // last: destroyed (stopped) first
  int port_ = 0;
};

// host:port with a numeric port in [0, 65535] and a non-empty host ("[::1]:9090" for IPv6);
// InvalidArgument naming `flag` otherwise.
absl::Status CheckListenAddress(const std::string& flag, const std::string& address);

}  // namespace mspddp::server
