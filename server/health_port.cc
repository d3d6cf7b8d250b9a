#include "server/health_port.h"

#include <chrono>
#include <vector>

#include "absl/strings/str_cat.h"
#include "grpcpp/ext/health_check_service_server_builder_option.h"
#include "grpcpp/impl/server_builder_option.h"
#include "grpcpp/impl/server_builder_plugin.h"
#include "grpcpp/security/server_credentials.h"
#include "grpcpp/server_builder.h"
#include "mspddp/planner/v1/planner.grpc.pb.h"

namespace mspddp::server {
namespace {

namespace health = ::grpc::health::v1;

// Drops the builder's plugins: this port serves grpc.health.v1 alone, without the reflection
// service that InitProtoReflectionServerBuilderPlugin adds to every server.
class WithoutPlugins final : public grpc::ServerBuilderOption {
 public:
  void UpdateArguments(grpc::ChannelArguments* /*args*/) override {}
  void UpdatePlugins(std::vector<std::unique_ptr<grpc::ServerBuilderPlugin>>* plugins) override {
    plugins->clear();
  }
};

}  // namespace

// Check only: Watch stays UNIMPLEMENTED (probes use Check).
class HealthPort::Service final : public health::Health::CallbackService {
 public:
  explicit Service(const std::atomic<bool>* serving) : serving_(serving) {}

  grpc::ServerUnaryReactor* Check(grpc::CallbackServerContext* context,
                                  const health::HealthCheckRequest* request,
                                  health::HealthCheckResponse* response) override {
    grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
    if (!request->service().empty() &&
        request->service() != ::mspddp::planner::v1::TrajectoryPlanner::service_full_name()) {
      reactor->Finish(grpc::Status(grpc::StatusCode::NOT_FOUND, "unknown service"));
      return reactor;
    }
    response->set_status(serving_->load() ? health::HealthCheckResponse::SERVING
                                          : health::HealthCheckResponse::NOT_SERVING);
    reactor->Finish(grpc::Status::OK);
    return reactor;
  }

 private:
  const std::atomic<bool>* const serving_;
};

HealthPort::HealthPort() : service_(std::make_unique<Service>(&serving_)) {}

absl::StatusOr<std::unique_ptr<HealthPort>> HealthPort::Start(const std::string& address) {
  std::unique_ptr<HealthPort> self(new HealthPort());
  grpc::ServerBuilder builder;
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);  // a taken port is an error
  builder.SetOption(std::make_unique<WithoutPlugins>());
  // This service replaces gRPC's default one, which would keep a state of its own.
  builder.SetOption(std::make_unique<grpc::HealthCheckServiceServerBuilderOption>(nullptr));
  builder.AddListeningPort(address, grpc::InsecureServerCredentials(), &self->port_);
  builder.RegisterService(self->service_.get());
  self->server_ = builder.BuildAndStart();
  if (self->server_ == nullptr || self->port_ == 0) {
    return absl::UnavailableError(absl::StrCat("--health_listen: cannot listen on '", address,
                                               "' (address in use or invalid)"));
  }
  return self;
}

void HealthPort::Shutdown() {
  if (server_ == nullptr) return;
  server_->Shutdown(std::chrono::system_clock::now());  // Check never waits: nothing to drain
  server_->Wait();
}

HealthPort::~HealthPort() { Shutdown(); }

}  // namespace mspddp::server
