#include "server/worker_pool.h"

namespace mspddp::server {

void ResetWorkspace(WorkerContext& context) {
  context.solvers = MissionSolvers{};
  context.result = Result<PlanarUav>{};
  context.altitude = AltitudeTrack{};
}

WorkerPool::WorkerPool(int workers, int max_queue) : workers_(workers), max_queue_(max_queue) {
  threads_.reserve(workers);
  for (int i = 0; i < workers; ++i) threads_.emplace_back([this, i] { Run(i); });
}

WorkerPool::~WorkerPool() { Stop(); }

bool WorkerPool::TrySubmit(Job job, Ticket* ticket) {
  {
    std::lock_guard lock(mu_);
    // Jobs that idle workers are about to take are not waiting: without this, calls arriving
    // together were refused with workers free, and --max-queue=0 refused every call.
    const int idle = workers_ - running_;
    if (stopping_ || static_cast<int>(queue_.size()) >= max_queue_ + idle) return false;
    queue_.push_back({++last_ticket_, std::move(job)});
    if (ticket != nullptr) *ticket = last_ticket_;
  }
  wake_.notify_one();
  return true;
}

bool WorkerPool::Withdraw(Ticket ticket) {
  Job withdrawn;  // destroyed after the lock is released: it may own what the caller locks
  {
    std::lock_guard lock(mu_);
    // Tickets rise along the queue; a linear scan of at most max_queue + workers jobs.
    for (auto it = queue_.begin(); it != queue_.end(); ++it) {
      if (it->ticket != ticket) continue;
      withdrawn = std::move(it->job);
      queue_.erase(it);
      return true;
    }
  }
  return false;
}

void WorkerPool::WaitReady() {
  std::unique_lock lock(mu_);
  ready_cv_.wait(lock, [this] { return ready_ == workers_; });
}

void WorkerPool::Stop() {
  std::call_once(stop_once_, [this] {
    {
      std::lock_guard lock(mu_);
      stopping_ = true;
    }
    wake_.notify_all();
    for (auto& thread : threads_) thread.join();
  });
}

int WorkerPool::queued() const {
  std::lock_guard lock(mu_);
  return static_cast<int>(queue_.size());
}

int WorkerPool::running() const {
  std::lock_guard lock(mu_);
  return running_;
}

void WorkerPool::Run(int index) {
  WorkerContext context;
  context.index = index;
  {
    std::lock_guard lock(mu_);
    ++ready_;
  }
  ready_cv_.notify_all();
  for (;;) {
    Job job;
    {
      std::unique_lock lock(mu_);
      // Queued jobs still run when stopping: each must finish its call (they see cancellation).
      wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;
      job = std::move(queue_.front().job);
      queue_.pop_front();
      ++running_;
    }
    job(context);
    std::lock_guard lock(mu_);
    --running_;
  }
}

}  // namespace mspddp::server
