#pragma once

// When a call's end may close its connection, and what the server does about it. gRPC closes a
// connection as soon as its last call has ended once it is going away (a drain's GOAWAY, or the
// one max_connection_age sends); a close with the client's acknowledgements unread resets the
// connection, and the client loses the result it had not read yet (docs/security.md). So such a
// call writes its result alone and holds its status back for the linger. A drain also closes the
// connections left idle, which gRPC would otherwise keep until their clients hang up.

#include <atomic>
#include <chrono>
#include <functional>
#include <string>

#include "server/call_registry.h"
#include "server/connection_ages.h"

namespace mspddp::server {

class DrainPolicy {
 public:
  // Past the grace, the calls still in flight are cancelled: a solve ends CANCELLED within an
  // iteration. This bounds how long the drain waits for them after that (a max-size solve's
  // iteration under ASan takes seconds, hence 15 s: 8b8d65d), before gRPC's own cancel ends
  // whatever is left, as UNAVAILABLE. It is not waited out for calls whose solve is over (a
  // client that stopped reading its result: nothing but that cancel ends them): see kUnread.
  static constexpr std::chrono::seconds kBackstop{15};
  // Once no solve has run or waited for this long past the grace, the calls left are taken for
  // calls whose clients do not read, and their connections are closed: long enough for the
  // CANCELLED status of a just-stopped solve to reach a client that does read.
  static constexpr std::chrono::seconds kUnread{1};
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

  // How WaitUntilIdle ended.
  enum class Idle {
    kQuiet,     // no call has been in flight for kQuiet
    kUnread,    // calls left with no solve running for kUnread past the grace (see kUnread)
    kBackstop,  // calls left at the grace's end plus kBackstop
  };
  // In a drain: returns once the connections left can be closed: no call has been in flight for
  // kQuiet. At the grace's end it cancels the calls still in flight (they end CANCELLED within
  // an iteration) and waits for them up to kBackstop more, or kUnread once `solving` (whether a
  // solve runs or waits; null: taken as always) has been false that long.
  Idle WaitUntilIdle(CallRegistry& calls, const std::function<bool()>& solving = nullptr) const;

 private:
  const std::chrono::milliseconds linger_;
  std::chrono::system_clock::time_point drain_deadline_;  // written before draining_ is set
  std::atomic<bool> draining_{false};
  ConnectionAges connection_ages_;
};

}  // namespace mspddp::server
