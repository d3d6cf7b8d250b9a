#pragma once

// Runs programs for the client and reliability tests: spawn with stdout/stderr captured to files,
// bounded wait.

#include <string>
#include <vector>

namespace mspddp::testing_util {

struct ProcessResult {
  int exit_code = -1;  // -1: killed after the timeout or by a signal
  std::string out;
  std::string err;
};

// Runs argv[0] with the arguments; kills it after timeout_s.
ProcessResult RunProcess(const std::vector<std::string>& argv, double timeout_s = 240);

// Starts a process in the background (output to log_path); returns its pid or -1.
int SpawnBackground(const std::vector<std::string>& argv, const std::string& log_path);

// Sends sig and waits up to timeout_s; returns the exit code, or -1 on timeout/signal.
int StopProcess(int pid, int sig, double timeout_s);

// A loopback port that was free a moment ago (bound to port 0, then released).
int FreeLoopbackPort();

std::string ReadFile(const std::string& path);
std::string UniqueTempPath(const std::string& suffix);
std::vector<std::string> Lines(const std::string& text);

}  // namespace mspddp::testing_util
