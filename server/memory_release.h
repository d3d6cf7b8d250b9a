#pragma once

// Gives the heap memory a large solve freed back to the system. glibc keeps freed memory in its
// arenas (one per worker thread) for reuse: after two max-size solves the server's RSS stayed
// at ~1 GB (issue 20), though nothing held it. malloc_trim(0) returns every whole free page of
// every arena (madvise), at a cost that grows with the heap (milliseconds for hundreds of MB),
// so it runs only after solves past a size threshold. It cannot return what is still allocated:
// a workspace a worker keeps between calls has to be shrunk first.
//
// Where it belongs: on the worker's thread, after a solve's workspace and result buffers are
// freed (WorkerPool, once the job's solve has returned and the call took its result), with the
// solve's total steps.

#include <cstdint>

namespace mspddp::server {

// Solves of at least this many steps (x segments) trim: about 64 MiB at 0.32 KiB a step
// (docs/security.md), where the trim's milliseconds are small against the solve's seconds.
inline constexpr int64_t kReleaseAfterSteps = 200000;

struct MemoryRelease {
  bool trimmed = false;                             // malloc_trim ran
  int64_t resident_before = 0, resident_after = 0;  // bytes (/proc/self/statm); 0 if unread
};

// Trims when total_steps >= threshold_steps; resident sizes are read only then. Never in a
// sanitized build (its allocator is not glibc's: nothing to trim, and malloc_trim crashes there).
MemoryRelease ReleaseFreedMemory(int64_t total_steps, int64_t threshold_steps = kReleaseAfterSteps);

// This process's resident set size from /proc/self/statm (what the kernel counts, not what the
// allocator thinks it holds); 0 if unreadable.
int64_t ResidentBytes();

}  // namespace mspddp::server
