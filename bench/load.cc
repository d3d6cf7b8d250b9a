// bench_load: a gRPC load generator for mspddp-server. Keeps --concurrency PlanTrajectory calls in
// flight (callback API: no thread per call, the client shares the cores with the server), each
// with the same mission, until --calls or --duration_s is reached, and reports plans/s, end-to-end
// latency percentiles, counts by RPC status and by PlanResult.status, and the server's own
// solve_time_ms / queue_time_ms medians. Uses only the wire contract (mspddp_proto). See
// docs/load.md and scripts/load.sh.
//
// Several servers: --target ipv4:127.0.0.1:P1,127.0.0.1:P2,... with --lb_policy round_robin
// (scripts/load_cluster.sh). --retry_unavailable adds a client retry policy for UNAVAILABLE to the
// channel's service config. The measured phase also reports a time series (completed and failed
// calls per --bucket_ms, by end time) and the first and last failure, so that a server killed
// mid-run can be costed.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "google/protobuf/util/json_util.h"
#include "grpcpp/grpcpp.h"
#include "mspddp/planner/v1/planner.grpc.pb.h"
#include "nlohmann/json.hpp"

ABSL_FLAG(std::string, target, "",
          "server address HOST:PORT, or several as ipv4:127.0.0.1:P1,127.0.0.1:P2 (or "
          "ipv6:[::1]:P1,[::1]:P2); loopback only: 127.x.x.x, localhost, [::1]");
ABSL_FLAG(std::string, lb_policy, "",
          "client load-balancing policy in the service config: round_robin or pick_first; empty "
          "= gRPC's default (pick_first)");
ABSL_FLAG(bool, retry_unavailable, false,
          "adds a retryPolicy for UNAVAILABLE to the service config");
ABSL_FLAG(int, retry_max_attempts, 4, "retryPolicy.maxAttempts, the first attempt included [2, 5]");
ABSL_FLAG(double, retry_initial_backoff_s, 0.1, "retryPolicy.initialBackoff in seconds");
ABSL_FLAG(double, retry_max_backoff_s, 1, "retryPolicy.maxBackoff in seconds");
ABSL_FLAG(double, retry_backoff_multiplier, 2, "retryPolicy.backoffMultiplier");
ABSL_FLAG(int, retry_max_tokens, 0,
          "with --retry_unavailable: retryThrottling {maxTokens N, tokenRatio 0.1}; 0 = none. "
          "Retries stop while the tokens are at or below N/2, and each failed attempt takes one, "
          "so N must be well above twice the calls that one server's death fails at once");
ABSL_FLAG(int, bucket_ms, 100, "width of the time series' buckets (measured phase), ms");
ABSL_FLAG(std::string, mission, "", "PlanRequest in protobuf JSON (e.g. examples/missions/...)");
ABSL_FLAG(int, concurrency, 1, "calls in flight at once");
ABSL_FLAG(int64_t, calls, 2000, "measured calls (stops at this or --duration_s, whichever first)");
ABSL_FLAG(double, duration_s, 30, "longest measured phase in seconds");
ABSL_FLAG(int, progress_every, 0,
          "progress interval in iterations; 0 = off (sends 2^32-1: the server clamps it to 2^30 "
          "iterations, never reached); -1 = the server's default (sends 0)");
ABSL_FLAG(int64_t, warmup, 100, "calls made (same concurrency) and discarded before measuring");
ABSL_FLAG(double, call_deadline_s, 10, "deadline of each call");
ABSL_FLAG(int, channels, 1, "TCP connections; calls are spread over them round robin");
ABSL_FLAG(std::string, json, "", "also write the results as JSON to this file ('-' = stdout)");
ABSL_FLAG(std::string, label, "", "free text copied into the JSON output");
ABSL_FLAG(bool, omit_trajectory, false,
          "sets PlanRequest.omit_trajectory: results without trajectory points");

namespace {

namespace pb = ::mspddp::planner::v1;
using Clock = std::chrono::steady_clock;

double MsBetween(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}

struct Config {
  std::string target;
  int concurrency = 1;
  int64_t calls = 0;
  double duration_s = 0;
  int progress_every = 0;
  int64_t warmup = 0;
  double call_deadline_s = 0;
  int channels = 1;
  std::string lb_policy;
  bool retry_unavailable = false;
  int retry_max_attempts = 0;
  double retry_initial_backoff_s = 0, retry_max_backoff_s = 0, retry_backoff_multiplier = 0;
  int retry_max_tokens = 0;
  int bucket_ms = 100;
};

// One finished call as the client saw it.
struct CallRecord {
  double latency_ms = 0;
  grpc::StatusCode rpc_code = grpc::StatusCode::UNKNOWN;
  int plan_status = -1;  // PlanStatus, -1 = no result received
  double solve_ms = 0;
  double queue_ms = 0;
  int progress_events = 0;
  bool got_message = false;  // at least one PlanEvent arrived
  double end_ms = 0;         // since the phase began
  std::string error;         // the status message of a failed call
};

bool IsIpv4Loopback(const std::string& host) {
  in_addr address{};
  return inet_pton(AF_INET, host.c_str(), &address) == 1 && (ntohl(address.s_addr) >> 24) == 127;
}

bool IsIpv6Loopback(const std::string& bracketed) {
  if (bracketed.size() < 3 || bracketed.front() != '[' || bracketed.back() != ']') return false;
  in6_addr address{};
  return inet_pton(AF_INET6, bracketed.substr(1, bracketed.size() - 2).c_str(), &address) == 1 &&
         IN6_IS_ADDR_LOOPBACK(&address);
}

enum class HostKind { kAny, kIpv4, kIpv6 };

// HOST:PORT with a loopback HOST (of the given kind) and a numeric PORT in [1, 65535].
bool IsLoopbackAddress(const std::string& address, HostKind kind) {
  const size_t colon = address.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == address.size()) return false;
  const std::string host = address.substr(0, colon), port = address.substr(colon + 1);
  if (port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos) return false;
  if (const int number = std::atoi(port.c_str()); number < 1 || number > 65535) return false;
  switch (kind) {
    case HostKind::kIpv4:
      return IsIpv4Loopback(host);
    case HostKind::kIpv6:
      return IsIpv6Loopback(host);
    case HostKind::kAny:
      return host == "localhost" || IsIpv4Loopback(host) || IsIpv6Loopback(host);
  }
  return false;
}

// One loopback HOST:PORT, or gRPC's static address lists "ipv4:A1,A2,..." / "ipv6:A1,A2,..." in
// which every address is a loopback literal of that family (no names, nothing left to resolve).
bool IsLoopbackTarget(const std::string& target) {
  HostKind kind = HostKind::kAny;
  std::string list = target;
  for (const auto& [scheme, scheme_kind] :
       {std::pair<std::string, HostKind>{"ipv4:", HostKind::kIpv4}, {"ipv6:", HostKind::kIpv6}}) {
    if (target.rfind(scheme, 0) == 0) {
      kind = scheme_kind;
      list = target.substr(scheme.size());
    }
  }
  if (kind == HostKind::kAny) return IsLoopbackAddress(target, kind);
  const std::vector<std::string> addresses = absl::StrSplit(list, ',');
  if (addresses.empty() || addresses.size() > 64) return false;
  for (const std::string& address : addresses) {
    if (!IsLoopbackAddress(address, kind)) return false;
  }
  return true;
}

absl::Status Check(bool ok, const std::string& message) {
  return ok ? absl::OkStatus() : absl::InvalidArgumentError(message);
}

absl::StatusOr<Config> ReadConfig() {
  Config c;
  c.target = absl::GetFlag(FLAGS_target);
  c.concurrency = absl::GetFlag(FLAGS_concurrency);
  c.calls = absl::GetFlag(FLAGS_calls);
  c.duration_s = absl::GetFlag(FLAGS_duration_s);
  c.progress_every = absl::GetFlag(FLAGS_progress_every);
  c.warmup = absl::GetFlag(FLAGS_warmup);
  c.call_deadline_s = absl::GetFlag(FLAGS_call_deadline_s);
  c.channels = absl::GetFlag(FLAGS_channels);
  c.lb_policy = absl::GetFlag(FLAGS_lb_policy);
  c.retry_unavailable = absl::GetFlag(FLAGS_retry_unavailable);
  c.retry_max_attempts = absl::GetFlag(FLAGS_retry_max_attempts);
  c.retry_initial_backoff_s = absl::GetFlag(FLAGS_retry_initial_backoff_s);
  c.retry_max_backoff_s = absl::GetFlag(FLAGS_retry_max_backoff_s);
  c.retry_backoff_multiplier = absl::GetFlag(FLAGS_retry_backoff_multiplier);
  c.retry_max_tokens = absl::GetFlag(FLAGS_retry_max_tokens);
  c.bucket_ms = absl::GetFlag(FLAGS_bucket_ms);
  const absl::Status checks[] = {
      Check(IsLoopbackTarget(c.target),
            "--target must be a loopback HOST:PORT (127.x.x.x, localhost or [::1]) or "
            "ipv4:127.x.x.x:P1,127.x.x.x:P2,... / ipv6:[::1]:P1,[::1]:P2,..."),
      Check(c.lb_policy.empty() || c.lb_policy == "round_robin" || c.lb_policy == "pick_first",
            "--lb_policy must be round_robin, pick_first or empty"),
      // gRPC clamps maxAttempts above 5 to 5 and rejects a service config with fewer than 2.
      Check(c.retry_max_attempts >= 2 && c.retry_max_attempts <= 5,
            "--retry_max_attempts must be in [2, 5]"),
      Check(c.retry_initial_backoff_s >= 0.001 && c.retry_initial_backoff_s <= 60 &&
                c.retry_max_backoff_s >= c.retry_initial_backoff_s && c.retry_max_backoff_s <= 60,
            "--retry_initial_backoff_s must be in [0.001, 60] and --retry_max_backoff_s in "
            "[--retry_initial_backoff_s, 60]"),
      Check(c.retry_backoff_multiplier > 0 && c.retry_backoff_multiplier <= 10,
            "--retry_backoff_multiplier must be in (0, 10]"),
      Check(c.retry_max_tokens >= 0 && c.retry_max_tokens <= 1000,
            "--retry_max_tokens must be in [0, 1000]"),
      Check(c.bucket_ms >= 1 && c.bucket_ms <= 60'000, "--bucket_ms must be in [1, 60000]"),
      Check(c.concurrency >= 1 && c.concurrency <= 1024, "--concurrency must be in [1, 1024]"),
      Check(c.calls >= 1 && c.calls <= 10'000'000, "--calls must be in [1, 10000000]"),
      Check(c.duration_s > 0 && c.duration_s <= 3600, "--duration_s must be in (0, 3600]"),
      Check(c.progress_every >= -1, "--progress_every must be >= -1"),
      Check(c.warmup >= 0 && c.warmup <= 1'000'000, "--warmup must be in [0, 1000000]"),
      Check(c.call_deadline_s > 0 && c.call_deadline_s <= 600,
            "--call_deadline_s must be in (0, 600]"),
      Check(c.channels >= 1 && c.channels <= 64, "--channels must be in [1, 64]"),
  };
  for (const absl::Status& status : checks) {
    if (!status.ok()) return status;
  }
  return c;
}

absl::StatusOr<pb::PlanRequest> ReadMission(const std::string& path, int progress_every) {
  std::ifstream file(path);
  if (!file) return absl::NotFoundError(absl::StrCat("--mission: cannot read '", path, "'"));
  std::stringstream text;
  text << file.rdbuf();
  pb::PlanRequest request;
  const auto parsed = google::protobuf::util::JsonStringToMessage(text.str(), &request);
  if (!parsed.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("--mission: '", path, "' is not a PlanRequest: ", parsed.ToString()));
  }
  // 0 on the wire means the server's default (every iteration unless --progress_every is set on
  // the server), so "off" is the largest interval instead.
  if (progress_every == 0) request.set_progress_every(UINT32_MAX);
  if (progress_every == -1) request.set_progress_every(0);
  if (progress_every > 0) request.set_progress_every(static_cast<uint32_t>(progress_every));
  if (absl::GetFlag(FLAGS_omit_trajectory)) request.set_omit_trajectory(true);
  return request;
}

// The calls of one phase (warmup or measured): hands out tickets, collects records.
class Phase {
 public:
  Phase(const Config& config, const pb::PlanRequest& request, int64_t max_calls)
      : config_(config), request_(request), max_calls_(max_calls) {
    records_.reserve(static_cast<size_t>(max_calls));
  }

  const pb::PlanRequest& request() const { return request_; }
  const Config& config() const { return config_; }

  void Begin(Clock::time_point stop_at) {
    start_ = Clock::now();
    start_unix_ms_ = std::chrono::duration<double, std::milli>(
                         std::chrono::system_clock::now().time_since_epoch())
                         .count();
    stop_at_ = stop_at;
  }

  Clock::time_point start() const { return start_; }
  double start_unix_ms() const { return start_unix_ms_; }

  // True if the caller may start one more call.
  bool TakeTicket() {
    if (Clock::now() >= stop_at_) return false;
    return issued_.fetch_add(1) < max_calls_;
  }

  void AddSlot() {
    std::lock_guard lock(mu_);
    ++active_slots_;
  }

  // A call ended; when its slot gets no new ticket the slot closes.
  void Record(const CallRecord& record, bool slot_closes) {
    std::lock_guard lock(mu_);
    records_.push_back(record);
    last_done_ = Clock::now();
    if (slot_closes && --active_slots_ == 0) done_.notify_all();
  }

  void WaitAll() {
    std::unique_lock lock(mu_);
    done_.wait(lock, [this] { return active_slots_ == 0; });
  }

  double wall_s() const { return MsBetween(start_, last_done_) / 1e3; }
  const std::vector<CallRecord>& records() const { return records_; }

 private:
  const Config& config_;
  const pb::PlanRequest& request_;
  const int64_t max_calls_;
  Clock::time_point start_, stop_at_, last_done_;
  double start_unix_ms_ = 0;
  std::atomic<int64_t> issued_{0};
  std::mutex mu_;
  std::condition_variable done_;
  int active_slots_ = 0;
  std::vector<CallRecord> records_;
};

// One PlanTrajectory call. Deletes itself when done and starts its slot's next call.
class LoadCall final : public grpc::ClientReadReactor<pb::PlanEvent> {
 public:
  LoadCall(Phase* phase, pb::TrajectoryPlanner::Stub* stub) : phase_(phase), stub_(stub) {
    start_ = Clock::now();
    context_.set_deadline(
        std::chrono::system_clock::now() +
        std::chrono::microseconds(static_cast<int64_t>(phase->config().call_deadline_s * 1e6)));
    stub->async()->PlanTrajectory(&context_, &phase->request(), this);
    StartRead(&event_);
    StartCall();
  }

  void OnReadDone(bool ok) override {
    if (!ok) return;
    record_.got_message = true;
    if (event_.has_result()) {
      const pb::PlanResult& result = event_.result();
      record_.plan_status = result.status();
      record_.solve_ms = result.solve_time_ms();
      record_.queue_ms = result.queue_time_ms();
    } else if (event_.has_progress()) {
      ++record_.progress_events;
    }
    StartRead(&event_);
  }

  void OnDone(const grpc::Status& status) override {
    const Clock::time_point now = Clock::now();
    record_.latency_ms = MsBetween(start_, now);
    record_.end_ms = MsBetween(phase_->start(), now);
    record_.rpc_code = status.error_code();
    if (!status.ok()) record_.error = status.error_message();
    Phase* phase = phase_;
    pb::TrajectoryPlanner::Stub* stub = stub_;
    const CallRecord record = record_;
    delete this;  // before Record: the last Record lets main tear the channel down
    const bool next = phase->TakeTicket();
    phase->Record(record, !next);
    if (next) new LoadCall(phase, stub);
  }

 private:
  Phase* const phase_;
  pb::TrajectoryPlanner::Stub* const stub_;
  grpc::ClientContext context_;
  pb::PlanEvent event_;
  CallRecord record_;
  Clock::time_point start_;
};

double CpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  auto seconds = [](const timeval& t) { return t.tv_sec + t.tv_usec / 1e6; };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

struct PhaseResult {
  std::vector<CallRecord> records;
  double wall_s = 0;
  double client_cpu_s = 0;
  double start_unix_ms = 0;
};

// `name` is printed (and flushed) as the phase begins: scripts/load_cluster.sh waits for
// "measured phase started" before it times the kill of a server.
PhaseResult RunPhase(const Config& config, const pb::PlanRequest& request,
                     const std::vector<std::unique_ptr<pb::TrajectoryPlanner::Stub>>& stubs,
                     int64_t max_calls, double duration_s, const char* name) {
  Phase phase(config, request, max_calls);
  const double cpu_before = CpuSeconds();
  phase.Begin(Clock::now() + std::chrono::microseconds(static_cast<int64_t>(duration_s * 1e6)));
  std::printf("bench_load: %s phase started\n", name);
  std::fflush(stdout);
  // Count every slot before any call can finish, so that the count cannot reach 0 early.
  std::vector<pb::TrajectoryPlanner::Stub*> starts;
  for (int slot = 0; slot < config.concurrency && phase.TakeTicket(); ++slot) {
    phase.AddSlot();
    starts.push_back(stubs[slot % stubs.size()].get());
  }
  for (pb::TrajectoryPlanner::Stub* stub : starts) new LoadCall(&phase, stub);
  if (!starts.empty()) phase.WaitAll();
  PhaseResult result;
  result.records = phase.records();
  result.wall_s = starts.empty() ? 0 : phase.wall_s();
  result.client_cpu_s = CpuSeconds() - cpu_before;
  result.start_unix_ms = phase.start_unix_ms();
  return result;
}

double Percentile(std::vector<double> values, double fraction) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const size_t index = std::min(values.size() - 1, static_cast<size_t>(fraction * values.size()));
  return values[index];
}

// gRPC's status codes are Abseil's, names included.
std::string CodeName(grpc::StatusCode code) {
  return absl::StatusCodeToString(static_cast<absl::StatusCode>(code));
}

std::string PlanStatusName(int status) {
  if (status < 0) return "NO_RESULT";
  return pb::PlanStatus_Name(static_cast<pb::PlanStatus>(status));
}

struct Summary {
  int64_t calls = 0, ok = 0;
  double plans_per_s = 0;
  double p50_ms = 0, p90_ms = 0, p99_ms = 0, mean_ms = 0, max_ms = 0;
  double solve_p50_ms = 0, queue_p50_ms = 0;
  double progress_per_call = 0;
  double client_cpu_pct = 0;
  double wall_s = 0;
  std::map<std::string, int64_t> by_rpc_code, by_plan_status;
  // Failed calls (RPC status not OK, or OK without a result), by status message: at most
  // kMaxErrorMessages distinct messages, the rest counted under "(other)".
  std::map<std::string, int64_t> by_error;
  // The measured phase by call end time: per bucket, calls that succeeded and calls that failed.
  std::vector<int64_t> series_ok, series_failed;
  double first_failure_ms = -1, last_failure_ms = -1;  // since the phase began; -1 = none
  // Failed calls that had received a PlanEvent first (gRPC retries no call past its first
  // response), and the latencies of the first kMaxFailedLatencies failed calls.
  int64_t failed_after_message = 0;
  std::vector<double> failed_latency_ms;
  double start_unix_ms = 0;
};

constexpr size_t kMaxErrorMessages = 8;
constexpr size_t kMaxFailedLatencies = 32;

Summary Summarize(const PhaseResult& phase, int bucket_ms) {
  const double width_ms = bucket_ms;
  Summary s;
  std::vector<double> latency, solve, queue;
  int64_t progress = 0;
  for (const CallRecord& r : phase.records) {
    ++s.calls;
    ++s.by_rpc_code[CodeName(r.rpc_code)];
    ++s.by_plan_status[PlanStatusName(r.plan_status)];
    progress += r.progress_events;
    const size_t bucket = static_cast<size_t>(std::max(0.0, r.end_ms) / width_ms);
    if (s.series_ok.size() <= bucket) {
      s.series_ok.resize(bucket + 1, 0);
      s.series_failed.resize(bucket + 1, 0);
    }
    if (r.rpc_code != grpc::StatusCode::OK || r.plan_status < 0) {
      ++s.series_failed[bucket];
      if (s.first_failure_ms < 0 || r.end_ms < s.first_failure_ms) s.first_failure_ms = r.end_ms;
      if (r.got_message) ++s.failed_after_message;
      if (s.failed_latency_ms.size() < kMaxFailedLatencies) {
        s.failed_latency_ms.push_back(r.latency_ms);
      }
      s.last_failure_ms = std::max(s.last_failure_ms, r.end_ms);
      const std::string message = r.error.empty() ? "(OK without a result)" : r.error;
      if (s.by_error.count(message) > 0 || s.by_error.size() < kMaxErrorMessages) {
        ++s.by_error[message];
      } else {
        ++s.by_error["(other)"];
      }
      continue;
    }
    ++s.series_ok[bucket];
    ++s.ok;
    latency.push_back(r.latency_ms);
    solve.push_back(r.solve_ms);
    queue.push_back(r.queue_ms);
    s.mean_ms += r.latency_ms;
    s.max_ms = std::max(s.max_ms, r.latency_ms);
  }
  s.start_unix_ms = phase.start_unix_ms;
  s.wall_s = phase.wall_s;
  s.plans_per_s = phase.wall_s > 0 ? s.ok / phase.wall_s : 0;
  s.p50_ms = Percentile(latency, 0.50);
  s.p90_ms = Percentile(latency, 0.90);
  s.p99_ms = Percentile(latency, 0.99);
  s.mean_ms = s.ok > 0 ? s.mean_ms / s.ok : 0;
  s.solve_p50_ms = Percentile(solve, 0.50);
  s.queue_p50_ms = Percentile(queue, 0.50);
  s.progress_per_call = s.calls > 0 ? static_cast<double>(progress) / s.calls : 0;
  s.client_cpu_pct = phase.wall_s > 0 ? 100 * phase.client_cpu_s / phase.wall_s : 0;
  return s;
}

std::string Counts(const std::map<std::string, int64_t>& counts) {
  std::vector<std::string> parts;
  for (const auto& [name, count] : counts) parts.push_back(absl::StrFormat("%s=%d", name, count));
  return absl::StrJoin(parts, " ");
}

// The channel's service config: the load-balancing policy and the retry policy, or "" for none.
// Field names and forms as gRPC 1.51 parses them (retry_service_config.cc): durations are strings
// in seconds with an "s", maxAttempts in [2, 5], retryableStatusCodes non-empty.
std::string ServiceConfigJson(const Config& c) {
  nlohmann::ordered_json config = nlohmann::ordered_json::object();
  if (!c.lb_policy.empty()) {
    config["loadBalancingConfig"] = {{{c.lb_policy, nlohmann::ordered_json::object()}}};
  }
  if (c.retry_unavailable) {
    nlohmann::ordered_json method;
    method["name"] = {{{"service", pb::TrajectoryPlanner::service_full_name()}}};
    method["retryPolicy"] = {
        {"maxAttempts", c.retry_max_attempts},
        {"initialBackoff", absl::StrFormat("%.3fs", c.retry_initial_backoff_s)},
        {"maxBackoff", absl::StrFormat("%.3fs", c.retry_max_backoff_s)},
        {"backoffMultiplier", c.retry_backoff_multiplier},
        {"retryableStatusCodes", {"UNAVAILABLE"}}};
    config["methodConfig"] = {method};
    if (c.retry_max_tokens > 0) {
      config["retryThrottling"] = {{"maxTokens", c.retry_max_tokens}, {"tokenRatio", 0.1}};
    }
  }
  return config.empty() ? "" : config.dump();
}

void PrintTable(const Config& c, const Summary& s) {
  std::printf("%4s %7s %7s %9s %8s %8s %8s %9s %9s %10s %8s %8s\n", "C", "calls", "ok", "plans/s",
              "p50_ms", "p90_ms", "p99_ms", "solve_ms", "queue_ms", "p50-solve", "prog/call",
              "cli_cpu%");
  std::printf("%4d %7lld %7lld %9.1f %8.3f %8.3f %8.3f %9.3f %9.3f %10.3f %8.1f %8.1f\n",
              c.concurrency, static_cast<long long>(s.calls), static_cast<long long>(s.ok),
              s.plans_per_s, s.p50_ms, s.p90_ms, s.p99_ms, s.solve_p50_ms, s.queue_p50_ms,
              s.p50_ms - s.solve_p50_ms, s.progress_per_call, s.client_cpu_pct);
  std::printf("rpc status: %s\nplan status: %s\n", Counts(s.by_rpc_code).c_str(),
              Counts(s.by_plan_status).c_str());
  if (s.calls == s.ok) return;
  std::printf(
      "failed: %lld calls (%lld after a first PlanEvent), first at %.1f ms, last at %.1f ms "
      "(since the phase began); latency of the failed calls, ms: %s\n",
      static_cast<long long>(s.calls - s.ok), static_cast<long long>(s.failed_after_message),
      s.first_failure_ms, s.last_failure_ms,
      absl::StrJoin(s.failed_latency_ms, " ", [](std::string* out, double ms) {
        absl::StrAppendFormat(out, "%.1f", ms);
      }).c_str());
  for (const auto& [message, count] : s.by_error) {
    std::printf("  %lld x %s\n", static_cast<long long>(count), message.c_str());
  }
  std::printf(
      "per %d ms (ok/failed), the buckets from one before the first failure to one after "
      "the last:",
      c.bucket_ms);
  const size_t first = static_cast<size_t>(s.first_failure_ms / c.bucket_ms);
  const size_t last = static_cast<size_t>(s.last_failure_ms / c.bucket_ms);
  for (size_t b = first > 0 ? first - 1 : 0; b <= last + 1 && b < s.series_ok.size(); ++b) {
    std::printf(" [%zu] %lld/%lld", b, static_cast<long long>(s.series_ok[b]),
                static_cast<long long>(s.series_failed[b]));
  }
  std::printf("\n");
}

std::string ToJson(const Config& c, const Summary& s, const std::string& label) {
  const nlohmann::ordered_json row = {{"label", label},
                                      {"target", c.target},
                                      {"concurrency", c.concurrency},
                                      {"channels", c.channels},
                                      {"progress_every", c.progress_every},
                                      {"calls", s.calls},
                                      {"ok", s.ok},
                                      {"wall_s", s.wall_s},
                                      {"plans_per_s", s.plans_per_s},
                                      {"p50_ms", s.p50_ms},
                                      {"p90_ms", s.p90_ms},
                                      {"p99_ms", s.p99_ms},
                                      {"mean_ms", s.mean_ms},
                                      {"max_ms", s.max_ms},
                                      {"solve_p50_ms", s.solve_p50_ms},
                                      {"queue_p50_ms", s.queue_p50_ms},
                                      {"progress_per_call", s.progress_per_call},
                                      {"client_cpu_pct", s.client_cpu_pct},
                                      {"by_rpc_code", s.by_rpc_code},
                                      {"by_plan_status", s.by_plan_status},
                                      {"lb_policy", c.lb_policy},
                                      {"retry_unavailable", c.retry_unavailable},
                                      {"service_config", ServiceConfigJson(c)},
                                      {"start_unix_ms", s.start_unix_ms},
                                      {"first_failure_ms", s.first_failure_ms},
                                      {"last_failure_ms", s.last_failure_ms},
                                      {"failed_after_message", s.failed_after_message},
                                      {"failed_latency_ms", s.failed_latency_ms},
                                      {"by_error", s.by_error},
                                      {"bucket_ms", c.bucket_ms},
                                      {"series_ok", s.series_ok},
                                      {"series_failed", s.series_failed}};
  // One line; an error message that is not UTF-8 is kept with its bad bytes replaced.
  return row.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

absl::Status WriteJson(const std::string& path, const std::string& json) {
  if (path == "-") {
    std::fputs(json.c_str(), stdout);
    return absl::OkStatus();
  }
  std::ofstream out(path);
  out << json;
  out.close();
  if (!out) return absl::UnavailableError(absl::StrCat("--json: cannot write '", path, "'"));
  return absl::OkStatus();
}

// Fails early and clearly when nothing listens, instead of a phase of UNAVAILABLE calls.
absl::StatusOr<pb::ServerInfo> FetchServerInfo(pb::TrajectoryPlanner::Stub* stub) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
  context.set_wait_for_ready(true);
  pb::ServerInfo info;
  const grpc::Status status = stub->GetServerInfo(&context, pb::GetServerInfoRequest(), &info);
  if (!status.ok()) {
    return absl::UnavailableError(
        absl::StrCat("--target: GetServerInfo failed: ", status.error_message()));
  }
  return info;
}

std::vector<std::unique_ptr<pb::TrajectoryPlanner::Stub>> MakeStubs(const Config& c) {
  std::vector<std::unique_ptr<pb::TrajectoryPlanner::Stub>> stubs;
  const std::string service_config = ServiceConfigJson(c);
  for (int i = 0; i < c.channels; ++i) {
    grpc::ChannelArguments args;
    // Separate connections per channel rather than one shared subchannel.
    args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
    args.SetInt("mspddp.bench_load.channel", i);
    // The default service config: the static ipv4:/ipv6: resolvers give none of their own.
    if (!service_config.empty()) args.SetServiceConfigJSON(service_config);
    stubs.push_back(pb::TrajectoryPlanner::NewStub(
        grpc::CreateCustomChannel(c.target, grpc::InsecureChannelCredentials(), args)));
  }
  return stubs;
}

int Fail(const absl::Status& status) {
  std::fprintf(stderr, "bench_load: %s\n", std::string(status.message()).c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "bench_load --target 127.0.0.1:PORT|ipv4:127.0.0.1:P1,127.0.0.1:P2,... --mission FILE "
      "[--lb_policy round_robin] [--retry_unavailable] [--concurrency C] [--calls N] "
      "[--duration_s D] [--progress_every K] [--warmup W] [--json FILE]");
  absl::ParseCommandLine(argc, argv);
  absl::StatusOr<Config> config = ReadConfig();
  if (!config.ok()) return Fail(config.status());
  absl::StatusOr<pb::PlanRequest> request =
      ReadMission(absl::GetFlag(FLAGS_mission), config->progress_every);
  if (!request.ok()) return Fail(request.status());

  const auto stubs = MakeStubs(*config);
  absl::StatusOr<pb::ServerInfo> info = FetchServerInfo(stubs[0].get());
  if (!info.ok()) return Fail(info.status());
  std::printf(
      "server %s: %u workers, queue %u, default progress every %u; request progress_every"
      " %u\n",
      info->instance_id().c_str(), info->workers(), info->limits().max_queue(),
      info->default_progress_every(), request->progress_every());
  const std::string service_config = ServiceConfigJson(*config);
  std::printf("service config: %s\n", service_config.empty() ? "(none)" : service_config.c_str());

  if (config->warmup > 0) {
    RunPhase(*config, *request, stubs, config->warmup, config->duration_s, "warmup");
  }
  const PhaseResult measured =
      RunPhase(*config, *request, stubs, config->calls, config->duration_s, "measured");
  const Summary summary = Summarize(measured, config->bucket_ms);
  PrintTable(*config, summary);
  const std::string json_path = absl::GetFlag(FLAGS_json);
  if (!json_path.empty()) {
    const absl::Status written =
        WriteJson(json_path, ToJson(*config, summary, absl::GetFlag(FLAGS_label)));
    if (!written.ok()) return Fail(written);
  }
  return summary.ok == summary.calls ? 0 : 1;
}
