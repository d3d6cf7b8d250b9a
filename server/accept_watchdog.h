#pragma once

// Whether gRPC still accepts connections on the server's port. gRPC 1.51's listener gives up for
// good after an accept error other than EAGAIN/ECONNABORTED (tcp_server_posix.cc: on EMFILE it
// logs "Failed accept4: Too many open files" once and never re-arms): the server then stays up
// and healthy to the connections it has, deaf to every new one (docs/security.md). It cannot be
// re-armed from outside, so this only notices: new connections then wait in the listening
// socket's accept queue, which a live gRPC empties within milliseconds. Each check opens a
// connection of its own to the port (so an idle server is checked too) and watches the queue.

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace mspddp::server {

class AcceptWatchdog {
 public:
  // Watches the listening sockets of this process bound to `port`; every `period` it connects to
  // the port and waits up to `patience` for the accept queue to be empty once. If it never is,
  // `stopped` runs (once, on the watchdog's thread) and the watchdog ends.
  AcceptWatchdog(int port, std::chrono::milliseconds period, std::chrono::milliseconds patience,
                 std::function<void()> stopped);
  ~AcceptWatchdog();  // Stop()
  // Ends the checks; returns once the thread is over. Before the server closes its port: the
  // watchdog holds the numbers of gRPC's descriptors, which may be reused once closed.
  void Stop();
  int sockets() const { return static_cast<int>(listeners_.size()); }  // found at construction

  AcceptWatchdog(const AcceptWatchdog&) = delete;
  AcceptWatchdog& operator=(const AcceptWatchdog&) = delete;

 private:
  void Run();
  bool Accepting();  // one check: true unless a queue stayed non-empty for the whole patience

  const std::chrono::milliseconds period_, patience_;
  const std::function<void()> stopped_;
  std::vector<int> listeners_;  // gRPC's listening descriptors (not ours: never closed here)
  std::mutex mu_;
  std::condition_variable cv_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace mspddp::server
