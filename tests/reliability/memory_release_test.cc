// Row "2 valid max-size requests at once, read normally: RSS stays ~0.9-1.1 GB after they end"
// (issue 20). The allocator's part: memory freed on a worker thread stays resident in glibc's
// arena until ReleaseFreedMemory (server/memory_release.h) trims it (~200 MB in blocks of the
// size a solver's per-step buffers come in, on one thread). The server's part: after two large
// plans at once the real mspddp-server's resident size comes back down. Measured as the kernel
// counts it (/proc/PID/statm), not by the allocator's own numbers.

#include "server/memory_release.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "tests/reliability/reliability_util.h"
#include "tests/support/server_process.h"
#include "tests/support/server_util.h"

namespace mspddp::server {
namespace {

constexpr int64_t kMiB = 1 << 20;

TEST(MemoryReleaseTest, AfterALargeSolveTheFreedHeapGoesBackToTheSystem) {
#ifdef MSPDDP_SANITIZED
  GTEST_SKIP() << "the sanitizers' allocators replace glibc's arenas: nothing for malloc_trim";
#endif
  const int64_t baseline = ResidentBytes();
  ASSERT_GT(baseline, 0);
  int64_t after_free = 0;
  MemoryRelease small, large;
  // A thread of its own, as a worker: its allocations come from an arena of its own, which glibc
  // does not shrink below the last block in use.
  std::thread worker([&] {
    constexpr size_t kBlocks = 100000, kBlockBytes = 2048;  // ~200 MB
    std::vector<char*> blocks;
    blocks.reserve(kBlocks);
    for (size_t i = 0; i < kBlocks; ++i) {
      char* block = static_cast<char*>(std::malloc(kBlockBytes));
      ASSERT_NE(block, nullptr);
      std::memset(block, static_cast<int>(i), kBlockBytes);  // resident
      blocks.push_back(block);
    }
    char* pin = static_cast<char*>(std::malloc(kBlockBytes));  // in use after the solve
    std::memset(pin, 1, kBlockBytes);
    for (char* block : blocks) std::free(block);
    after_free = ResidentBytes();
    small = ReleaseFreedMemory(kReleaseAfterSteps - 1);  // below the threshold: no trim
    large = ReleaseFreedMemory(kReleaseAfterSteps);
    std::free(pin);
  });
  worker.join();
  std::cout << "RSS " << baseline / kMiB << " MiB, after freeing ~200 MB " << after_free / kMiB
            << " MiB, after the trim " << large.resident_after / kMiB << " MiB\n";
  EXPECT_FALSE(small.trimmed);
  // The premise: freed but resident (glibc keeps it for reuse).
  EXPECT_GT(after_free - baseline, 100 * kMiB);
  ASSERT_TRUE(large.trimmed);
  EXPECT_LT(large.resident_after - baseline, 50 * kMiB)
      << "before the trim " << large.resident_before / kMiB << " MiB";
}

// Every build may call it (a large plan's worker does): it trims only where glibc's allocator is
// the one in use. Under ASan the trim walked arenas ASan never set up, and crashed the server.
TEST(MemoryReleaseTest, TrimsOnlyWhereGlibcAllocates) {
  const MemoryRelease release = ReleaseFreedMemory(kReleaseAfterSteps);
#ifdef MSPDDP_SANITIZED
  EXPECT_FALSE(release.trimmed);
#else
  EXPECT_TRUE(release.trimmed);
  EXPECT_GT(release.resident_after, 0);
#endif
  EXPECT_FALSE(ReleaseFreedMemory(kReleaseAfterSteps - 1).trimmed);
}

// Resident bytes of process `pid` (/proc/PID/statm), and its peak (VmHWM in /proc/PID/status).
int64_t ResidentBytesOf(int pid) {
  std::ifstream statm("/proc/" + std::to_string(pid) + "/statm");
  int64_t size_pages = 0, resident_pages = 0;
  if (!(statm >> size_pages >> resident_pages)) return 0;
  return resident_pages * sysconf(_SC_PAGESIZE);
}
int64_t PeakResidentBytesOf(int pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  int64_t kib = 0;
  while (status >> key) {
    if (key == "VmHWM:" && status >> kib) return kib * 1024;
  }
  return 0;
}

TEST(MemoryReleaseTest, AfterTwoLargePlansAtOnceTheServerGivesTheirMemoryBack) {
#ifdef MSPDDP_SANITIZED
  GTEST_SKIP() << "the sanitizers' allocators replace glibc's arenas: nothing for malloc_trim";
#endif
  std::string log;
  std::optional<testing_util::ServerProcess> server =
      testing_util::ServerProcess::Start(MSPDDP_SERVER_BIN, {"--workers=2"}, &log);
  ASSERT_TRUE(server) << log;
  auto channel = testing::LoopbackChannel(server->port());
  auto stub = planner::v1::TrajectoryPlanner::NewStub(channel);
  ASSERT_TRUE(reliability::WaitReachable(stub.get()));
  // A small plan on each worker first: what every server holds after its first calls.
  for (int i = 0; i < 2; ++i) {
    ASSERT_TRUE(testing::Plan(stub.get(), testing::Scenario2Request()).status.ok());
  }
  const int64_t baseline = ResidentBytesOf(server->pid());
  ASSERT_GT(baseline, 0);
  // Two plans of 3 x 100 000 steps with their whole trajectories, at once, read normally.
  planner::v1::PlanRequest large = testing::Scenario2Request();
  large.mutable_options()->set_steps_per_segment(100000);
  std::vector<std::thread> clients;
  testing::CallOutcome outcomes[2];  // one per thread
  for (int i = 0; i < 2; ++i) {
    clients.emplace_back([&, i] { outcomes[i] = testing::Plan(stub.get(), large); });
  }
  for (auto& client : clients) client.join();
  for (const testing::CallOutcome& outcome : outcomes) {
    ASSERT_TRUE(outcome.status.ok()) << outcome.status.error_message();
    ASSERT_NE(outcome.result(), nullptr);
    EXPECT_GT(outcome.result()->trajectory_size(), 300000);
  }
  ASSERT_TRUE(reliability::WaitIdle(stub.get()));
  const int64_t peak = PeakResidentBytesOf(server->pid());
  // The premise: the two plans took hundreds of MB (0.32 KiB a step each, docs/security.md).
  ASSERT_GT(peak - baseline, 120 * kMiB);
  // The trims run as each call ends (its worker's and its result's): poll, bounded (5 s).
  int64_t after = ResidentBytesOf(server->pid());
  for (int i = 0; i < 250 && after - baseline >= 40 * kMiB; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    after = ResidentBytesOf(server->pid());
  }
  std::cout << "server RSS " << baseline / kMiB << " MiB, peak " << peak / kMiB
            << " MiB, after the plans " << after / kMiB << " MiB\n";
  EXPECT_LT(after - baseline, 40 * kMiB) << "peak " << peak / kMiB << " MiB";
  EXPECT_EQ(server->Stop(SIGTERM), 0) << server->log();
}

}  // namespace
}  // namespace mspddp::server
