#pragma once

// The PlanTrajectory calls in flight, by their cancel flags: what a shutdown cancels past its
// grace, and what its drain waits on before it closes the connections left idle. A call is
// registered from its construction to its OnDone.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <unordered_set>

namespace mspddp::server {

class CallRegistry {
 public:
  CallRegistry() = default;
  // Destroyed only after the gRPC server has shut down, so every call's OnDone (Unregister) is
  // over; taking the lock orders the last Unregister before the set's destruction for TSan too.
  ~CallRegistry();
  CallRegistry(const CallRegistry&) = delete;
  CallRegistry& operator=(const CallRegistry&) = delete;

  void Register(std::atomic<bool>* cancel);
  void Unregister(std::atomic<bool>* cancel);

  // Stops every call in flight (queued ones when a worker takes them): each ends CANCELLED. For a
  // shutdown past its grace; gRPC's own cancellation at that point reaches clients as UNAVAILABLE.
  void CancelAll();
  bool shutting_down() const { return shutting_down_.load(); }
  // Calls registered now (for the metrics' running_calls gauge).
  int in_flight() const;

  // True once no call has been registered for `quiet` on end (each has reached OnDone, none
  // came); false if calls are still in flight at `deadline`.
  bool WaitForQuiet(std::chrono::milliseconds quiet,
                    std::chrono::system_clock::time_point deadline);

 private:
  std::atomic<bool> shutting_down_{false};
  mutable std::mutex mu_;
  std::condition_variable cv_;  // a call registered or unregistered
  std::unordered_set<std::atomic<bool>*> cancels_;
  uint64_t registrations_ = 0;
};

}  // namespace mspddp::server
