#include "server/metrics.h"

#include <exception>
#include <mutex>
#include <utility>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "prometheus/collectable.h"
#include "prometheus/counter.h"
#include "prometheus/exposer.h"
#include "prometheus/gauge.h"
#include "prometheus/histogram.h"
#include "prometheus/registry.h"

namespace mspddp::server {

// The registry, with the load gauges set from the sampler just before each collection.
class Metrics::SampledRegistry final : public prometheus::Collectable {
 public:
  SampledRegistry(std::shared_ptr<prometheus::Registry> registry, LoadSampler sampler)
      : registry_(std::move(registry)),
        sampler_(std::move(sampler)),
        queued_(AddGauge("mspddp_queued_calls", "PlanTrajectory calls waiting for a worker")),
        running_(AddGauge("mspddp_running_calls",
                          "PlanTrajectory calls in flight, from their arrival to their end")),
        busy_(AddGauge("mspddp_busy_workers", "Workers solving")),
        segment_parallel_tasks_(
            prometheus::BuildCounter()
                .Name("mspddp_segment_parallel_tasks_total")
                .Help("Half-iterations of a large solve that an idle worker ran beside it")
                .Register(*registry_)
                .Add({})) {}

  std::vector<prometheus::MetricFamily> Collect() const override {
    const Load load = sampler_();
    queued_.Set(load.queued_calls);
    running_.Set(load.running_calls);
    busy_.Set(load.busy_workers);
    {
      // A counter only moves up, by what the pool counted since the last scrape; two scrapes at
      // once must not both add it.
      std::lock_guard lock(counter_mu_);
      const double added = static_cast<double>(load.segment_parallel_tasks) -
                           segment_parallel_tasks_.Value();
      if (added > 0) segment_parallel_tasks_.Increment(added);
    }
    return registry_->Collect();
  }

 private:
  prometheus::Gauge& AddGauge(const std::string& name, const std::string& help) {
    return prometheus::BuildGauge().Name(name).Help(help).Register(*registry_).Add({});
  }

  const std::shared_ptr<prometheus::Registry> registry_;
  const LoadSampler sampler_;
  prometheus::Gauge& queued_;
  prometheus::Gauge& running_;
  prometheus::Gauge& busy_;
  prometheus::Counter& segment_parallel_tasks_;
  mutable std::mutex counter_mu_;
};

absl::Status CheckListenAddress(const std::string& flag, const std::string& address) {
  const size_t colon = address.rfind(':');
  int port = -1;
  const bool ok = colon != std::string::npos && colon > 0 && colon + 1 < address.size() &&
                  absl::SimpleAtoi(address.substr(colon + 1), &port) && port >= 0 &&
                  port <= 65535 && address.find_first_of(" \t/") == std::string::npos;
  if (ok) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat("--", flag, " must be host:port, e.g. 0.0.0.0:9090 (got '", address, "')"));
}

absl::StatusOr<std::unique_ptr<Metrics>> Metrics::Start(const std::string& listen_address,
                                                        const std::string& version, int workers) {
  if (absl::Status address = CheckListenAddress("metrics_listen", listen_address); !address.ok()) {
    return address;
  }
  std::unique_ptr<Metrics> self(new Metrics());
  self->registry_ = std::make_shared<prometheus::Registry>();
  prometheus::Registry& registry = *self->registry_;
  self->plans_ =
      &prometheus::BuildCounter()
           .Name("mspddp_plans_total")
           .Help(
               "Plans sent (PlanTrajectory calls that ended OK with a result), by plan status and "
               "algorithm")
           .Register(registry);
  self->rpcs_ = &prometheus::BuildCounter()
                     .Name("mspddp_plan_rpcs_total")
                     .Help("PlanTrajectory calls ended, by gRPC status code")
                     .Register(registry);
  // Seconds, Prometheus' unit; from a small plan's milliseconds to the solves of minutes.
  const prometheus::Histogram::BucketBoundaries seconds = {
      0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30, 60, 300};
  self->solve_seconds_ = &prometheus::BuildHistogram()
                              .Name("mspddp_solve_seconds")
                              .Help("Solver time of the calls that were solved")
                              .Register(registry)
                              .Add({}, seconds);
  self->queue_seconds_ = &prometheus::BuildHistogram()
                              .Name("mspddp_queue_seconds")
                              .Help("Time calls waited for a worker")
                              .Register(registry)
                              .Add({}, seconds);
  self->iterations_ = &prometheus::BuildHistogram()
                           .Name("mspddp_solve_iterations")
                           .Help("Solver iterations of the calls that were solved")
                           .Register(registry)
                           .Add({}, prometheus::Histogram::BucketBoundaries{
                                        1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 10000});
  self->result_bytes_ = &prometheus::BuildHistogram()
                             .Name("mspddp_result_size_bytes")
                             .Help("Size in bytes of the message carrying each result sent")
                             .Register(registry)
                             .Add({}, prometheus::Histogram::BucketBoundaries{
                                          1e3, 1e4, 1e5, 3e5, 1e6, 3e6, 1e7, 3e7, 1e8});
  prometheus::BuildGauge()
      .Name("mspddp_build_info")
      .Help("Always 1; the server's version as a label")
      .Register(registry)
      .Add({{"version", version}})
      .Set(1);
  prometheus::BuildGauge()
      .Name("mspddp_workers")
      .Help("Solver threads")
      .Register(registry)
      .Add({})
      .Set(workers);
  try {
    self->exposer_ = std::make_unique<prometheus::Exposer>(listen_address, /*num_threads=*/2);
  } catch (const std::exception& e) {
    return absl::UnavailableError(
        absl::StrCat("--metrics_listen: cannot listen on '", listen_address, "' (", e.what(), ")"));
  }
  const std::vector<int> ports = self->exposer_->GetListeningPorts();
  self->port_ = ports.empty() ? 0 : ports.front();
  return self;
}

void Metrics::ServeWith(LoadSampler sampler) {
  collectable_ = std::make_shared<SampledRegistry>(registry_, std::move(sampler));
  exposer_->RegisterCollectable(collectable_);
}

Metrics::~Metrics() { exposer_.reset(); }

void Metrics::CallEnded(const CallEnd& end) {
  rpcs_->Add({{"code", end.code}}).Increment();
  if (end.queued) queue_seconds_->Observe(end.queue_ms / 1000);
  if (end.solved) {
    solve_seconds_->Observe(end.solve_ms / 1000);
    iterations_->Observe(end.iterations);
  }
  if (!end.plan_status.empty()) {
    plans_->Add({{"status", end.plan_status}, {"algorithm", end.algorithm}}).Increment();
    result_bytes_->Observe(static_cast<double>(end.result_bytes));
  }
}

}  // namespace mspddp::server
