// Row "2 valid max-size requests at once, read normally: RSS stays ~0.9-1.1 GB after they end"
// (issue 20), the allocator's part: memory freed on a worker thread stays resident in glibc's
// arena until ReleaseFreedMemory (server/memory_release.h) trims it. Measured as the kernel
// counts it (/proc/self/statm), not by the allocator's own numbers. Only ~200 MB, in blocks of
// the size a solver's per-step buffers come in, on one thread.

#include "server/memory_release.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <iostream>
#include <thread>
#include <vector>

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

}  // namespace
}  // namespace mspddp::server
