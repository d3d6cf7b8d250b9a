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
    if (state_ != State::kIdle || stopping_) return false;
    task_.emplace(task);
    state_ = State::kOffered;
  }
  cv_.notify_all();
  return true;
}

bool HelperThread::Join() {
  PollBeforeSleeping([this] { return state_.load() == State::kDone; });
  std::unique_lock lock(mu_);
  cv_.wait(lock, [this] { return state_ == State::kDone; });
  task_.reset();
  state_ = State::kIdle;
  return true;
}

int HelperThread::tasks_run() const {
  std::lock_guard lock(mu_);
  return tasks_run_;
}

void HelperThread::Run() {
  std::unique_lock lock(mu_);
  for (;;) {
    cv_.wait(lock, [this] { return stopping_ || state_ == State::kOffered; });
    if (stopping_) return;
    state_ = State::kRunning;
    lock.unlock();
    (*task_)();
    lock.lock();
    state_ = State::kDone;
    ++tasks_run_;
    lock.unlock();
    cv_.notify_all();
    PollBeforeSleeping([this] { return state_.load() == State::kOffered; });
    lock.lock();
  }
}

}  // namespace mspddp
