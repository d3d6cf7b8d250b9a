#pragma once

// A fixed pool of solver threads fed by a bounded FIFO queue. Each thread owns one reusable
// Solver (and Result) so that its workspace is allocated once and kept (except after a large
// solve: ResetWorkspace).

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "absl/functional/function_ref.h"
#include "core/airplane_mission.h"
#include "core/parallel_help.h"
#include "core/planar_uav.h"
#include "core/result.h"
#include "core/solver.h"

namespace mspddp::server {

struct WorkerContext {
  int index = 0;
  MissionSolvers solvers;
  Result<PlanarUav> result;  // a 3D plan's horizontal part, beside its altitude
  AltitudeTrack altitude;
  ParallelHelp* help = nullptr;  // another idle worker, for a segment-parallel solve
};

// Frees the context's solvers, workspaces and result: the next solve allocates them afresh.
void ResetWorkspace(WorkerContext& context);

class WorkerPool {
 public:
  using Job = std::function<void(WorkerContext&)>;

  // max_queue counts jobs waiting for a thread, not the ones running.
  WorkerPool(int workers, int max_queue);
  ~WorkerPool();  // Stop()
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Names a submitted job, for Withdraw; 0 is never one.
  using Ticket = uint64_t;

  // False, without running the job, when max_queue jobs already wait for a busy worker or the
  // pool is stopping. `ticket` (optional) gets the job's name.
  bool TrySubmit(Job job, Ticket* ticket = nullptr);
  // Takes the job out of the queue if it still waits there: true when it will never run (its
  // slot is free at once), false when a worker has taken it (or it was never queued). A call
  // whose client left, or whose deadline passed, while it waited uses it so that it does not
  // hold a slot fresh calls need until a worker reaches it.
  bool Withdraw(Ticket ticket);
  // Blocks until every thread has built its solver.
  void WaitReady();
  // Runs every job already queued, then joins the threads. Idempotent.
  void Stop();

  int workers() const { return workers_; }
  int max_queue() const { return max_queue_; }
  int queued() const;
  int running() const;
  // Segment-parallel help tasks that another worker ran (for tests and metrics).
  int64_t helped() const;

 private:
  // A running job's solve borrowing an idle worker (core/parallel_help.h). Work-conserving: only
  // offered while no call waits, and a worker takes a waiting call before a help task, so help
  // never delays a call by more than one task (half an iteration).
  class Help final : public ParallelHelp {
   public:
    explicit Help(WorkerPool* pool) : pool_(pool) {}
    bool TryStart(absl::FunctionRef<void()> task) override;
    bool Join() override;

   private:
    WorkerPool* pool_;
  };
  enum class HelpState { kNone, kOffered, kTaken, kDone };

  void Run(int index);

  const int workers_;
  const int max_queue_;
  std::once_flag stop_once_;
  mutable std::mutex mu_;
  std::condition_variable wake_;
  std::condition_variable ready_cv_;
  struct Queued {
    Ticket ticket;
    Job job;
  };
  std::deque<Queued> queue_;
  // One help task at a time, pool-wide.
  // Written under mu_; also polled without it (PollBeforeSleeping).
  std::atomic<HelpState> help_state_{HelpState::kNone};
  std::atomic<uint64_t> wakes_{0};  // every new call or offer, for a worker polling before it waits
  std::optional<absl::FunctionRef<void()>> help_task_;
  std::condition_variable help_done_;
  int64_t helped_ = 0;
  Ticket last_ticket_ = 0;
  int ready_ = 0;
  int running_ = 0;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace mspddp::server
