// bench_load: a gRPC load generator for mspddp-server. Keeps --concurrency PlanTrajectory calls in
// flight (callback API: no thread per call, the client shares the cores with the server), each
// with the same mission, until --calls or --duration_s is reached, and reports plans/s, end-to-end
// latency percentiles, counts by RPC status and by PlanResult.status, and the server's own
// solve_time_ms / queue_time_ms medians. Uses only the wire contract (mspddp_proto). See
// docs/load.md and scripts/load.sh.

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
#include "google/protobuf/util/json_util.h"
#include "grpcpp/grpcpp.h"
#include "mspddp/planner/v1/planner.grpc.pb.h"

ABSL_FLAG(std::string, target, "",
          "server address HOST:PORT (loopback only: 127.x, localhost, [::1])");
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
};

// One finished call as the client saw it.
struct CallRecord {
  double latency_ms = 0;
  grpc::StatusCode rpc_code = grpc::StatusCode::UNKNOWN;
  int plan_status = -1;  // PlanStatus, -1 = no result received
  double solve_ms = 0;
  double queue_ms = 0;
  int progress_events = 0;
};

bool IsLoopbackTarget(const std::string& target) {
  const size_t colon = target.rfind(':');
  if (colon == std::string::npos || colon + 1 == target.size()) return false;
  const std::string host = target.substr(0, colon);
  return host == "localhost" || host == "[::1]" || host.rfind("127.", 0) == 0;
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
  const absl::Status checks[] = {
      Check(IsLoopbackTarget(c.target),
            "--target must be a loopback HOST:PORT (127.x.x.x, localhost or [::1])"),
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
    stop_at_ = stop_at;
  }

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
    record_.latency_ms = MsBetween(start_, Clock::now());
    record_.rpc_code = status.error_code();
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
};

PhaseResult RunPhase(const Config& config, const pb::PlanRequest& request,
                     const std::vector<std::unique_ptr<pb::TrajectoryPlanner::Stub>>& stubs,
                     int64_t max_calls, double duration_s) {
  Phase phase(config, request, max_calls);
  const double cpu_before = CpuSeconds();
  phase.Begin(Clock::now() + std::chrono::microseconds(static_cast<int64_t>(duration_s * 1e6)));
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
  double p50_ms = 0, p90_ms = 0, p99_ms = 0, mean_ms = 0;
  double solve_p50_ms = 0, queue_p50_ms = 0;
  double progress_per_call = 0;
  double client_cpu_pct = 0;
  double wall_s = 0;
  std::map<std::string, int64_t> by_rpc_code, by_plan_status;
};

Summary Summarize(const PhaseResult& phase) {
  Summary s;
  std::vector<double> latency, solve, queue;
  int64_t progress = 0;
  for (const CallRecord& r : phase.records) {
    ++s.calls;
    ++s.by_rpc_code[CodeName(r.rpc_code)];
    ++s.by_plan_status[PlanStatusName(r.plan_status)];
    progress += r.progress_events;
    if (r.rpc_code != grpc::StatusCode::OK || r.plan_status < 0) continue;
    ++s.ok;
    latency.push_back(r.latency_ms);
    solve.push_back(r.solve_ms);
    queue.push_back(r.queue_ms);
    s.mean_ms += r.latency_ms;
  }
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

std::string Counts(const std::map<std::string, int64_t>& counts, const char* separator,
                   bool quoted) {
  std::vector<std::string> parts;
  for (const auto& [name, count] : counts) {
    parts.push_back(quoted ? absl::StrFormat("\"%s\": %d", name, count)
                           : absl::StrFormat("%s=%d", name, count));
  }
  return absl::StrJoin(parts, separator);
}

void PrintTable(const Config& c, const Summary& s) {
  std::printf("%4s %7s %7s %9s %8s %8s %8s %9s %9s %10s %8s %8s\n", "C", "calls", "ok", "plans/s",
              "p50_ms", "p90_ms", "p99_ms", "solve_ms", "queue_ms", "p50-solve", "prog/call",
              "cli_cpu%");
  std::printf("%4d %7lld %7lld %9.1f %8.3f %8.3f %8.3f %9.3f %9.3f %10.3f %8.1f %8.1f\n",
              c.concurrency, static_cast<long long>(s.calls), static_cast<long long>(s.ok),
              s.plans_per_s, s.p50_ms, s.p90_ms, s.p99_ms, s.solve_p50_ms, s.queue_p50_ms,
              s.p50_ms - s.solve_p50_ms, s.progress_per_call, s.client_cpu_pct);
  std::printf("rpc status: %s\nplan status: %s\n", Counts(s.by_rpc_code, " ", false).c_str(),
              Counts(s.by_plan_status, " ", false).c_str());
}

std::string ToJson(const Config& c, const Summary& s, const std::string& label) {
  return absl::StrFormat(
      "{\"label\": \"%s\", \"target\": \"%s\", \"concurrency\": %d, \"channels\": %d, "
      "\"progress_every\": %d, \"calls\": %d, \"ok\": %d, \"wall_s\": %.6f, \"plans_per_s\": %.3f, "
      "\"p50_ms\": %.4f, \"p90_ms\": %.4f, \"p99_ms\": %.4f, \"mean_ms\": %.4f, "
      "\"solve_p50_ms\": %.4f, \"queue_p50_ms\": %.4f, \"progress_per_call\": %.3f, "
      "\"client_cpu_pct\": %.2f, \"by_rpc_code\": {%s}, \"by_plan_status\": {%s}}\n",
      label, c.target, c.concurrency, c.channels, c.progress_every, s.calls, s.ok, s.wall_s,
      s.plans_per_s, s.p50_ms, s.p90_ms, s.p99_ms, s.mean_ms, s.solve_p50_ms, s.queue_p50_ms,
      s.progress_per_call, s.client_cpu_pct, Counts(s.by_rpc_code, ", ", true),
      Counts(s.by_plan_status, ", ", true));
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
  for (int i = 0; i < c.channels; ++i) {
    grpc::ChannelArguments args;
    // Separate connections per channel rather than one shared subchannel.
    args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
    args.SetInt("mspddp.bench_load.channel", i);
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
      "bench_load --target 127.0.0.1:PORT --mission FILE [--concurrency C] [--calls N] "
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

  if (config->warmup > 0) {
    RunPhase(*config, *request, stubs, config->warmup, config->duration_s);
  }
  const PhaseResult measured =
      RunPhase(*config, *request, stubs, config->calls, config->duration_s);
  const Summary summary = Summarize(measured);
  PrintTable(*config, summary);
  const std::string json_path = absl::GetFlag(FLAGS_json);
  if (!json_path.empty()) {
    const absl::Status written =
        WriteJson(json_path, ToJson(*config, summary, absl::GetFlag(FLAGS_label)));
    if (!written.ok()) return Fail(written);
  }
  return summary.ok == summary.calls ? 0 : 1;
}
