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
    wakes_.fetch_add(1, std::memory_order_release);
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

int64_t WorkerPool::helped() const {
  std::lock_guard lock(mu_);
  return helped_;
}

bool WorkerPool::Help::TryStart(absl::FunctionRef<void()> task) {
  {
    std::lock_guard lock(pool_->mu_);
    const bool idle = pool_->workers_ - pool_->running_ > 0;
    if (pool_->stopping_ || !idle || !pool_->queue_.empty() ||
        pool_->help_state_ != HelpState::kNone) {
      return false;
    }
    pool_->help_task_.emplace(task);
    pool_->help_state_ = HelpState::kOffered;
    pool_->wakes_.fetch_add(1, std::memory_order_release);
  }
  pool_->wake_.notify_one();
  return true;
}

bool WorkerPool::Help::Join() {
  // A task another worker is running ends within the poll, as a rule: no sleep and wake-up.
  PollBeforeSleeping([this] { return pool_->help_state_.load() != HelpState::kTaken; });
  std::unique_lock lock(pool_->mu_);
  // Not taken yet (the idle worker took a call instead, or has not woken): withdrawn.
  const bool ran = pool_->help_state_ != HelpState::kOffered;
  if (ran) pool_->help_done_.wait(lock, [this] { return pool_->help_state_ == HelpState::kDone; });
  pool_->help_state_ = HelpState::kNone;
  pool_->help_task_.reset();
  return ran;
}

void WorkerPool::Run(int index) {
  WorkerContext context;
  context.index = index;
  Help help(this);
  context.help = &help;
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
      wake_.wait(lock, [this] {
        return stopping_ || !queue_.empty() || help_state_ == HelpState::kOffered;
      });
      if (queue_.empty() && help_state_ == HelpState::kOffered) {
        // Not counted as running: a call arriving now is queued for this worker, not refused.
        help_state_ = HelpState::kTaken;
        lock.unlock();
        (*help_task_)();
        lock.lock();
        help_state_ = HelpState::kDone;
        ++helped_;
        const uint64_t seen = wakes_.load();
        lock.unlock();
        help_done_.notify_all();
        // The solve's next half, or a call, usually comes within the poll.
        PollBeforeSleeping([&] { return wakes_.load(std::memory_order_acquire) != seen; });
        continue;
      }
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
