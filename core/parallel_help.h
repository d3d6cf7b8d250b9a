#pragma once

// Segment-parallel solves. In the pinned mode every segment is its own block (core/ddp/blocks.h),
// so one iteration's blocks can be split between two threads. A solve asks for the second thread
// through this interface, once per iteration, and runs both halves itself when none is idle: the
// server lends its pool's idle worker only while no call waits (server/worker_pool.h), a benchmark
// or the CLI its own thread (HelperThread).

#include <condition_variable>
#include <mutex>
#include <optional>
#include <thread>

#include "absl/functional/function_ref.h"

namespace mspddp {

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

  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::optional<absl::FunctionRef<void()>> task_;  // set while offered or running
  bool done_ = false;
  bool stopping_ = false;
  int tasks_run_ = 0;
  std::thread thread_;
};

}  // namespace mspddp
