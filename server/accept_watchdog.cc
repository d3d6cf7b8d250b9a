#include "server/accept_watchdog.h"

#include <arpa/inet.h>
#include <dirent.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <string>

namespace mspddp::server {
namespace {

// The bound port of a TCP socket, -1 if `fd` is not one.
int BoundPort(int fd, sockaddr_storage* address) {
  socklen_t length = sizeof(*address);
  if (getsockname(fd, reinterpret_cast<sockaddr*>(address), &length) != 0) return -1;
  if (address->ss_family == AF_INET) {
    return ntohs(reinterpret_cast<const sockaddr_in*>(address)->sin_port);
  }
  if (address->ss_family == AF_INET6) {
    return ntohs(reinterpret_cast<const sockaddr_in6*>(address)->sin6_port);
  }
  return -1;
}

bool Listening(int fd) {
  int accepting = 0;
  socklen_t length = sizeof(accepting);
  return getsockopt(fd, SOL_SOCKET, SO_ACCEPTCONN, &accepting, &length) == 0 && accepting == 1;
}

// gRPC does not expose its listening descriptors: they are this process's listening TCP sockets
// bound to the port.
std::vector<int> ListeningSockets(int port) {
  std::vector<int> out;
  DIR* dir = opendir("/proc/self/fd");
  if (dir == nullptr) return out;
  const int own = dirfd(dir);
  while (const dirent* entry = readdir(dir)) {
    char* end = nullptr;
    const long fd = std::strtol(entry->d_name, &end, 10);
    if (end == entry->d_name || *end != '\0' || fd == own) continue;
    sockaddr_storage address{};
    if (BoundPort(static_cast<int>(fd), &address) == port && Listening(static_cast<int>(fd))) {
      out.push_back(static_cast<int>(fd));
    }
  }
  closedir(dir);
  return out;
}

// Connections that completed their handshake and wait for accept(): Linux reports a listening
// socket's accept queue length in tcpi_unacked.
int AcceptQueueLength(int fd) {
  tcp_info info{};
  socklen_t length = sizeof(info);
  if (getsockopt(fd, IPPROTO_TCP, TCP_INFO, &info, &length) != 0) return 0;
  return static_cast<int>(info.tcpi_unacked);
}

// A connection to the listening socket's address (loopback when it listens on every address);
// -1 when none can be made now (e.g. no descriptor is free: the queue check still runs).
int ConnectTo(int listener) {
  sockaddr_storage address{};
  if (BoundPort(listener, &address) < 0) return -1;
  socklen_t length = sizeof(sockaddr_in);
  if (address.ss_family == AF_INET) {
    auto* in = reinterpret_cast<sockaddr_in*>(&address);
    if (in->sin_addr.s_addr == htonl(INADDR_ANY)) in->sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  } else {
    auto* in6 = reinterpret_cast<sockaddr_in6*>(&address);
    if (IN6_IS_ADDR_UNSPECIFIED(&in6->sin6_addr)) in6->sin6_addr = in6addr_loopback;
    length = sizeof(sockaddr_in6);
  }
  const int fd = socket(address.ss_family, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return -1;
  if (connect(fd, reinterpret_cast<sockaddr*>(&address), length) != 0 && errno != EINPROGRESS) {
    close(fd);
    return -1;
  }
  pollfd connected{fd, POLLOUT, 0};
  if (poll(&connected, 1, /*timeout_ms=*/1000) != 1) {
    close(fd);
    return -1;
  }
  return fd;
}

}  // namespace

AcceptWatchdog::AcceptWatchdog(int port, std::chrono::milliseconds period,
                               std::chrono::milliseconds patience, std::function<void()> stopped)
    : period_(period),
      patience_(patience),
      stopped_(std::move(stopped)),
      listeners_(ListeningSockets(port)) {
  if (!listeners_.empty()) thread_ = std::thread([this] { Run(); });
}

AcceptWatchdog::~AcceptWatchdog() { Stop(); }

void AcceptWatchdog::Stop() {
  {
    std::lock_guard lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void AcceptWatchdog::Run() {
  std::unique_lock lock(mu_);
  while (!cv_.wait_for(lock, period_, [this] { return stopping_; })) {
    lock.unlock();
    const bool accepting = Accepting();
    lock.lock();
    if (stopping_) return;
    if (!accepting) {
      lock.unlock();
      stopped_();
      return;
    }
  }
}

bool AcceptWatchdog::Accepting() {
  for (const int listener : listeners_) {
    const int probe = ConnectTo(listener);
    bool emptied = false;
    const auto end = std::chrono::steady_clock::now() + patience_;
    while (!emptied && std::chrono::steady_clock::now() < end) {
      emptied = AcceptQueueLength(listener) == 0;
      if (!emptied) {
        std::unique_lock lock(mu_);
        if (cv_.wait_for(lock, std::chrono::milliseconds(20), [this] { return stopping_; })) break;
      }
    }
    if (probe >= 0) close(probe);
    std::lock_guard lock(mu_);
    if (!emptied && !stopping_) return false;
  }
  return true;
}

}  // namespace mspddp::server
