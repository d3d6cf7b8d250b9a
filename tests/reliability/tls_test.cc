// TLS and mutual TLS with certificates made by openssl at test time: the server's ServerConfig
// fields and flags, the client's channel (client/rpc) and flags, over loopback.

#include <gtest/gtest.h>
#include <signal.h>

#include <fstream>
#include <thread>

#include "client/rpc.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "server/planner_server.h"
#include "tests/reliability/reliability_util.h"
#include "tests/support/process_util.h"
#include "tests/support/server_process.h"
#include "tests/support/server_util.h"

namespace mspddp::reliability {
namespace {

using client::ClientTls;
using server::ServerConfig;

ClientTls Tls(const std::string& ca, const std::string& cert = "", const std::string& key = "",
              const std::string& server_name = "") {
  ClientTls tls;
  tls.ca_file = ca;
  tls.cert_file = cert;
  tls.key_file = key;
  tls.server_name = server_name;
  return tls;
}

class TlsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string log;
    std::optional<TestCerts> made = MakeTestCerts(&log);
    ASSERT_TRUE(made.has_value()) << "openssl failed:\n" << log;
    certs_ = new TestCerts(*made);
  }
  static void TearDownTestSuite() {
    delete certs_;
    certs_ = nullptr;
  }

  // A loopback server with TLS; mutual TLS when `require_client_cert`.
  std::unique_ptr<server::PlannerServer> TlsServer(bool require_client_cert) {
    ServerConfig config;
    config.listen_address = "127.0.0.1:0";
    config.workers = 1;
    config.tls_cert_file = certs_->server_cert;
    config.tls_key_file = certs_->server_key;
    if (require_client_cert) config.tls_client_ca_file = certs_->ca_cert;
    absl::StatusOr<std::unique_ptr<server::PlannerServer>> server =
        server::PlannerServer::Start(config);
    EXPECT_TRUE(server.ok()) << server.status();
    return server.ok() ? std::move(*server) : nullptr;
  }

  // Scenario 2 through the client library's channel; the gRPC status code of the call.
  static grpc::StatusCode PlanCode(const std::string& target, const ClientTls& tls) {
    absl::StatusOr<std::shared_ptr<grpc::Channel>> channel = client::MakeChannel(target, tls);
    EXPECT_TRUE(channel.ok()) << channel.status();
    if (!channel.ok()) return grpc::StatusCode::UNKNOWN;
    absl::StatusOr<client::PlanRun> run =
        client::RunPlan(*channel, server::testing::Scenario2Request(), 60.0, nullptr);
    if (run.ok()) {
      EXPECT_EQ(run->result.status(), pb::PLAN_STATUS_CONVERGED);
      return grpc::StatusCode::OK;
    }
    return static_cast<grpc::StatusCode>(run.status().code());
  }

  static std::string Target(const server::PlannerServer& s) {
    return "127.0.0.1:" + std::to_string(s.port());
  }
  static ClientTls TrustingClient() { return Tls(certs_->ca_cert); }
  static ClientTls MutualClient() {
    return Tls(certs_->ca_cert, certs_->client_cert, certs_->client_key);
  }

  static TestCerts* certs_;
};
TestCerts* TlsTest::certs_ = nullptr;

TEST_F(TlsTest, PlanOverTlsWorksWithTheCaByIpAndByName) {
  auto server = TlsServer(/*require_client_cert=*/false);
  ASSERT_NE(server, nullptr);
  EXPECT_EQ(PlanCode(Target(*server), TrustingClient()), grpc::StatusCode::OK);
  EXPECT_EQ(PlanCode("localhost:" + std::to_string(server->port()), TrustingClient()),
            grpc::StatusCode::OK);
  // A client certificate the server does not ask for does no harm.
  EXPECT_EQ(PlanCode(Target(*server), MutualClient()), grpc::StatusCode::OK);
}

TEST_F(TlsTest, TlsServerRefusesPlaintextAndClientsRefuseAWrongCaOrName) {
  auto server = TlsServer(/*require_client_cert=*/false);
  ASSERT_NE(server, nullptr);
  EXPECT_EQ(PlanCode(Target(*server), ClientTls{}), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(PlanCode(Target(*server), Tls(certs_->rogue_ca_cert)), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(PlanCode(Target(*server), Tls(certs_->ca_cert, "", "", "planner.example.com")),
            grpc::StatusCode::UNAVAILABLE);
}

TEST_F(TlsTest, MutualTlsServesAClientWithAValidCertificate) {
  auto server = TlsServer(/*require_client_cert=*/true);
  ASSERT_NE(server, nullptr);
  EXPECT_EQ(PlanCode(Target(*server), MutualClient()), grpc::StatusCode::OK);
}

TEST_F(TlsTest, MutualTlsRefusesClientsWithoutAValidCertificate) {
  auto server = TlsServer(/*require_client_cert=*/true);
  ASSERT_NE(server, nullptr);
  EXPECT_EQ(PlanCode(Target(*server), TrustingClient()), grpc::StatusCode::UNAVAILABLE);
  const ClientTls rogue = Tls(certs_->ca_cert, certs_->rogue_client_cert, certs_->rogue_client_key);
  EXPECT_EQ(PlanCode(Target(*server), rogue), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(PlanCode(Target(*server), ClientTls{}), grpc::StatusCode::UNAVAILABLE);
  // Still serving the clients it should.
  EXPECT_EQ(PlanCode(Target(*server), MutualClient()), grpc::StatusCode::OK);
}

TEST_F(TlsTest, BadServerTlsConfigIsRefusedNamingTheField) {
  const std::string not_pem = testing_util::UniqueTempPath(".txt");
  std::ofstream(not_pem) << "not a certificate\n";
  struct Bad {
    ServerConfig config;
    std::string field;
  };
  ServerConfig base;
  base.listen_address = "127.0.0.1:0";
  base.workers = 1;
  std::vector<Bad> cases;
  auto add = [&](const std::string& cert, const std::string& key, const std::string& ca,
                 const std::string& field) {
    ServerConfig c = base;
    c.tls_cert_file = cert;
    c.tls_key_file = key;
    c.tls_client_ca_file = ca;
    cases.push_back({c, field});
  };
  add(certs_->server_cert, "", "", "tls_key_file");
  add("", certs_->server_key, "", "tls_cert_file");
  add("", "", certs_->ca_cert, "tls_client_ca_file");
  add("/nonexistent/server.pem", certs_->server_key, "", "tls_cert_file");
  add(not_pem, certs_->server_key, "", "tls_cert_file");
  add(certs_->server_cert, not_pem, "", "tls_key_file");
  add(certs_->server_cert, certs_->server_key, "/nonexistent/ca.pem", "tls_client_ca_file");
  for (const Bad& bad : cases) {
    absl::StatusOr<std::unique_ptr<server::PlannerServer>> server =
        server::PlannerServer::Start(bad.config);
    ASSERT_FALSE(server.ok()) << bad.field;
    EXPECT_EQ(server.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(server.status().message().find(bad.field), std::string::npos) << server.status();
  }
}

TEST_F(TlsTest, BadClientTlsFilesAreRefusedNamingTheFlag) {
  struct Bad {
    ClientTls tls;
    std::string flag;
  };
  const std::vector<Bad> cases = {
      {Tls("", certs_->client_cert), "--tls-cert"},
      {Tls("", "", certs_->client_key), "--tls-key"},
      {Tls("/nonexistent/ca.pem"), "--tls-ca"},
      {Tls(certs_->ca_cert, "/nonexistent/c.pem", certs_->client_key), "--tls-cert"},
  };
  for (const Bad& bad : cases) {
    absl::StatusOr<std::shared_ptr<grpc::Channel>> channel =
        client::MakeChannel("127.0.0.1:1", bad.tls);
    ASSERT_FALSE(channel.ok()) << bad.flag;
    EXPECT_EQ(channel.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(channel.status().message().find(bad.flag), std::string::npos) << channel.status();
  }
}

// The programs' flags: mspddp-server --tls-cert/--tls-key/--tls-client-ca and mspddp-client
// --tls-ca/--tls-cert/--tls-key/--tls-server-name.
TEST_F(TlsTest, ServerAndClientProgramsSpeakMutualTls) {
  const int port = testing_util::FreeLoopbackPort();
  ASSERT_GT(port, 0);
  const std::string log = testing_util::UniqueTempPath(".log");
  const int pid = testing_util::SpawnBackground(
      {MSPDDP_SERVER_BIN, "--listen=127.0.0.1:" + std::to_string(port), "--workers=1",
       "--tls-cert=" + certs_->server_cert, "--tls-key=" + certs_->server_key,
       "--tls-client-ca=" + certs_->ca_cert},
      log);
  ASSERT_GT(pid, 0);
  const std::string target = "127.0.0.1:" + std::to_string(port);
  const std::vector<std::string> mutual = {"--tls-ca",          certs_->ca_cert, "--tls-cert",
                                           certs_->client_cert, "--tls-key",     certs_->client_key,
                                           "--tls-server-name", "localhost"};
  auto info = [&](const std::vector<std::string>& tls_flags) {
    std::vector<std::string> argv = {MSPDDP_CLIENT_BIN, "info", "--server", target};
    argv.insert(argv.end(), tls_flags.begin(), tls_flags.end());
    return testing_util::RunProcess(argv, 120);
  };
  testing_util::ProcessResult served;
  for (int i = 0; i < 200; ++i) {  // until the server listens (bounded)
    served = info(mutual);
    if (served.exit_code == 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(served.exit_code, 0) << served.err << testing_util::ReadFile(log);
  const testing_util::ProcessResult no_cert = info({"--tls-ca", certs_->ca_cert});
  EXPECT_EQ(no_cert.exit_code, 4) << no_cert.err;  // unreachable: the handshake is refused
  const testing_util::ProcessResult plaintext = info({});
  EXPECT_EQ(plaintext.exit_code, 4) << plaintext.err;
  const testing_util::ProcessResult half = info({"--tls-cert", certs_->client_cert});
  EXPECT_EQ(half.exit_code, 2) << half.err;  // usage: a certificate without its key
  EXPECT_NE(half.err.find("--tls-"), std::string::npos) << half.err;
  EXPECT_EQ(testing_util::StopProcess(pid, SIGTERM, 120), 0) << testing_util::ReadFile(log);

  // A bad file makes the server refuse to start, naming the flag's field.
  const testing_util::ProcessResult bad = testing_util::RunProcess(
      {MSPDDP_SERVER_BIN, "--listen=127.0.0.1:0", "--tls-cert=" + certs_->server_cert}, 60);
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE((bad.out + bad.err).find("tls_key_file"), std::string::npos) << bad.out << bad.err;
}

// The Kubernetes case: mutual TLS on the main port, probes (which present no certificate) on the
// plaintext --health_listen port, which serves grpc.health.v1 and nothing else. The startup
// line says TLS and mutual TLS are on.
TEST_F(TlsTest, MutualTlsServerServesPlaintextHealthOnItsHealthPortOnly) {
  std::string failed_log;
  std::optional<testing_util::ServerProcess> server = testing_util::ServerProcess::Start(
      MSPDDP_SERVER_BIN,
      {"--workers=1", "--tls_cert=" + certs_->server_cert, "--tls_key=" + certs_->server_key,
       "--tls_client_ca=" + certs_->ca_cert, "--health_listen=127.0.0.1:0"},
      &failed_log);
  ASSERT_TRUE(server) << failed_log;
  EXPECT_EQ(server->startup().value("tls", false), true) << server->startup();
  EXPECT_EQ(server->startup().value("mutual_tls", false), true) << server->startup();
  ASSERT_GT(server->health_port(), 0);
  const std::string main_target = "127.0.0.1:" + std::to_string(server->port());
  EXPECT_EQ(PlanCode(main_target, MutualClient()), grpc::StatusCode::OK);
  EXPECT_EQ(PlanCode(main_target, TrustingClient()), grpc::StatusCode::UNAVAILABLE);

  auto plaintext = grpc::CreateChannel("127.0.0.1:" + std::to_string(server->health_port()),
                                       grpc::InsecureChannelCredentials());
  auto deadline = [] { return std::chrono::system_clock::now() + std::chrono::seconds(10); };
  namespace health = ::grpc::health::v1;
  for (const std::string service : {"", pb::TrajectoryPlanner::service_full_name()}) {
    grpc::ClientContext context;
    context.set_deadline(deadline());
    health::HealthCheckRequest request;
    request.set_service(service);
    health::HealthCheckResponse response;
    const grpc::Status status =
        health::Health::NewStub(plaintext)->Check(&context, request, &response);
    ASSERT_TRUE(status.ok()) << "'" << service << "': " << status.error_message();
    EXPECT_EQ(response.status(), health::HealthCheckResponse::SERVING) << service;
  }
  {
    grpc::ClientContext context;
    context.set_deadline(deadline());
    health::HealthCheckRequest request;
    request.set_service("no.such.Service");
    health::HealthCheckResponse response;
    EXPECT_EQ(health::Health::NewStub(plaintext)->Check(&context, request, &response).error_code(),
              grpc::StatusCode::NOT_FOUND);
  }
  // The planner is not on the plaintext port.
  grpc::ClientContext context;
  context.set_deadline(deadline());
  pb::GetServerInfoRequest info_request;
  pb::ServerInfo info;
  EXPECT_EQ(pb::TrajectoryPlanner::NewStub(plaintext)
                ->GetServerInfo(&context, info_request, &info)
                .error_code(),
            grpc::StatusCode::UNIMPLEMENTED);
  EXPECT_EQ(server->Stop(SIGTERM), 0) << server->log();
}

}  // namespace
}  // namespace mspddp::reliability
