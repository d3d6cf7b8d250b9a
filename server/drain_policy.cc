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

DrainPolicy::Idle DrainPolicy::WaitUntilIdle(CallRegistry& calls,
                                             const std::function<bool()>& solving) const {
  const auto deadline = drain_deadline_;  // BeginDrain came first: the caller's thread is newer
  if (calls.WaitForQuiet(kQuiet, deadline)) return Idle::kQuiet;
  calls.CancelAll();
  const auto backstop = deadline + kBackstop;
  constexpr auto kPoll = std::chrono::milliseconds(50);
  auto no_solve_since = std::chrono::system_clock::time_point::max();
  while (
      !calls.WaitForQuiet(kQuiet, std::min(backstop, std::chrono::system_clock::now() + kPoll))) {
    const auto now = std::chrono::system_clock::now();
    if (now >= backstop) return Idle::kBackstop;
    if (solving == nullptr || solving()) {
      no_solve_since = std::chrono::system_clock::time_point::max();
    } else if (no_solve_since == std::chrono::system_clock::time_point::max()) {
      no_solve_since = now;
    } else if (now - no_solve_since >= kUnread) {
      return Idle::kUnread;
    }
  }
  return Idle::kQuiet;
}

}  // namespace mspddp::server
