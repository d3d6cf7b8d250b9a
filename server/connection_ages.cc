#include "server/connection_ages.h"

namespace mspddp::server {
namespace {

ConnectionAges::Clock::duration Seconds(double s) {
  return std::chrono::duration_cast<ConnectionAges::Clock::duration>(
      std::chrono::duration<double>(s));
}

}  // namespace

ConnectionAges::ConnectionAges(double max_age_s, double max_age_grace_s, size_t max_tracked)
    : enabled_(max_age_s > 0),
      closing_after_(Seconds(0.9 * max_age_s)),
      closed_after_(Seconds(1.1 * max_age_s + max_age_grace_s + 1)),
      max_tracked_(max_tracked) {}

void ConnectionAges::Seen(const std::string& peer, Clock::time_point now) {
  if (!enabled_) return;
  std::lock_guard lock(mu_);
  auto [it, inserted] = first_seen_.try_emplace(peer, now);
  // A port reused after its connection was closed is a new connection.
  if (!inserted && now - it->second > closed_after_) it->second = now;
  if (!inserted) return;
  if (first_seen_.size() > max_tracked_ || now >= next_prune_) PruneLocked(now);
  // Still full of live connections: forget this one (its calls end without the hold-back).
  if (first_seen_.size() > max_tracked_) first_seen_.erase(peer);
}

bool ConnectionAges::MayBeClosing(const std::string& peer, Clock::time_point now) const {
  if (!enabled_) return false;
  std::lock_guard lock(mu_);
  const auto it = first_seen_.find(peer);
  return it != first_seen_.end() && now - it->second >= closing_after_;
}

size_t ConnectionAges::tracked() const {
  std::lock_guard lock(mu_);
  return first_seen_.size();
}

void ConnectionAges::PruneLocked(Clock::time_point now) {
  absl::erase_if(first_seen_,
                 [&](const auto& entry) { return now - entry.second > closed_after_; });
  next_prune_ = now + closed_after_ / 4;  // amortised: a scan every quarter of an entry's life
}

}  // namespace mspddp::server
