#include "tests/support/process_util.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>

#include "gtest/gtest.h"

extern char** environ;

namespace mspddp::testing_util {
namespace {

std::vector<char*> Argv(const std::vector<std::string>& argv) {
  std::vector<char*> out;
  for (const std::string& a : argv) out.push_back(const_cast<char*>(a.c_str()));
  out.push_back(nullptr);
  return out;
}

int Spawn(const std::vector<std::string>& argv, const std::string& out_path,
          const std::string& err_path) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err_path.c_str(),
                                   O_WRONLY | O_CREAT | (out_path == err_path ? O_APPEND : O_TRUNC),
                                   0644);
  pid_t pid = -1;
  std::vector<char*> args = Argv(argv);
  const int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

// Waits for pid up to timeout_s; kills it when the time is up.
int WaitBounded(int pid, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  while (true) {
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (r < 0) return -1;
    if (std::chrono::steady_clock::now() > end) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

std::string UniqueTempPath(const std::string& suffix) {
  static std::atomic<int> counter{0};
  // The pid and a counter alone repeat across runs (pids are reused), and a file an earlier run
  // left there was taken for this one's (a test that asserts a file was not written failed on
  // the third run in a row): a random part too, and never a name that exists.
  static std::mt19937_64 random(std::random_device{}());
  static std::mutex mu;
  for (;;) {
    uint64_t salt;
    {
      std::lock_guard lock(mu);
      salt = random();
    }
    const std::string path = ::testing::TempDir() + "mspddp_client_" + std::to_string(getpid()) +
                             "_" + std::to_string(counter++) + "_" +
                             std::to_string(salt % 1000000007) + suffix;
    if (access(path.c_str(), F_OK) != 0) return path;
  }
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) lines.push_back(line);
  }
  return lines;
}

ProcessResult RunProcess(const std::vector<std::string>& argv, double timeout_s) {
  const std::string out_path = UniqueTempPath(".out"), err_path = UniqueTempPath(".err");
  ProcessResult result;
  const int pid = Spawn(argv, out_path, err_path);
  if (pid < 0) return result;
  result.exit_code = WaitBounded(pid, timeout_s);
  result.out = ReadFile(out_path);
  result.err = ReadFile(err_path);
  unlink(out_path.c_str());
  unlink(err_path.c_str());
  return result;
}

int SpawnBackground(const std::vector<std::string>& argv, const std::string& log_path) {
  return Spawn(argv, log_path, log_path);
}

int StopProcess(int pid, int sig, double timeout_s) {
  kill(pid, sig);
  return WaitBounded(pid, timeout_s);
}

int FreeLoopbackPort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof(addr);
  int port = -1;
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0 &&
      getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0) {
    port = ntohs(addr.sin_port);
  }
  close(fd);
  return port;
}

}  // namespace mspddp::testing_util
