#pragma once

// When a call's end may close its connection, and what the server does about it. gRPC closes a
// connection as soon as its last call has ended once it is going away (a drain's GOAWAY, or the
// one max_connection_age sends); a close with the client's acknowledgements unread resets the
// connection, and the client loses the result it had not read yet (docs/security.md). So such a
// call writes its result alone and holds its status back for the linger. A drain also closes the
// connections left idle, which gRPC would otherwise keep until their clients hang up.

#include <atomic>
#include <chrono>
#include <string>

#include "server/call_registry.h"
#include "server/connection_ages.h"

namespace mspddp::server {

class DrainPolicy {
 public:
  // Past the grace, gRPC's own cancel comes this much later: the backstop for a call that does not
  // end when cancelled (e.g. its client stopped reading); clients see that one as UNAVAILABLE.
  static constexpr std::chrono::seconds kBackstop{15};
  // A drain closes the idle connections once no call has been in flight for this long: longer
  // than a GOAWAY takes to reach a client that is still sending.
  static constexpr std::chrono::milliseconds kQuiet{250};

  // linger: ServerConfig::drain_linger_s; the ages as ServerConfig's max_connection_age_s and
  // max_connection_age_grace_s (age 0 = never).
  DrainPolicy(std::chrono::milliseconds linger, double max_connection_age_s,
              double max_connection_age_grace_s);

  // From here on, calls hold their final status back after their result (until LingerEnd).
  void BeginDrain(std::chrono::system_clock::time_point grace_deadline);
  bool draining() const { return draining_.load(); }
  // A call from `peer` (a connection) has started.
  void CallStarted(const std::string& peer);
  // Whether a call from `peer` that ends now should hold its status back after its result: in a
  // drain, or when its connection may have been sent max_connection_age's GOAWAY.
  bool HoldsStatusBack(const std::string& peer) const;
  // Now plus the linger, at most the grace's end.
  std::chrono::system_clock::time_point LingerEnd() const;

  // In a drain: returns once the connections left are idle, so that they can be closed: no call
  // has been in flight for kQuiet. At the grace's end it cancels the calls still in flight (they
  // end CANCELLED within an iteration) and waits for them up to kBackstop more.
  void WaitUntilIdle(CallRegistry& calls) const;

 private:
  const std::chrono::milliseconds linger_;
  std::chrono::system_clock::time_point drain_deadline_;  // written before draining_ is set
  std::atomic<bool> draining_{false};
  ConnectionAges connection_ages_;
};

}  // namespace mspddp::server
