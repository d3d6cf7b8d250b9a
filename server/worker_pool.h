#pragma once

// A fixed pool of solver threads fed by a bounded FIFO queue. Each thread owns one reusable
// Solver (and Result) so that its workspace is allocated once and kept.

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "core/airplane_mission.h"
#include "core/planar_uav.h"
#include "core/result.h"
#include "core/solver.h"

namespace mspddp::server {

struct WorkerContext {
  int index = 0;
  MissionSolvers solvers;
  Result<PlanarUav> result;  // a 3D plan's horizontal part, beside its altitude
  AltitudeTrack altitude;
};

class WorkerPool {
 public:
  using Job = std::function<void(WorkerContext&)>;

  // max_queue counts jobs waiting for a thread, not the ones running.
  WorkerPool(int workers, int max_queue);
  ~WorkerPool();  // Stop()
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // False, without running the job, when max_queue jobs already wait for a busy worker or the
  // pool is stopping.
  bool TrySubmit(Job job);
  // Blocks until every thread has built its solver.
  void WaitReady();
  // Runs every job already queued, then joins the threads. Idempotent.
  void Stop();

  int workers() const { return workers_; }
  int max_queue() const { return max_queue_; }
  int queued() const;
  int running() const;

 private:
  void Run(int index);

  const int workers_;
  const int max_queue_;
  std::once_flag stop_once_;
  mutable std::mutex mu_;
  std::condition_variable wake_;
  std::condition_variable ready_cv_;
  std::deque<Job> queue_;
  int ready_ = 0;
  int running_ = 0;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace mspddp::server
