#include "server/memory_budget.h"

namespace mspddp::server {

int64_t EstimatePlanBytes(int64_t total_steps, int64_t result_points) {
  return total_steps * kSolverBytesPerStep + result_points * kResultBytesPerPoint;
}

bool MemoryBudget::TryReserve(int64_t bytes) {
  int64_t used = used_bytes_.load(std::memory_order_relaxed);
  do {
    if (budget_bytes_ > 0 && used + bytes > budget_bytes_) return false;
  } while (!used_bytes_.compare_exchange_weak(used, used + bytes, std::memory_order_relaxed));
  return true;
}

}  // namespace mspddp::server
