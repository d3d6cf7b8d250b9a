#pragma once

// Segment-parallel solves. In the pinned mode every segment is its own block (core/ddp/blocks.h),
// so one iteration's blocks can be split between two threads. A solve asks for the second thread
// through this interface, once per iteration, and runs both halves itself when none is idle: the
// server lends its pool's idle worker only while no call waits (server/worker_pool.h), a benchmark
// or the CLI its own thread (HelperThread).

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <thread>

#include "absl/functional/function_ref.h"

namespace mspddp {

// A solve offers its next half within microseconds of joining the last, and a half takes a
// quarter of a millisecond or more; waking a sleeping thread costs tens of microseconds on a VM.
// So each side of a hand-off polls `ready` this long before it sleeps.
inline constexpr std::chrono::microseconds kHandOffPoll{200};

template <class Ready>
void PollBeforeSleeping(const Ready& ready) {
  const auto until = std::chrono::steady_clock::now() + kHandOffPoll;
  while (!ready() && std::chrono::steady_clock::now() < until) {
  }
}

class ParallelHelp {
 public:
  virtual ~ParallelHelp() = default;
  // Offers `task` to another thread: false at once when none is idle (the caller runs it). After
  // true the caller must call Join before `task` goes out of scope.
  virtual bool TryStart(absl::FunctionRef<void()> task) = 0;
  // True once the offered task has run on the other thread; false when no thread took it in the
  // meantime (it is withdrawn, and the caller runs it).
  virtual bool Join() = 0;
};

// One thread of its own, always idle between tasks.
class HelperThread final : public ParallelHelp {
 public:
  HelperThread();
  ~HelperThread() override;
  HelperThread(const HelperThread&) = delete;
  HelperThread& operator=(const HelperThread&) = delete;

  bool TryStart(absl::FunctionRef<void()> task) override;
  bool Join() override;
  int tasks_run() const;

 private:
  void Run();

  enum class State { kIdle, kOffered, kRunning, kDone };

  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::optional<absl::FunctionRef<void()>> task_;  // set while offered, running or done
  // Written under mu_; also polled without it (PollBeforeSleeping).
  std::atomic<State> state_{State::kIdle};
  bool stopping_ = false;
  int tasks_run_ = 0;
  std::thread thread_;
};

}  // namespace mspddp
