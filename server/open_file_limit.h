#pragma once

// The process's limit on open files (RLIMIT_NOFILE). Each client connection holds a descriptor,
// and the soft limit is often 1 024 where the hard one is far higher: at the soft limit gRPC
// 1.51 stops accepting connections for good (server/accept_watchdog.h).

namespace mspddp::server {

struct OpenFileLimit {
  long long before = -1;  // the soft limit found; -1 if unknown
  long long after = -1;   // the soft limit now (== before when already at the hard one or refused)
  long long hard = -1;
};

// Raises the soft limit to the hard one (mspddp-server does this at start, before any thread).
OpenFileLimit RaiseOpenFileLimit();
long long OpenFileSoftLimit();  // -1 if unknown

}  // namespace mspddp::server
