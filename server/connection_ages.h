#pragma once

// How old each client connection is, as far as the service can tell: gRPC's callback API does not
// say when it sends a connection the GOAWAY of --max_connection_age, and once the connection's
// last call has ended after that GOAWAY, gRPC closes it at once. A result the client has not read
// by then is lost (the close resets the connection, as in a drain: docs/security.md). So a call
// that ends on a connection old enough to have been sent its GOAWAY holds its status back, like a
// call in a drain. A connection is known by its peer address (ip:port, unique while it is open)
// and dated from its first call, which a lazily connecting client makes at once.

#include <chrono>
#include <mutex>
#include <string>

#include "absl/container/flat_hash_map.h"

namespace mspddp::server {

class ConnectionAges {
 public:
  using Clock = std::chrono::steady_clock;

  // max_age_s = 0: connections never age (nothing is tracked).
  ConnectionAges(double max_age_s, double max_age_grace_s, size_t max_tracked = 1 << 16);

  // A call from `peer` started at `now`.
  void Seen(const std::string& peer, Clock::time_point now);
  // Whether gRPC may have sent the connection its GOAWAY by `now`: gRPC jitters the age by up to
  // 10 % either way, so from 90 % of max_age on. False for peers not tracked.
  bool MayBeClosing(const std::string& peer, Clock::time_point now) const;
  size_t tracked() const;

 private:
  // Entries older than this belong to connections gRPC has closed (age + jitter + grace).
  void PruneLocked(Clock::time_point now);

  const bool enabled_;
  const Clock::duration closing_after_;
  const Clock::duration closed_after_;
  const size_t max_tracked_;
  mutable std::mutex mu_;
  absl::flat_hash_map<std::string, Clock::time_point> first_seen_;
  Clock::time_point next_prune_{};
};

}  // namespace mspddp::server
