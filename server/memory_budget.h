#pragma once

// A server-wide budget of the memory its calls hold (--memory_budget_mb): each call's estimate is
// reserved when it is admitted and given back when the call is over, its result sent or dropped;
// a call that would exceed the budget is refused (RESOURCE_EXHAUSTED) before it is queued.

#include <atomic>
#include <cstdint>

namespace mspddp::server {

// What one plan holds on the server, from the measurement in docs/security.md (about 0.32 KiB a
// step with its full trajectory): the solver's iterates, gains and result per step, and the
// result message per trajectory point it carries (in memory and serialised).
inline constexpr int64_t kSolverBytesPerStep = 224;
inline constexpr int64_t kResultBytesPerPoint = 112;
// A geographic request's points carry 4 doubles more (latitude, longitude, altitude, course): 32
// bytes in memory and 36 serialised (45 KB instead of 25 KB for scenario 2's trajectory).
inline constexpr int64_t kGeoResultExtraBytesPerPoint = 68;
// A warm start, per step: its control in the mission (8 bytes) and, returned, in the result's
// message and serialised (8 + 8).
inline constexpr int64_t kWarmStartBytesPerStep = 8;
inline constexpr int64_t kReturnedWarmStartBytesPerStep = 16;

int64_t EstimatePlanBytes(int64_t total_steps, int64_t result_points);

class MemoryBudget {
 public:
  explicit MemoryBudget(int64_t budget_bytes) : budget_bytes_(budget_bytes) {}

  // Reserves `bytes` when they fit the budget with what the calls in flight hold (always when
  // the budget is 0: unlimited).
  bool TryReserve(int64_t bytes);
  void Release(int64_t bytes) { used_bytes_.fetch_sub(bytes, std::memory_order_relaxed); }

  int64_t budget_bytes() const { return budget_bytes_; }
  int64_t used_bytes() const { return used_bytes_.load(std::memory_order_relaxed); }

 private:
  const int64_t budget_bytes_;
  std::atomic<int64_t> used_bytes_{0};
};

}  // namespace mspddp::server
