// Three PlannerServers on loopback ports behind one client channel with round_robin: the calls
// spread over every instance (the Kubernetes headless-Service setup, with a static address list
// instead of DNS). Also shows the contrast: pick_first sends every call to one instance.
#include <grpcpp/grpcpp.h>

#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "gtest/gtest.h"
#include "mspddp/planner/v1/planner.grpc.pb.h"
#include "server/planner_server.h"

namespace mspddp {
namespace {

using planner::v1::TrajectoryPlanner;

constexpr int kInstances = 3;
constexpr int kWarmupCalls = 30;  // bounded: unary calls, each with a 10 s deadline
constexpr int kCalls = 30;

class RoundRobinTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (int i = 0; i < kInstances; ++i) {
      server::ServerConfig config;
      config.listen_address = "127.0.0.1:0";
      config.workers = 1;
      config.instance_id = absl::StrCat("pod-", i);
      auto started = server::PlannerServer::Start(config);
      ASSERT_TRUE(started.ok()) << started.status();
      servers_.push_back(std::move(*started));
    }
  }
  void TearDown() override {
    for (auto& s : servers_) s->Shutdown();
  }

  std::string StaticTarget() const {
    std::vector<std::string> addresses;
    for (const auto& s : servers_) addresses.push_back(absl::StrCat("127.0.0.1:", s->port()));
    return "ipv4:" + absl::StrJoin(addresses, ",");
  }

  static std::string InstanceOf(TrajectoryPlanner::Stub* stub) {
    grpc::ClientContext context;
    context.set_wait_for_ready(true);  // the policy connects to the backends in the background
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    planner::v1::ServerInfo info;
    const grpc::Status status =
        stub->GetServerInfo(&context, planner::v1::GetServerInfoRequest(), &info);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return status.ok() ? info.instance_id() : "(failed)";
  }

  // Instance id -> number of GetServerInfo calls it answered, counted after a warm-up that lets
  // every backend connection come up (bounded: at most kWarmupCalls calls).
  std::map<std::string, int> CallsPerInstance(const std::string& service_config) {
    grpc::ChannelArguments args;
    args.SetServiceConfigJSON(service_config);
    auto channel =
        grpc::CreateCustomChannel(StaticTarget(), grpc::InsecureChannelCredentials(), args);
    auto stub = TrajectoryPlanner::NewStub(channel);
    std::map<std::string, int> warmup;
    for (int i = 0; i < kWarmupCalls && warmup.size() < kInstances; ++i)
      ++warmup[InstanceOf(stub.get())];
    std::map<std::string, int> counts;
    for (int i = 0; i < kCalls; ++i) ++counts[InstanceOf(stub.get())];
    return counts;
  }

  std::vector<std::unique_ptr<server::PlannerServer>> servers_;
};

TEST_F(RoundRobinTest, RoundRobinSpreadsCallsOverEveryInstance) {
  const std::map<std::string, int> counts =
      CallsPerInstance(R"({"loadBalancingPolicy":"round_robin"})");
  ASSERT_EQ(counts.size(), static_cast<size_t>(kInstances))
      << "instances reached: " << counts.size();
  int total = 0;
  for (const auto& [id, n] : counts) {
    std::cout << id << ": " << n << " calls\n";
    // Once every backend is ready, round_robin cycles through them: 10 calls each (1 of slack
    // for a connection that flaps).
    EXPECT_GE(n, kCalls / kInstances - 1) << id << " got " << n << " of " << kCalls;
    total += n;
  }
  EXPECT_EQ(total, kCalls);
}

TEST_F(RoundRobinTest, PickFirstPinsEveryCallToOneInstance) {
  // Why the headless Service + round_robin is needed: without it one connection takes all calls.
  const std::map<std::string, int> counts =
      CallsPerInstance(R"({"loadBalancingPolicy":"pick_first"})");
  ASSERT_EQ(counts.size(), 1u);
  EXPECT_EQ(counts.begin()->second, kCalls);
}

}  // namespace
}  // namespace mspddp
