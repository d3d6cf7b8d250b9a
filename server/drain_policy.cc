#include "server/drain_policy.h"

#include <algorithm>

namespace mspddp::server {

DrainPolicy::DrainPolicy(std::chrono::milliseconds linger, double max_connection_age_s,
                         double max_connection_age_grace_s)
    : linger_(linger), connection_ages_(max_connection_age_s, max_connection_age_grace_s) {}

void DrainPolicy::BeginDrain(std::chrono::system_clock::time_point grace_deadline) {
  drain_deadline_ = grace_deadline;
  draining_.store(true);
}

void DrainPolicy::CallStarted(const std::string& peer) {
  connection_ages_.Seen(peer, ConnectionAges::Clock::now());
}

bool DrainPolicy::HoldsStatusBack(const std::string& peer) const {
  return draining() || connection_ages_.MayBeClosing(peer, ConnectionAges::Clock::now());
}

std::chrono::system_clock::time_point DrainPolicy::LingerEnd() const {
  const auto end = std::chrono::system_clock::now() + linger_;
  // The load orders BeginDrain's write of drain_deadline_ before the read, on this thread too.
  return draining_.load() ? std::min(end, drain_deadline_) : end;
}

void DrainPolicy::WaitUntilIdle(CallRegistry& calls) const {
  const auto deadline = drain_deadline_;  // BeginDrain came first: the caller's thread is newer
  if (!calls.WaitForQuiet(kQuiet, deadline)) {
    calls.CancelAll();
    calls.WaitForQuiet(kQuiet, deadline + kBackstop);
  }
}

}  // namespace mspddp::server
