#pragma once

namespace mspddp::bench {

// Heap allocations made by this process so far. The bench binary that links alloc_counter.cc
// replaces malloc (so Eigen's allocations are seen) and the global operator new/delete.
long long HeapAllocations();

}  // namespace mspddp::bench
