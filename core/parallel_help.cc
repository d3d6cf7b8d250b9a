#include "core/parallel_help.h"

namespace mspddp {

HelperThread::HelperThread() : thread_([this] { Run(); }) {}

HelperThread::~HelperThread() {
  {
    std::lock_guard lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

bool HelperThread::TryStart(absl::FunctionRef<void()> task) {
  {
    std::lock_guard lock(mu_);
    if (task_.has_value() || stopping_) return false;
    task_.emplace(task);
    done_ = false;
    offered_.store(true, std::memory_order_release);
  }
  cv_.notify_all();
  return true;
}

bool HelperThread::Join() {
  PollBeforeSleeping([this] { return finished_.load(std::memory_order_acquire); });
  std::unique_lock lock(mu_);
  cv_.wait(lock, [this] { return done_; });
  task_.reset();
  done_ = false;
  finished_.store(false, std::memory_order_relaxed);
  return true;
}

int HelperThread::tasks_run() const {
  std::lock_guard lock(mu_);
  return tasks_run_;
}

void HelperThread::Run() {
  std::unique_lock lock(mu_);
  for (;;) {
    cv_.wait(lock, [this] { return stopping_ || (task_.has_value() && !done_); });
    if (stopping_) return;
    offered_.store(false, std::memory_order_relaxed);
    lock.unlock();
    (*task_)();
    lock.lock();
    done_ = true;
    ++tasks_run_;
    finished_.store(true, std::memory_order_release);
    lock.unlock();
    cv_.notify_all();
    PollBeforeSleeping([this] { return offered_.load(std::memory_order_acquire); });
    lock.lock();
  }
}

}  // namespace mspddp
