#include "server/call_registry.h"

namespace mspddp::server {

CallRegistry::~CallRegistry() { std::lock_guard lock(mu_); }

void CallRegistry::Register(std::atomic<bool>* cancel) {
  std::lock_guard lock(mu_);
  cancels_.insert(cancel);
  ++registrations_;
  cv_.notify_all();  // no system call unless WaitForQuiet waits
}

void CallRegistry::Unregister(std::atomic<bool>* cancel) {
  std::lock_guard lock(mu_);
  cancels_.erase(cancel);
  cv_.notify_all();
}

int CallRegistry::in_flight() const {
  std::lock_guard lock(mu_);
  return static_cast<int>(cancels_.size());
}

void CallRegistry::CancelAll() {
  shutting_down_.store(true);
  std::lock_guard lock(mu_);
  for (std::atomic<bool>* cancel : cancels_) cancel->store(true);
}

bool CallRegistry::WaitForQuiet(std::chrono::milliseconds quiet,
                                std::chrono::system_clock::time_point deadline) {
  std::unique_lock lock(mu_);
  while (true) {
    if (!cv_.wait_until(lock, deadline, [&] { return cancels_.empty(); })) return false;
    const uint64_t seen = registrations_;
    if (!cv_.wait_for(lock, quiet, [&] { return registrations_ != seen; })) return true;
  }
}

}  // namespace mspddp::server
