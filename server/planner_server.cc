#include "server/planner_server.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <mutex>
#include <random>
#include <thread>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "grpcpp/ext/proto_server_reflection_plugin.h"
#include "grpcpp/health_check_service_interface.h"
#include "grpcpp/impl/server_builder_option.h"
#include "grpcpp/impl/server_builder_plugin.h"
#include "grpcpp/security/server_credentials.h"
#include "grpcpp/server_builder.h"
#include "server/accept_watchdog.h"
#include "server/close_connections.h"
#include "server/drain_policy.h"
#include "server/health_port.h"
#include "server/log_format.h"
#include "server/metrics.h"
#include "server/open_file_limit.h"
#include "server/planner_service.h"
#include "server/tls.h"
#include "server/worker_pool.h"
#include "spdlog/spdlog.h"

#ifndef MSPDDP_VERSION
#define MSPDDP_VERSION "0.0.0"
#endif

namespace mspddp::server {
namespace {

std::string GeneratedInstanceId() {
  char host[256] = {};
  if (gethostname(host, sizeof(host) - 1) != 0) host[0] = '\0';
  std::random_device random;
  return absl::StrFormat("%s-%06x", host[0] ? host : "mspddp", random() & 0xffffff);
}

// Drops the reflection plugin, which linking grpc++_reflection registers for every server (a
// static initialiser in gRPC's plugin: InitProtoReflectionServerBuilderPlugin only makes sure it
// is linked), unless ServerConfig::reflection asks for it.
class WithoutReflection final : public grpc::ServerBuilderOption {
 public:
  void UpdateArguments(grpc::ChannelArguments* /*args*/) override {}
  void UpdatePlugins(std::vector<std::unique_ptr<grpc::ServerBuilderPlugin>>* plugins) override {
    plugins->erase(std::remove_if(plugins->begin(), plugins->end(),
                                  [](const std::unique_ptr<grpc::ServerBuilderPlugin>& plugin) {
                                    return absl::StrContains(plugin->name(), "reflection");
                                  }),
                   plugins->end());
  }
};

absl::Status CheckConfig(const ServerConfig& c) {
  if (c.workers < 0) return absl::InvalidArgumentError("workers must be >= 0");
  if (c.max_queue < 0) return absl::InvalidArgumentError("max_queue must be >= 0");
  if (absl::Status limits = ValidateLimits(c.limits); !limits.ok()) return limits;
  // gRPC needs some room for the request's framing; 0 or less would refuse every call.
  if (c.max_request_bytes < 1024) {
    return absl::InvalidArgumentError("max_request_bytes must be >= 1024");
  }
  if (c.default_progress_every < 1) {
    return absl::InvalidArgumentError("default_progress_every must be >= 1");
  }
  if (!(c.grace_s >= 0)) return absl::InvalidArgumentError("grace_s must be >= 0");
  if (!(c.drain_linger_s >= 0 && c.drain_linger_s <= 60)) {
    return absl::InvalidArgumentError("drain_linger_s must be in [0, 60]");
  }
  if (!(c.max_connection_age_s >= 0 && c.max_connection_age_s < 2e6)) {
    return absl::InvalidArgumentError("max_connection_age_s must be in [0, 2e6)");
  }
  if (!(c.max_connection_age_grace_s >= 0 && c.max_connection_age_grace_s < 2e6)) {
    return absl::InvalidArgumentError("max_connection_age_grace_s must be in [0, 2e6)");
  }
  if (c.max_concurrent_streams < 1) {
    return absl::InvalidArgumentError("--max_concurrent_streams must be >= 1");
  }
  if (!(c.max_send_s >= 0 && c.max_send_s <= 86400)) {
    return absl::InvalidArgumentError("--max_send_s must be in [0, 86400] (0: no bound)");
  }
  if (!(c.accept_check_s >= 0 && c.accept_check_s <= 3600)) {
    return absl::InvalidArgumentError("--accept_check_s must be in [0, 3600] (0: off)");
  }
  if (!c.metrics_listen.empty()) {
    if (absl::Status s = CheckListenAddress("metrics_listen", c.metrics_listen); !s.ok()) return s;
  }
  if (!c.health_listen.empty()) {
    if (absl::Status s = CheckListenAddress("health_listen", c.health_listen); !s.ok()) return s;
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<std::unique_ptr<PlannerServer>> PlannerServer::Start(const ServerConfig& config) {
  if (absl::Status status = CheckConfig(config); !status.ok()) return status;
  absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> credentials =
      MakeServerCredentials({config.tls_cert_file, config.tls_key_file, config.tls_client_ca_file});
  if (!credentials.ok()) return credentials.status();
  std::unique_ptr<PlannerServer> self(new PlannerServer());
  self->config_ = config;
  self->instance_id_ = config.instance_id.empty() ? GeneratedInstanceId() : config.instance_id;
  const int workers = config.workers > 0
                          ? config.workers
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  self->pool_ = std::make_unique<WorkerPool>(workers, config.max_queue);

  if (!config.metrics_listen.empty()) {
    absl::StatusOr<std::unique_ptr<Metrics>> metrics =
        Metrics::Start(config.metrics_listen, MSPDDP_VERSION, workers);
    if (!metrics.ok()) return metrics.status();
    self->metrics_ = std::move(*metrics);
    self->metrics_port_ = self->metrics_->port();
  }

  ServiceOptions options{config, MSPDDP_VERSION};
  options.config.instance_id = self->instance_id_;
  self->service_ =
      std::make_unique<PlannerService>(options, self->pool_.get(), self->metrics_.get());
  if (self->metrics_ != nullptr) {
    self->metrics_->ServeWith([pool = self->pool_.get(), service = self->service_.get()] {
      return Metrics::Load{pool->queued(), service->calls().in_flight(), pool->running(),
                           pool->helped()};
    });
  }

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  if (!config.reflection) builder.SetOption(std::make_unique<WithoutReflection>());
  // gRPC sets SO_REUSEPORT by default: a second server on a taken port would then start and
  // silently share the traffic. Make binding a taken port an error instead.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  // Bounds what one request can make the server buffer before validation sees it.
  builder.SetMaxReceiveMessageSize(config.max_request_bytes);
  // gRPC 1.51 inflates a compressed request whole before it compares its size with the limit
  // above (a 1 MB gzip request of 200 MB cost 200 MB and more). With no algorithm but identity
  // enabled, a compressed request ends UNIMPLEMENTED ("Compression algorithm 'gzip' is
  // disabled") when its headers arrive, before its message is read. Results are not compressed
  // either (clients told to accept identity only); requests are small, results are doubles.
  builder.SetCompressionAlgorithmSupportStatus(GRPC_COMPRESS_DEFLATE, false);
  builder.SetCompressionAlgorithmSupportStatus(GRPC_COMPRESS_GZIP, false);
  builder.AddChannelArgument(GRPC_ARG_MAX_CONCURRENT_STREAMS, config.max_concurrent_streams);
  if (config.max_connection_age_s > 0) {
    builder.AddChannelArgument(GRPC_ARG_MAX_CONNECTION_AGE_MS,
                               static_cast<int>(config.max_connection_age_s * 1000));
    builder.AddChannelArgument(GRPC_ARG_MAX_CONNECTION_AGE_GRACE_MS,
                               static_cast<int>(config.max_connection_age_grace_s * 1000));
  }
  if (!config.listen_address.empty()) {
    builder.AddListeningPort(config.listen_address, *credentials, &self->port_);
  }
  builder.RegisterService(self->service_.get());
  self->server_ = builder.BuildAndStart();
  if (!self->server_ || (!config.listen_address.empty() && self->port_ == 0)) {
    return absl::UnavailableError(
        absl::StrCat("cannot listen on '", config.listen_address, "' (address in use or invalid)"));
  }
  if (!config.health_listen.empty()) {
    absl::StatusOr<std::unique_ptr<HealthPort>> health = HealthPort::Start(config.health_listen);
    if (!health.ok()) return health.status();
    self->health_port_ = std::move(*health);
  }
  self->SetServing(false);  // until every worker holds its solver
  self->pool_->WaitReady();
  self->SetServing(true);
  if (config.accept_check_s > 0 && self->port_ > 0) {
    const auto period =
        std::chrono::milliseconds(static_cast<int64_t>(config.accept_check_s * 1000));
    // Patience: a live gRPC takes a connection within milliseconds, even under load.
    self->accept_watchdog_ = std::make_unique<AcceptWatchdog>(
        self->port_, period, std::chrono::seconds(5), [server = self.get()] {
          LogEvent(spdlog::level::err,
                   absl::StrFormat("--listen: gRPC stopped accepting connections on port %d (after "
                                   "an accept error such as EMFILE, gRPC 1.51 never accepts "
                                   "again): health NOT_SERVING, to be replaced",
                                   server->port_),
                   {{"accepting", false}});
          server->accepting_stopped_.store(true);
          server->SetServing(false);
        });
  }
  const bool tls = !config.tls_cert_file.empty();
  const std::string listen = config.listen_address.empty() ? "(in-process)" : config.listen_address;
  // The message as before (scripts and tests wait for "listening on"); the fields it already
  // says are repeated in JSON only, where they are what a pipeline reads.
  nlohmann::ordered_json fields;
  if (CurrentLogFormat() == LogFormat::kJson) {
    fields = {{"version", MSPDDP_VERSION}, {"instance_id", self->instance_id_},
              {"listen", listen},          {"port", self->port_},
              {"workers", workers},        {"max_queue", config.max_queue}};
  }
  fields["tls"] = tls;
  fields["mutual_tls"] = tls && !config.tls_client_ca_file.empty();
  fields["max_waypoints"] = config.limits.max_waypoints;
  fields["max_steps_per_segment"] = config.limits.max_steps_per_segment;
  fields["max_total_steps"] = config.limits.max_total_steps;
  fields["max_request_bytes"] = config.max_request_bytes;
  fields["memory_budget_mb"] = config.memory_budget_mb;
  fields["grace_s"] = config.grace_s;
  fields["max_send_s"] = config.max_send_s;
  fields["drain_linger_s"] = config.drain_linger_s;
  fields["max_connection_age_s"] = config.max_connection_age_s;
  fields["metrics_port"] = self->metrics_port_;
  fields["health_port"] = self->health_port();
  fields["max_concurrent_streams"] = config.max_concurrent_streams;
  fields["reflection"] = config.reflection;
  fields["request_compression"] = false;
  fields["max_open_files"] = OpenFileSoftLimit();
  fields["accept_check_s"] =
      self->accept_watchdog_ != nullptr && self->accept_watchdog_->sockets() > 0
          ? config.accept_check_s
          : 0.0;
  LogEvent(spdlog::level::info,
           absl::StrFormat("mspddp-server %s instance %s listening on %s port %d with %d workers, "
                           "queue %d",
                           MSPDDP_VERSION, self->instance_id_, listen, self->port_, workers,
                           config.max_queue),
           fields);
  return self;
}

void PlannerServer::SetServing(bool serving) {
  if (health_port_ != nullptr) health_port_->SetServing(serving);
  grpc::HealthCheckServiceInterface* health = server_->GetHealthCheckService();
  if (health == nullptr) return;
  health->SetServingStatus("", serving);
  health->SetServingStatus(::mspddp::planner::v1::TrajectoryPlanner::service_full_name(), serving);
}

std::shared_ptr<grpc::Channel> PlannerServer::InProcessChannel() {
  // Results of any size, as over TCP: a long trajectory exceeds gRPC's default 4 MiB.
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(-1);
  return server_->InProcessChannel(args);
}

void PlannerServer::Shutdown() {
  std::call_once(shutdown_once_, [this] {
    spdlog::info("shutting down: draining for up to {} s", config_.grace_s);
    // First: it holds the numbers of gRPC's listening descriptors, closed by the shutdown.
    if (accept_watchdog_ != nullptr) accept_watchdog_->Stop();
    SetServing(false);
    const auto grace = std::chrono::duration_cast<std::chrono::system_clock::duration>(
        std::chrono::duration<double>(config_.grace_s));
    const auto deadline = std::chrono::system_clock::now() + grace;
    service_->drain().BeginDrain(deadline);
    // Health probes read NOT_SERVING, not a refused connection (which they take for a crash),
    // while calls are still in flight: the port stays open for the linger, within the grace, or
    // until the calls are over. Calls arriving meanwhile are served. An idle server has nothing
    // to drain: it closes at once.
    if (!config_.listen_address.empty() && service_->calls().in_flight() > 0) {
      const auto linger = std::min<std::chrono::system_clock::duration>(
          grace, std::chrono::duration_cast<std::chrono::system_clock::duration>(
                     std::chrono::duration<double>(config_.drain_linger_s)));
      service_->calls().WaitForQuiet(DrainPolicy::kQuiet,
                                     std::chrono::system_clock::now() + linger);
    }
    // The drain policy says when the connections left can be closed: idle, or holding only
    // calls whose clients do not read their results (no solve left); closing them ends those
    // calls at once instead of at gRPC's own cancel at the backstop.
    std::thread close_idle([&] {
      const DrainPolicy::Idle idle = service_->drain().WaitUntilIdle(
          service_->calls(), [pool = pool_.get()] { return pool->running() + pool->queued() > 0; });
      if (idle != DrainPolicy::Idle::kQuiet) {
        spdlog::warn(
            "drain: {} call(s) still in flight past the grace ({}): closing their "
            "connections",
            service_->calls().in_flight(),
            idle == DrainPolicy::Idle::kUnread
                ? "no solve left: their clients do not read their results"
                : "at the backstop");
      }
      CloseAllConnections(*server_);
    });
    server_->Shutdown(deadline + DrainPolicy::kBackstop);
    close_idle.join();
    // Closed last: it reads NOT_SERVING until the main port has closed.
    if (health_port_ != nullptr) health_port_->Shutdown();
    pool_->Stop();
    spdlog::info("shut down");
  });
}

void PlannerServer::Wait() { server_->Wait(); }

int PlannerServer::health_port() const {
  return health_port_ != nullptr ? health_port_->port() : 0;
}

PlannerServer::~PlannerServer() {
  if (server_ == nullptr) return;  // Start failed half-way
  Shutdown();
  server_->Wait();
}

}  // namespace mspddp::server
