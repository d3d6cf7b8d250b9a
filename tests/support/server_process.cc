#include "tests/support/server_process.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "tests/support/process_util.h"

namespace mspddp::testing_util {

std::optional<ServerProcess> ServerProcess::Start(const std::string& binary,
                                                  const std::vector<std::string>& flags,
                                                  std::string* log) {
  ServerProcess process;
  process.log_path_ = UniqueTempPath(".log");
  std::vector<std::string> argv = {binary, "--listen=127.0.0.1:0", "--log_format=json"};
  argv.insert(argv.end(), flags.begin(), flags.end());
  process.pid_ = SpawnBackground(argv, process.log_path_);
  if (process.pid_ <= 0) return std::nullopt;
  for (int i = 0; i < 1000; ++i) {
    for (const std::string& line : Lines(ReadFile(process.log_path_))) {
      const nlohmann::json object =
          nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
      if (object.is_object() && object.contains("port") && object.contains("instance_id")) {
        process.startup_ = object;
        return process;
      }
    }
    int status = 0;
    if (waitpid(process.pid_, &status, WNOHANG) == process.pid_) {  // exited: reaped here
      process.pid_ = -1;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  *log = ReadFile(process.log_path_);
  return std::nullopt;  // the destructor kills and reaps it
}

ServerProcess::ServerProcess(ServerProcess&& other) noexcept
    : pid_(other.pid_), log_path_(std::move(other.log_path_)), startup_(std::move(other.startup_)) {
  other.pid_ = -1;
}

ServerProcess::~ServerProcess() {
  if (pid_ > 0) StopProcess(pid_, SIGKILL, 30);
}

std::string ServerProcess::log() const { return ReadFile(log_path_); }

bool ServerProcess::Signal(int sig) { return pid_ > 0 && kill(pid_, sig) == 0; }

int ServerProcess::Wait(double timeout_s) {
  if (pid_ <= 0) return -1;
  const int code = StopProcess(pid_, /*sig=*/0, timeout_s);  // signal 0: nothing is sent
  pid_ = -1;                                                 // reaped, or killed at the timeout
  return code;
}

int ServerProcess::Stop(int sig, double timeout_s) {
  if (!Signal(sig)) return -1;
  return Wait(timeout_s);
}

std::optional<std::vector<nlohmann::json>> JsonLines(const std::string& text, std::string* bad) {
  std::vector<nlohmann::json> out;
  for (const std::string& line : Lines(text)) {
    nlohmann::json object = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (!object.is_object()) {
      *bad = line;
      return std::nullopt;
    }
    out.push_back(std::move(object));
  }
  return out;
}

std::optional<std::string> HttpGet(int port, const std::string& path) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return std::nullopt;
  timeval timeout{10, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
  setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &timeout, sizeof(timeout));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(static_cast<uint16_t>(port));
  std::string response;
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0) {
    const std::string request = "GET " + path + " HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n";
    if (send(fd, request.data(), request.size(), MSG_NOSIGNAL) ==
        static_cast<ssize_t>(request.size())) {
      // HTTP/1.0: the server closes the connection after the body. Bounded in size and time too.
      const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
      char buffer[16384];
      for (ssize_t n; response.size() < (64u << 20) && std::chrono::steady_clock::now() < end &&
                      (n = recv(fd, buffer, sizeof(buffer), 0)) > 0;) {
        response.append(buffer, static_cast<size_t>(n));
      }
    }
  }
  close(fd);
  const size_t body = response.find("\r\n\r\n");
  if (response.rfind("HTTP/1.", 0) != 0 || body == std::string::npos ||
      response.find(" 200 ") > response.find("\r\n")) {
    return std::nullopt;
  }
  return response.substr(body + 4);
}

}  // namespace mspddp::testing_util
