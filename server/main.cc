// mspddp-server: the TrajectoryPlanner gRPC service. SIGTERM/SIGINT/SIGHUP drain it and exit 0;
// when gRPC stops accepting connections it drains and exits 3 (to be restarted).

#include <pthread.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/reflection.h"
#include "absl/flags/usage.h"
#include "absl/flags/usage_config.h"
#include "absl/strings/match.h"
#include "absl/synchronization/mutex.h"
#include "server/log_format.h"
#include "server/open_file_limit.h"
#include "server/planner_server.h"
#include "spdlog/spdlog.h"

#ifndef MSPDDP_VERSION
#define MSPDDP_VERSION "0.0.0"
#endif

namespace {

// The flags' defaults are ServerConfig's (defined before the flags: initialised first).
const mspddp::server::ServerConfig kDefault;
const mspddp::server::RequestLimits& kLimit = kDefault.limits;

}  // namespace

ABSL_FLAG(std::string, listen, kDefault.listen_address,
          "address to listen on (host:port; port 0 = any)");
ABSL_FLAG(int, workers, kDefault.workers, "solver threads; 0 = number of cores");
ABSL_FLAG(int, max_queue, kDefault.max_queue,
          "calls waiting for a worker before RESOURCE_EXHAUSTED");
ABSL_FLAG(int, max_waypoints, kLimit.max_waypoints, "largest number of waypoints accepted");
ABSL_FLAG(int, max_steps, kLimit.max_steps_per_segment, "largest steps_per_segment accepted");
ABSL_FLAG(int, max_total_steps, kLimit.max_total_steps,
          "largest steps_per_segment x segments accepted (bounds one solve's memory)");
ABSL_FLAG(int, max_request_bytes, kDefault.max_request_bytes,
          "largest request message accepted; larger ones end RESOURCE_EXHAUSTED unread");
ABSL_FLAG(int64_t, memory_budget_mb, kDefault.memory_budget_mb,
          "MiB the calls in flight may hold together, by each plan's estimate; a call that would "
          "exceed it ends RESOURCE_EXHAUSTED before it is queued; 0 = no budget");
ABSL_FLAG(double, max_solve_s, kLimit.max_solve_s,
          "seconds one solve may run on a worker, whatever the client's deadline; past it the "
          "call ends with the plan so far, PLAN_STATUS_TIME_LIMIT (0 < s <= 86400)");
ABSL_FLAG(double, max_send_s, kDefault.max_send_s,
          "seconds a call's result may take to reach a client that does not read it; past it "
          "the call is cancelled and its memory given back (0 <= s <= 86400; 0 = no bound)");
ABSL_FLAG(std::string, tls_cert, "", "PEM server certificate chain; enables TLS (with --tls-key)");
ABSL_FLAG(std::string, tls_key, "", "PEM private key of --tls-cert");
ABSL_FLAG(std::string, tls_client_ca, "",
          "PEM CA for client certificates: mutual TLS, clients without a valid one are refused");
ABSL_FLAG(double, grace, kDefault.grace_s, "seconds in-flight calls get to finish on shutdown");
ABSL_FLAG(double, drain_linger, kDefault.drain_linger_s,
          "seconds a call finishing during the drain, or on a connection past 90% of "
          "--max_connection_age, holds its status back after its result, so that the client "
          "reads it before the connection closes (within --grace; 0 to 60)");
ABSL_FLAG(int, progress_every, kDefault.default_progress_every,
          "default progress interval in iterations");
ABSL_FLAG(std::string, instance_id, "", "instance id reported by GetServerInfo; empty = generated");
ABSL_FLAG(std::string, log_level, "info",
          "trace, debug, info (a line per call), warn, error, critical or off");
ABSL_FLAG(double, max_connection_age, kDefault.max_connection_age_s,
          "seconds after which a client connection is closed (clients re-resolve); 0 = never");
ABSL_FLAG(double, max_connection_age_grace, kDefault.max_connection_age_grace_s,
          "seconds calls in flight on an aged connection get to finish");
ABSL_FLAG(std::string, metrics_listen, kDefault.metrics_listen,
          "host:port of the Prometheus metrics (HTTP, /metrics; port 0 = any); empty = off");
ABSL_FLAG(std::string, health_listen, kDefault.health_listen,
          "host:port of a plaintext port serving only grpc.health.v1, for probes when --listen "
          "uses (mutual) TLS; empty = off");
ABSL_FLAG(std::string, log_format, "text", "text (or empty), or json: one JSON object a line");
ABSL_FLAG(int, max_concurrent_streams, kDefault.max_concurrent_streams,
          "HTTP/2 streams (calls) one client connection may have open at once; more wait in the "
          "client");
ABSL_FLAG(bool, reflection, kDefault.reflection,
          "serve grpc.reflection.v1alpha on --listen (gRPC 1.51's answers grow with each request "
          "on a stream: for trusted clients only)");
ABSL_FLAG(
    double, accept_check_s, kDefault.accept_check_s,
    "seconds between checks that gRPC still accepts connections on --listen; when it does "
    "not (e.g. after running out of file descriptors) the server drains and exits 3; 0 = off");

namespace {

// Accepts --max-queue as well as absl's --max_queue: dashes in a flag's name become underscores.
std::vector<char*> NormalizeFlagNames(int argc, char** argv, std::vector<std::string>* storage) {
  storage->reserve(argc);
  std::vector<char*> out;
  for (int i = 0; i < argc; ++i) {
    std::string arg = argv[i];
    if (i > 0 && arg.rfind("--", 0) == 0 && arg.size() > 2) {
      const size_t name_end = std::min(arg.find('='), arg.size());
      std::replace(arg.begin() + 2, arg.begin() + name_end, '-', '_');
    }
    storage->push_back(std::move(arg));
    out.push_back(storage->back().data());
  }
  return out;
}

// This program's own flags (not the libraries'): defined in this file.
bool IsOurFlagFile(absl::string_view file) { return absl::EndsWith(file, "server/main.cc"); }

bool AsksForHelp(const std::vector<char*>& args) {
  for (size_t i = 1; i < args.size(); ++i) {
    const absl::string_view arg = args[i];
    if (arg == "--help" || arg == "-help" || arg == "-h" || arg == "--helpshort") return true;
  }
  return false;
}

bool AsksForVersion(const std::vector<char*>& args) {
  for (size_t i = 1; i < args.size(); ++i) {
    const absl::string_view arg = args[i];
    if (arg == "--version" || arg == "-version") return true;
  }
  return false;
}

// absl's --help exits 1; asking for help is not an error.
void PrintHelp() {
  std::map<std::string, const absl::CommandLineFlag*> flags;  // sorted by name
  for (const auto& [name, flag] : absl::GetAllFlags()) {
    if (IsOurFlagFile(flag->Filename())) flags[std::string(name)] = flag;
  }
  std::cout << absl::ProgramUsageMessage() << "\n\nFlags (--name=value; dashes or underscores):\n";
  for (const auto& [name, flag] : flags) {
    std::cout << "  --" << name << "  " << flag->Help() << " (default: \"" << flag->DefaultValue()
              << "\")\n";
  }
  std::cout << "  --version  print \"mspddp-server " MSPDDP_VERSION "\" and exit\n";
}

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "mspddp-server: gRPC trajectory planning service (MSPDDP). SIGTERM/SIGINT/SIGHUP drain "
      "it.\n"
      "Usage: mspddp-server [--flag=value ...]");
  absl::FlagsUsageConfig usage;
  usage.contains_helpshort_flags = IsOurFlagFile;
  usage.contains_help_flags = IsOurFlagFile;
  // absl's own --version would print its "Debug build" line and no version.
  usage.version_string = [] { return std::string("mspddp-server " MSPDDP_VERSION "\n"); };
  absl::SetFlagsUsageConfig(usage);
  std::vector<std::string> storage;
  std::vector<char*> args = NormalizeFlagNames(argc, argv, &storage);
  if (AsksForHelp(args)) {
    PrintHelp();
    return EXIT_SUCCESS;
  }
  if (AsksForVersion(args)) {
    std::cout << "mspddp-server " << MSPDDP_VERSION << "\n";
    return EXIT_SUCCESS;
  }
  absl::ParseCommandLine(static_cast<int>(args.size()), args.data());
  // First, so that every line (errors about the other flags too) has the format asked for.
  const absl::StatusOr<mspddp::server::LogFormat> log_format =
      mspddp::server::ParseLogFormat(absl::GetFlag(FLAGS_log_format));
  if (!log_format.ok()) {
    spdlog::error("{}", std::string(log_format.status().message()));
    return EXIT_FAILURE;
  }
  mspddp::server::UseLogFormat(*log_format);
  // Debian's Abseil checks every absl::Mutex lock (gRPC's, thousands per second under load) for
  // lock-order cycles, a debugging aid seen at ~1.5 % of the server's CPU; our own locks are
  // std::mutex.
  absl::SetMutexDeadlockDetectionMode(absl::OnDeadlockCycle::kIgnore);

  // Block the signals before any thread exists so that only sigwait below receives them.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  // A hang-up (a closed terminal, a supervisor's reload) would otherwise end the process at once,
  // without a drain; there is nothing to reload (certificates are read at start).
  sigaddset(&signals, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  // Each connection holds a descriptor; at the soft limit gRPC 1.51 stops accepting for good.
  const mspddp::server::OpenFileLimit open_files = mspddp::server::RaiseOpenFileLimit();
  if (open_files.after != open_files.before) {
    spdlog::info("raised the soft limit on open files (RLIMIT_NOFILE) from {} to {} (the hard one)",
                 open_files.before, open_files.after);
  } else if (open_files.after >= 0 && open_files.after < open_files.hard) {
    spdlog::warn("could not raise the soft limit on open files (RLIMIT_NOFILE) from {} to {}",
                 open_files.before, open_files.hard);
  }

  mspddp::server::ServerConfig config;
  config.listen_address = absl::GetFlag(FLAGS_listen);
  config.workers = absl::GetFlag(FLAGS_workers);
  config.max_queue = absl::GetFlag(FLAGS_max_queue);
  config.limits.max_waypoints = absl::GetFlag(FLAGS_max_waypoints);
  config.limits.max_steps_per_segment = absl::GetFlag(FLAGS_max_steps);
  config.limits.max_total_steps = absl::GetFlag(FLAGS_max_total_steps);
  config.max_request_bytes = absl::GetFlag(FLAGS_max_request_bytes);
  config.limits.max_solve_s = absl::GetFlag(FLAGS_max_solve_s);
  config.max_send_s = absl::GetFlag(FLAGS_max_send_s);
  config.memory_budget_mb = absl::GetFlag(FLAGS_memory_budget_mb);
  if (config.memory_budget_mb < 0) {
    spdlog::error("--memory_budget_mb must be >= 0 (0: no budget), got {}",
                  config.memory_budget_mb);
    return EXIT_FAILURE;
  }
  config.tls_cert_file = absl::GetFlag(FLAGS_tls_cert);
  config.tls_key_file = absl::GetFlag(FLAGS_tls_key);
  config.tls_client_ca_file = absl::GetFlag(FLAGS_tls_client_ca);
  config.grace_s = absl::GetFlag(FLAGS_grace);
  config.drain_linger_s = absl::GetFlag(FLAGS_drain_linger);
  config.default_progress_every = absl::GetFlag(FLAGS_progress_every);
  config.instance_id = absl::GetFlag(FLAGS_instance_id);
  config.max_connection_age_s = absl::GetFlag(FLAGS_max_connection_age);
  config.max_connection_age_grace_s = absl::GetFlag(FLAGS_max_connection_age_grace);
  config.metrics_listen = absl::GetFlag(FLAGS_metrics_listen);
  config.health_listen = absl::GetFlag(FLAGS_health_listen);
  config.max_concurrent_streams = absl::GetFlag(FLAGS_max_concurrent_streams);
  config.reflection = absl::GetFlag(FLAGS_reflection);
  config.accept_check_s = absl::GetFlag(FLAGS_accept_check_s);
  // spdlog's from_str maps any unknown name to "off": check the name first.
  const std::string log_level = absl::GetFlag(FLAGS_log_level);
  const auto level = spdlog::level::from_str(log_level);
  if (level == spdlog::level::off && log_level != "off") {
    spdlog::error("--log_level must be trace, debug, info, warn, error, critical or off (got '{}')",
                  log_level);
    return EXIT_FAILURE;
  }
  spdlog::set_level(level);
  if (config.listen_address.empty()) {
    spdlog::error("--listen must not be empty");
    return EXIT_FAILURE;
  }

  auto server = mspddp::server::PlannerServer::Start(config);
  if (!server.ok()) {
    spdlog::error("cannot start: {}", server.status().ToString());
    return EXIT_FAILURE;
  }
  // A signal, or gRPC no longer accepting connections (looked at every second).
  constexpr int kNotAccepting = 3;
  int exit_code = EXIT_SUCCESS;
  while (true) {
    const timespec second{1, 0};
    const int signal_number = sigtimedwait(&signals, nullptr, &second);
    if (signal_number > 0) {
      spdlog::info("received signal {}", signal_number);
      break;
    }
    if ((*server)->accepting_stopped()) {
      spdlog::error("not accepting connections: draining, then exit {}", kNotAccepting);
      exit_code = kNotAccepting;
      break;
    }
  }
  (*server)->Shutdown();
  (*server)->Wait();
  server->reset();
  return exit_code;
}
