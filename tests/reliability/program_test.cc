// What the mspddp-server program does at its edges (issue 20), on the real binary over loopback:
// SIGHUP drains like SIGTERM; a drain with a client that stopped reading ends soon after the
// grace; reflection is off unless asked for; the soft limit on open files is raised, and once
// gRPC stops accepting connections (descriptors ran out) the server drains and exits 3 for its
// supervisor to restart it; one connection holds at most --max_concurrent_streams calls; a
// compressed request is refused before it is inflated.

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <functional>
#include <iostream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "grpc/health/v1/health.grpc.pb.h"
#include "grpcpp/generic/generic_stub.h"
#include "grpcpp/grpcpp.h"
#include "tests/reliability/reliability_util.h"
#include "tests/support/process_util.h"
#include "tests/support/server_process.h"
#include "tests/support/server_util.h"

namespace mspddp::reliability {
namespace {

using server::testing::CallOutcome;
using server::testing::StreamingCall;
using testing_util::ServerProcess;

std::optional<ServerProcess> StartServer(const std::vector<std::string>& flags,
                                         const std::string& binary = MSPDDP_SERVER_BIN) {
  std::string log;
  std::optional<ServerProcess> server = ServerProcess::Start(binary, flags, &log);
  EXPECT_TRUE(server.has_value()) << log;
  return server;
}

// A channel of its own (its own connection: no subchannel shared with another channel).
std::shared_ptr<grpc::Channel> OwnChannel(int port, grpc::ChannelArguments args = {}) {
  args.SetMaxReceiveMessageSize(-1);
  args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
  return grpc::CreateCustomChannel("127.0.0.1:" + std::to_string(port),
                                   grpc::InsecureChannelCredentials(), args);
}

bool LogHas(const ServerProcess& server, const std::string& text) {
  return server.log().find(text) != std::string::npos;
}

// Polls the log (bounded: `tries` looks 20 ms apart) until it holds `text`.
bool WaitForLog(const ServerProcess& server, const std::string& text, int tries = 1500) {
  for (int i = 0; i < tries; ++i) {
    if (LogHas(server, text)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

// mspddp-server run by prlimit with the open-file limits soft:hard, as a program ServerProcess
// can start (it puts its flags after the program's name).
std::string UnderFileLimit(int soft, int hard) {
  const std::string path = testing_util::UniqueTempPath(".sh");
  std::ofstream(path) << "#!/bin/sh\nexec prlimit --nofile=" << soft << ":" << hard << " "
                      << MSPDDP_SERVER_BIN << " \"$@\"\n";
  chmod(path.c_str(), 0755);
  return path;
}

// A TCP connection to 127.0.0.1:port that sends nothing; -1 if it cannot be made.
int SilentConnection(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return -1;
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = htons(static_cast<uint16_t>(port));
  if (connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

grpc::Status HealthCheck(const std::shared_ptr<grpc::Channel>& channel, double timeout_s) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() +
                       std::chrono::milliseconds(static_cast<int>(timeout_s * 1000)));
  grpc::health::v1::HealthCheckResponse response;
  const grpc::Status status = grpc::health::v1::Health::NewStub(channel)->Check(
      &context, grpc::health::v1::HealthCheckRequest(), &response);
  if (status.ok() && response.status() != grpc::health::v1::HealthCheckResponse::SERVING) {
    return grpc::Status(grpc::StatusCode::UNAVAILABLE, "NOT_SERVING");
  }
  return status;
}

// The flags of these rows refuse values that would disable what they bound, naming the flag.
TEST(ProgramTest, BadValuesOfTheseFlagsAreRefusedNamingTheFlag) {
  for (const std::string arg : {"--max_concurrent_streams=0", "--accept_check_s=-1",
                                "--accept_check_s=1e9", "--max_send_s=-1", "--max_send_s=nan"}) {
    const testing_util::ProcessResult run = testing_util::RunProcess(
        {MSPDDP_SERVER_BIN, "--listen=127.0.0.1:0", "--workers=1", arg}, 60);
    EXPECT_EQ(run.exit_code, 1) << arg << ": " << run.out << run.err;
    const std::string flag = arg.substr(0, arg.find('='));
    EXPECT_NE((run.out + run.err).find(flag), std::string::npos)
        << arg << ": " << run.out << run.err;
  }
}

// Row "SIGHUP: exits at once with no drain". A call that needs far more than the grace is in
// flight: SIGHUP drains as SIGTERM does (the call ends CANCELLED at the grace, exit 0). Before,
// the signal's default action killed the process (no exit code) and the call ended UNAVAILABLE.
TEST(ProgramTest, SighupDrainsLikeSigterm) {
  std::optional<ServerProcess> server = StartServer({"--workers=1", "--grace=1"});
  ASSERT_TRUE(server);
  auto stub = pb::TrajectoryPlanner::NewStub(OwnChannel(server->port()));
  ASSERT_TRUE(WaitReachable(stub.get()));
  StreamingCall call(stub.get(), FarWaypointRequest(/*steps=*/90000), std::chrono::seconds(300));
  ASSERT_TRUE(call.WaitForProgress()) << server->log();
  ASSERT_TRUE(server->Signal(SIGHUP));
  const CallOutcome outcome = call.Finish();
  EXPECT_EQ(server->Wait(/*timeout_s=*/120), 0) << server->log();
  EXPECT_EQ(outcome.status.error_code(), grpc::StatusCode::CANCELLED)
      << outcome.status.error_message();
  EXPECT_TRUE(LogHas(*server, "shutting down: draining")) << server->log();
  EXPECT_TRUE(LogHas(*server, "shut down\"")) << server->log();
}

// Row "a drain with one stalled reader: exit after 16 s at --grace=1, 45 s at --grace=30". The
// backstop was 15 s past the grace whatever held the drain; a call whose client does not read
// its result has no solve left to stop, and only closing its connection ends it. Now such calls
// are closed once no solve has been left for DrainPolicy::kUnread (1 s) past the grace. The
// bound allowed, 12 s, is far above the ~2.5 s it takes and below the 16 s it took.
TEST(ProgramTest, ADrainWithAClientThatStoppedReadingEndsSoonAfterTheGrace) {
  std::optional<ServerProcess> server = StartServer({"--workers=1", "--grace=1"});
  ASSERT_TRUE(server);
  auto stub = pb::TrajectoryPlanner::NewStub(OwnChannel(server->port()));
  ASSERT_TRUE(WaitReachable(stub.get()));
  // Some 180 000 trajectory points (about 10 MB, not scaled down under sanitizers: the result must
  // outgrow the HTTP/2 windows) in two iterations, so that the solve is short everywhere.
  pb::PlanRequest request = server::testing::Scenario2Request();
  request.mutable_options()->set_steps_per_segment(60000);
  request.mutable_options()->set_max_iterations(2);
  grpc::ClientContext stalled_context;
  stalled_context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(300));
  std::unique_ptr<grpc::ClientReader<pb::PlanEvent>> stalled =
      stub->PlanTrajectory(&stalled_context, request);  // sent; never read
  ASSERT_TRUE(WaitRunning(stub.get(), 1));
  ASSERT_TRUE(WaitIdle(stub.get(), /*tries=*/9000)) << "the solve did not end";

  const auto signalled = std::chrono::steady_clock::now();
  ASSERT_TRUE(server->Signal(SIGTERM));
  const int exit_code = server->Wait(/*timeout_s=*/120);
  const double exit_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - signalled).count();
  EXPECT_EQ(exit_code, 0) << server->log();
  EXPECT_LT(exit_s, 12.0) << server->log();
  std::cout << "exit " << exit_s << " s after SIGTERM at --grace=1 with a client not reading\n";
  EXPECT_TRUE(LogHas(*server, "their clients do not read their results")) << server->log();
  stalled_context.TryCancel();
  pb::PlanEvent event;
  while (stalled->Read(&event)) {
  }
  stalled->Finish();
}

// Row "the reflection service, 1 000 requests on one stream: answer n is n x 2.8 KB". Debian's
// gRPC 1.51 reflection service never clears its answer between requests on a stream; it is off
// unless --reflection turns it on (docs/security.md). Asked over the wire as ByteBuffers (the
// reflection protos are not installed): ServerReflectionRequest{list_services: ""}.
grpc::Status ListServices(const std::shared_ptr<grpc::Channel>& channel, std::string* answer) {
  const grpc::internal::RpcMethod method(
      "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo",
      grpc::internal::RpcMethod::BIDI_STREAMING);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  std::unique_ptr<grpc::ClientReaderWriter<grpc::ByteBuffer, grpc::ByteBuffer>> stream(
      grpc::internal::ClientReaderWriterFactory<grpc::ByteBuffer, grpc::ByteBuffer>::Create(
          channel.get(), method, &context));
  grpc::Slice slice(std::string("\x3a\x00", 2));  // field 7 (list_services), length 0
  grpc::ByteBuffer request(&slice, 1);
  stream->Write(request);
  stream->WritesDone();
  for (grpc::ByteBuffer response; stream->Read(&response);) {
    std::vector<grpc::Slice> slices;
    if (response.Dump(&slices).ok()) {
      for (const grpc::Slice& s : slices) answer->append(s.begin(), s.end());
    }
  }
  return stream->Finish();
}

TEST(ProgramTest, ReflectionIsOffUnlessItsFlagTurnsItOn) {
  {
    std::optional<ServerProcess> server = StartServer({"--workers=1"});
    ASSERT_TRUE(server);
    EXPECT_EQ(server->startup().value("reflection", true), false) << server->startup();
    std::string answer;
    EXPECT_EQ(ListServices(OwnChannel(server->port()), &answer).error_code(),
              grpc::StatusCode::UNIMPLEMENTED);
    EXPECT_EQ(server->Stop(SIGTERM), 0) << server->log();
  }
  std::optional<ServerProcess> server = StartServer({"--workers=1", "--reflection"});
  ASSERT_TRUE(server);
  EXPECT_EQ(server->startup().value("reflection", false), true) << server->startup();
  std::string answer;
  const grpc::Status status = ListServices(OwnChannel(server->port()), &answer);
  EXPECT_TRUE(status.ok()) << status.error_message();
  EXPECT_NE(answer.find(pb::TrajectoryPlanner::service_full_name()), std::string::npos);
  EXPECT_EQ(server->Stop(SIGTERM), 0) << server->log();
}

// Row "file-descriptor exhaustion", first half: the soft limit is raised to the hard one at
// start, and said so.
TEST(ProgramTest, RaisesTheSoftOpenFileLimitToTheHardOne) {
  std::optional<ServerProcess> server =
      StartServer({"--workers=1"}, UnderFileLimit(/*soft=*/256, /*hard=*/512));
  ASSERT_TRUE(server);
  EXPECT_EQ(server->startup().value("max_open_files", 0), 512) << server->startup();
  EXPECT_TRUE(LogHas(*server, "from 256 to 512")) << server->log();
  EXPECT_EQ(server->Stop(SIGTERM), 0) << server->log();
}

// Row "1 100 silent TCP connections to a server with 1 024 file descriptors, then closed: the
// server never accepts a connection again". Here 64 descriptors and 100 connections: gRPC 1.51
// logs "Failed accept4: Too many open files" and its listener is dead for good, closed
// connections or not. A new connection (as Kubernetes' gRPC probe opens one per probe) is never
// answered; the server notices (--accept_check_s), reads NOT_SERVING, drains and exits 3, for
// its supervisor to restart it. Before, it stayed up, deaf, for ever (the Wait below timed out).
TEST(ProgramTest, WhenGrpcStopsAcceptingTheServerDrainsAndExitsThree) {
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
  // Under ASan+UBSan the server sometimes dies once descriptors run out: UBSan's vptr check fails
  // in gRPC 1.51's callback code (grpcpp/support/callback_common.h:208,
  // CallbackWithSuccessTag::Run: its ops_ points at memory with no valid vptr, and ASan cannot
  // print it), right after "Failed accept4", before the watchdog runs. Seen in about 1 of 14
  // ASan runs (2026-12-16 and 2026-12-17); not understood yet (docs/security.md row 5). The
  // normal and TSan builds run this test.
  GTEST_SKIP() << "gRPC 1.51 sometimes trips UBSan's vptr check after EMFILE (see the comment)";
#endif
#endif
  std::optional<ServerProcess> server = StartServer(
      {"--workers=1", "--accept_check_s=1", "--grace=5"}, UnderFileLimit(/*soft=*/64, /*hard=*/64));
  ASSERT_TRUE(server);
  auto old_channel = OwnChannel(server->port());
  ASSERT_TRUE(HealthCheck(old_channel, 10).ok());
  std::vector<int> connections;
  for (int i = 0; i < 100; ++i) {
    const int fd = SilentConnection(server->port());
    if (fd >= 0) connections.push_back(fd);
  }
  EXPECT_EQ(connections.size(), 100u);
  EXPECT_TRUE(WaitForLog(*server, "Too many open files")) << server->log();
  for (const int fd : connections) close(fd);

  // A probe on a new connection fails: unanswered while the server is deaf, refused once it
  // has exited.
  EXPECT_FALSE(HealthCheck(OwnChannel(server->port()), 3).ok());
  EXPECT_EQ(server->Wait(/*timeout_s=*/60), 3) << server->log();
  EXPECT_TRUE(LogHas(*server, "stopped accepting connections")) << server->log();
}

// Row "one HTTP/2 connection opens 200 streams with a zero flow-control window". A connection
// may have --max_concurrent_streams calls open at once: with 2, a third call on the same
// connection waits in the client (here until its deadline) and never reaches the server, while
// a call on another connection is admitted (queued behind the two).
TEST(ProgramTest, OneConnectionHoldsAtMostMaxConcurrentStreamsCalls) {
  std::optional<ServerProcess> server =
      StartServer({"--workers=2", "--max_queue=4", "--max_concurrent_streams=2"});
  ASSERT_TRUE(server);
  EXPECT_EQ(server->startup().value("max_concurrent_streams", 0), 2) << server->startup();
  auto first = pb::TrajectoryPlanner::NewStub(OwnChannel(server->port()));
  auto second = pb::TrajectoryPlanner::NewStub(OwnChannel(server->port()));
  ASSERT_TRUE(WaitReachable(second.get()));
  const pb::PlanRequest long_solve = FarWaypointRequest(/*steps=*/90000);
  StreamingCall a(first.get(), long_solve), b(first.get(), long_solve);
  ASSERT_TRUE(a.WaitForProgress());
  ASSERT_TRUE(b.WaitForProgress());
  const CallOutcome third =
      server::testing::Plan(first.get(), long_solve, std::chrono::milliseconds(2000));
  EXPECT_EQ(third.status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  EXPECT_TRUE(third.events.empty());
  StreamingCall other(second.get(), long_solve);
  EXPECT_TRUE(server::testing::WaitForQueued(second.get(), 1));
  const std::optional<pb::ServerInfo> info = FetchInfo(second.get());
  ASSERT_TRUE(info);
  EXPECT_EQ(info->running_calls(), 2u);
  EXPECT_EQ(info->queued_calls(), 1u);  // `other` only: the third never arrived
  a.Cancel();
  b.Cancel();
  other.Cancel();
  a.Finish();
  b.Finish();
  other.Finish();
  EXPECT_EQ(server->Stop(SIGTERM), 0) << server->log();
}

// The peak resident size of process `pid` (VmHWM), 0 if unreadable.
int64_t PeakResidentBytes(int pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stoll(line.substr(6)) * 1024;  // in kB
  }
  return 0;
}

// Row "a gzip request of ~1 MB on the wire that inflates to 200 MB: refused only after
// inflating". No request compression is accepted: a gzip request ends UNIMPLEMENTED when its
// headers arrive, before its message is read, and the server's peak memory does not grow by
// what the request would inflate to (64 MiB of zeros here, some 64 KB on the wire). Before, it
// ended RESOURCE_EXHAUSTED once inflated. An uncompressed request is served as ever.
TEST(ProgramTest, CompressedRequestsAreRefusedBeforeTheyAreInflated) {
  std::optional<ServerProcess> server = StartServer({"--workers=1"});
  ASSERT_TRUE(server);
  ASSERT_GT(server->pid(), 0);
  auto plain = pb::TrajectoryPlanner::NewStub(OwnChannel(server->port()));
  const CallOutcome warm = server::testing::Plan(plain.get(), server::testing::Scenario2Request());
  EXPECT_TRUE(warm.status.ok()) << warm.status.error_message();
  const int64_t peak_before = PeakResidentBytes(server->pid());
  EXPECT_EQ(server->startup().value("request_compression", true), false) << server->startup();
  grpc::ChannelArguments gzip;
  gzip.SetCompressionAlgorithm(GRPC_COMPRESS_GZIP);
  auto compressing = pb::TrajectoryPlanner::NewStub(OwnChannel(server->port(), gzip));
  pb::PlanRequest bomb = server::testing::Scenario2Request();
  bomb.set_request_id(std::string(64 << 20, '0'));
  const CallOutcome refused = server::testing::Plan(compressing.get(), bomb);
  EXPECT_EQ(refused.status.error_code(), grpc::StatusCode::UNIMPLEMENTED)
      << refused.status.error_message();
  EXPECT_NE(refused.status.error_message().find("ompression"), std::string::npos)
      << refused.status.error_message();
  const CallOutcome small =
      server::testing::Plan(compressing.get(), server::testing::Scenario2Request());
  EXPECT_EQ(small.status.error_code(), grpc::StatusCode::UNIMPLEMENTED);
  const int64_t peak_growth = PeakResidentBytes(server->pid()) - peak_before;
  std::cout << "server peak RSS growth for a 64 MiB gzip bomb: " << (peak_growth >> 10) << " KiB\n";
  EXPECT_LT(peak_growth, int64_t{32} << 20) << "the server's peak RSS grew by " << peak_growth;

  const CallOutcome served =
      server::testing::Plan(plain.get(), server::testing::Scenario2Request());
  EXPECT_TRUE(served.status.ok()) << served.status.error_message();
  EXPECT_EQ(server->Stop(SIGTERM), 0) << server->log();
}

}  // namespace
}  // namespace mspddp::reliability
