#pragma once

// The real mspddp-server binary as a child process, for the tests of what only the program does:
// its flags, its log lines, its metrics and health ports, its signals. Started with
// --log_format=json so that its ports are read from its startup line (port 0 everywhere: no port
// is guessed), on 127.0.0.1 only.

#include <optional>
#include <string>
#include <vector>

#include "nlohmann/json.hpp"

namespace mspddp::testing_util {

class ServerProcess {
 public:
  // Runs `binary` with --listen=127.0.0.1:0 --log_format=json and `flags`; waits (bounded: 1000
  // looks 20 ms apart) for its startup line. nullopt if it exits or never logs it (*log then
  // holds what it wrote).
  static std::optional<ServerProcess> Start(const std::string& binary,
                                            const std::vector<std::string>& flags,
                                            std::string* log);
  ServerProcess(ServerProcess&& other) noexcept;
  ServerProcess& operator=(ServerProcess&&) = delete;
  ~ServerProcess();  // SIGKILL if still running

  int pid() const { return pid_; }  // -1 once reaped
  int port() const { return startup_.value("port", 0); }
  int metrics_port() const { return startup_.value("metrics_port", 0); }
  int health_port() const { return startup_.value("health_port", 0); }
  const nlohmann::json& startup() const { return startup_; }  // the startup line's object
  std::string log() const;
  bool Signal(int sig);  // false if it could not be sent
  // Waits up to timeout_s for the exit; the exit code, -1 on timeout (then killed) or death by a
  // signal.
  int Wait(double timeout_s = 60);
  int Stop(int sig, double timeout_s = 60);  // Signal then Wait

 private:
  ServerProcess() = default;
  int pid_ = -1;
  std::string log_path_;
  nlohmann::json startup_;
};

// Every line of `text` parsed as JSON; nullopt (with the first bad line in *bad) if one is not.
std::optional<std::vector<nlohmann::json>> JsonLines(const std::string& text, std::string* bad);

// The body of an HTTP/1.0 GET of `path` from 127.0.0.1:port (status 200 only); nullopt on any
// failure. Bounded: 10 s per socket operation, 30 s in all.
std::optional<std::string> HttpGet(int port, const std::string& path);

}  // namespace mspddp::testing_util
