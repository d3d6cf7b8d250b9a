#include "server/plan_call.h"

#include <algorithm>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "server/call_registry.h"
#include "server/drain_policy.h"
#include "server/log_format.h"
#include "server/memory_budget.h"
#include "server/memory_release.h"
#include "server/metrics.h"
#include "server/planner_service.h"
#include "server/result_size.h"
#include "server/tsan_annotations.h"
#include "server/validate.h"
#include "server/worker_pool.h"
#include "spdlog/spdlog.h"

namespace mspddp::server {
namespace {

namespace pb = ::mspddp::planner::v1;
using Clock = PlanCall::Clock;
constexpr auto kMinProgressInterval = std::chrono::milliseconds(1);  // see PostProgress

double MsSince(Clock::time_point since) {
  return std::chrono::duration<double, std::milli>(Clock::now() - since).count();
}

// gRPC's status codes are Abseil's, names included.
std::string CodeName(grpc::StatusCode code) {
  return absl::StatusCodeToString(static_cast<absl::StatusCode>(code));
}

// The client's deadline on the solver's clock; none when the client gave none.
std::optional<Clock::time_point> SteadyDeadline(std::chrono::system_clock::time_point deadline) {
  const auto left = deadline - std::chrono::system_clock::now();
  if (left > std::chrono::hours(24 * 365)) return std::nullopt;  // gRPC's "infinite"
  return Clock::now() + std::chrono::duration_cast<Clock::duration>(left);
}

grpc::Status ReaderGone() {
  return grpc::Status(grpc::StatusCode::CANCELLED, "the client stopped reading");
}

}  // namespace

PlanCall::PlanCall(const Services& services, grpc::CallbackServerContext* context,
                   const pb::PlanRequest& request, std::string request_id, grpc::Status refused)
    : services_(services),
      context_(context),
      peer_(context->peer()),
      request_id_(std::move(request_id)),
      waypoints_(request.waypoints_size()),
      request_bytes_(request.ByteSizeLong()),
      algorithm_(request.options().algorithm()),
      deadline_(SteadyDeadline(context->deadline())),
      outbox_(ReaderGone()),
      send_deadline_(context) {
  const uint32_t every = request.progress_every();
  progress_every_ = every > 0 ? static_cast<int>(std::min<uint32_t>(every, 1u << 30))
                              : std::max(1, services_.options->config.default_progress_every);
  services_.registry->Register(&cancel_);
  services_.drain->CallStarted(peer_);
  Start(request, refused);
  HappensBefore(&constructed_);  // every reaction: gRPC runs none before the constructor returns
}

void PlanCall::Start(const pb::PlanRequest& request, const grpc::Status& refused) {
  if (!refused.ok()) {
    FinishWith(refused);
    return;
  }
  const google::rpc::BadRequest bad = ValidateRequest(request, services_.options->config.limits);
  if (bad.field_violations_size() > 0) {
    FinishWith(InvalidArgumentStatus(bad));
    return;
  }
  mission_ = ToMission(request);
  solve_options_ = ToSolveOptions(request.options());
  trajectory_output_ = ToTrajectoryOutput(request);
  if (grpc::Status admitted = ReserveMemory(); !admitted.ok()) {
    FinishWith(admitted);
    return;
  }
  WorkerPool* pool = services_.pool;
  // The steps are copied: once Run has posted the result, OnDone may delete this call.
  const auto job = [this, steps = total_steps_](WorkerContext& worker) {
    Run(worker);
    // A large solve's workspace is not kept for the next call (it would hold its memory until
    // then): freed, and the heap given back to the system.
    if (steps >= kReleaseAfterSteps) {
      ResetWorkspace(worker);
      ReleaseFreedMemory(steps);
    }
  };
  if (!pool->TrySubmit(job, &ticket_)) {
    FinishWith(grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                            absl::StrCat("solver queue is full (", pool->max_queue(), " waiting, ",
                                         pool->workers(), " workers); retry later")));
  }
}

grpc::Status PlanCall::ReserveMemory() {
  const int64_t segments = static_cast<int64_t>(mission_.waypoints.size()) + 1;
  const int64_t steps = segments * mission_.steps_per_segment;
  total_steps_ = steps;
  const int64_t points =
      trajectory_output_.omit ? 0 : steps / trajectory_output_.stride + segments + 1;
  const int64_t bytes =
      EstimatePlanBytes(steps, points) +
      (trajectory_output_.geo ? points * kGeoResultExtraBytesPerPoint : 0) +
      (mission_.warm_start ? steps * kWarmStartBytesPerStep : 0) +
      (trajectory_output_.warm_start ? steps * kReturnedWarmStartBytesPerStep : 0);
  MemoryBudget* budget = services_.memory;
  if (budget->TryReserve(bytes)) {
    reserved_bytes_ = bytes;
    return grpc::Status::OK;
  }
  constexpr double kMiB = 1024.0 * 1024.0;
  const double need_mib = bytes / kMiB, budget_mib = budget->budget_bytes() / kMiB;
  if (bytes > budget->budget_bytes()) {
    return grpc::Status(
        grpc::StatusCode::RESOURCE_EXHAUSTED,
        absl::StrFormat(
            "this plan needs about %.0f MiB, more than the server's whole memory budget "
            "of %.0f MiB (--memory_budget_mb): ask for fewer steps, a "
            "trajectory_stride or omit_trajectory",
            need_mib, budget_mib));
  }
  return grpc::Status(
      grpc::StatusCode::RESOURCE_EXHAUSTED,
      absl::StrFormat("this plan needs about %.0f MiB and the calls in flight hold %.0f of the "
                      "server's memory budget of %.0f MiB (--memory_budget_mb); retry later",
                      need_mib, budget->used_bytes() / kMiB, budget_mib));
}

void PlanCall::Run(WorkerContext& worker) {
  queue_ms_ = MsSince(accepted_);
  queued_ = true;
  if (cancel_.load()) {
    FinishWith(StoppedStatus(/*queued=*/true));
    return;
  }
  // The server's time limit runs from here, the solve's start: time spent queued is not the
  // solve's, and a call past its client's deadline in the queue never gets this far.
  const double max_solve_s = services_.options->config.limits.max_solve_s;
  const Clock::time_point time_limit =
      Clock::now() +
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(max_solve_s));
  // The client's deadline, when earlier, stops the solve first (DEADLINE_EXCEEDED, no result).
  const bool client_deadline_first = deadline_ && *deadline_ <= time_limit;
  SolveOptions options = solve_options_;
  options.cancel = &cancel_;
  options.parallel_help = worker.help;
  options.deadline = client_deadline_first ? *deadline_ : time_limit;
  options.on_iteration = [this](const IterationInfo& info) {
    if (info.iteration % progress_every_ == 0) PostProgress(info);
  };
  const absl::Status solved =
      SolveAnyMission(mission_, options, &worker.solvers, &worker.result, &worker.altitude);
  if (!solved.ok()) {
    FinishWith(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, std::string(solved.message())));
    return;
  }
  solved_ = true;
  iterations_ = worker.result.iterations;
  solve_ms_ = worker.result.solve_time_ms;
  if (worker.result.status == SolveStatus::kStopped) {
    // Stopped by the time limit alone: the plan reached so far is the answer (convert.cc maps the
    // stop to PLAN_STATUS_TIME_LIMIT). Cancelled, shut down or past the client's deadline: none.
    const bool time_ran_out = !client_deadline_first && !cancel_.load() &&
                              !services_.registry->shutting_down() && Clock::now() >= time_limit;
    if (!time_ran_out) {
      FinishWith(StoppedStatus());
      return;
    }
    worker.result.message = absl::StrFormat(
        "the server's time limit of %g s per solve (--max_solve_s) ran out after "
        "%d iterations",
        max_solve_s, worker.result.iterations);
  }
  result_event_ = google::protobuf::Arena::CreateMessage<PlanEvent>(&arena_);
  pb::PlanResult* result = result_event_->mutable_result();
  ToPlanResult(mission_, worker.result, worker.altitude, trajectory_output_, result);
  result->set_queue_time_ms(queue_ms_);
  result->set_request_id(request_id_);
  PostResult();
}

grpc::Status PlanCall::StoppedStatus(bool queued) const {
  if (services_.registry->shutting_down()) {
    return grpc::Status(grpc::StatusCode::CANCELLED, "the server is shutting down");
  }
  if (deadline_ && Clock::now() >= *deadline_) {
    return grpc::Status(
        grpc::StatusCode::DEADLINE_EXCEEDED,
        queued ? "deadline passed in the queue" : "deadline passed during the solve");
  }
  return grpc::Status(grpc::StatusCode::CANCELLED,
                      queued ? "cancelled by the client in the queue" : "cancelled by the client");
}

void PlanCall::PostProgress(const IterationInfo& info) {
  // Sampled in time as well: a write costs the solver thread as much as a few iterations of a
  // small plan (docs/load.md), and nobody watches progress faster than this.
  const Clock::time_point now = Clock::now();
  if (now - last_progress_ < kMinProgressInterval) return;
  last_progress_ = now;
  PlanEvent event;
  ToProgress(info, event.mutable_progress());
  std::unique_lock lock(mu_);
  // Written from this (the worker's) thread: serialising and sending it costs the solve a little,
  // about 1 ms apart at most. Handing it to gRPC's executor (a grpc::Alarm) kept that off the
  // solve but cost a thread wake-up more per event, and a longer wait for the result behind it.
  Send(lock, outbox_.PostProgress(std::move(event)));
}

void PlanCall::PostResult() {
  std::unique_lock lock(mu_);
  phase_ = Phase::kSending;
  Send(lock, outbox_.PostResult());
}

void PlanCall::FinishWith(grpc::Status status) {
  std::unique_lock lock(mu_);
  phase_ = Phase::kSending;
  Send(lock, outbox_.PostStatus(std::move(status)));
}

void PlanCall::OnWriteDone(bool ok) {
  HappensAfter(&constructed_);
  std::unique_lock lock(mu_);
  if (!ok) cancel_.store(true);  // nobody is listening: stop the solve
  Send(lock, outbox_.WriteDone(ok));
  HappensBefore(this);  // OnDone: gRPC runs it after this reaction has returned
}

// The result normally goes out with the trailers in one batch: one write and one completion fewer
// than StartWrite then Finish; it has no OnWriteDone, the call is over at OnDone. When the call's
// end may close its connection (a drain, an aged connection), the result goes alone and the status
// follows after the linger (OnWriteDone, Linger).
void PlanCall::Send(std::unique_lock<std::mutex>& lock, CallOutbox::Step step) {
  switch (step.send) {
    case CallOutbox::Send::kNothing:
      lock.unlock();
      return;
    case CallOutbox::Send::kProgress: {
      const PlanEvent* event = &outbox_.progress();  // untouched until OnWriteDone
      lock.unlock();                                 // StartWrite may call back inline
      StartWrite(event);
      return;
    }
    case CallOutbox::Send::kResult:
      ArmSendDeadline();
      if (services_.drain->HoldsStatusBack(peer_)) {
        lock.unlock();
        StartWrite(result_event_);  // OnWriteDone: kResultWritten
        return;
      }
      phase_ = Phase::kFinished;
      finish_status_ = grpc::Status::OK;
      lock.unlock();
      HappensBefore(this);  // OnDone
      StartWriteAndFinish(result_event_, grpc::WriteOptions(), grpc::Status::OK);
      return;
    case CallOutbox::Send::kResultWritten:
      Linger(lock);
      return;
    case CallOutbox::Send::kStatus:
      ArmSendDeadline();
      phase_ = Phase::kFinished;
      lock.unlock();
      DoFinish(*step.status);
      return;
  }
}

// Runs in OnWriteDone. The alarm's Set and Cancel must not overlap (gRPC's Alarm allows neither),
// so an OnCancel that comes during Set leaves the Cancel to this function.
void PlanCall::Linger(std::unique_lock<std::mutex>& lock) {
  phase_ = Phase::kSettingLinger;
  linger_alarm_ = std::make_unique<grpc::Alarm>();
  lock.unlock();
  // The callback may run, and finish the call, before Set returns; OnDone still waits for this
  // reaction, so the alarm lives on.
  HappensBefore(&linger_alarm_);  // the callback, on gRPC's executor
  linger_alarm_->Set(services_.drain->LingerEnd(), [this](bool fired) {
    HappensAfter(&linger_alarm_);
    EndLinger(fired);
  });
  lock.lock();
  const bool set_first = phase_ == Phase::kSettingLinger;  // else the callback has come already
  if (set_first) phase_ = Phase::kLingering;
  const bool cancel = set_first && cancel_linger_;
  lock.unlock();
  if (cancel) linger_alarm_->Cancel();  // the callback runs, with fired = false
}

void PlanCall::EndLinger(bool fired) {
  {
    std::lock_guard lock(mu_);
    phase_ = Phase::kFinished;
  }
  DoFinish(fired ? grpc::Status::OK
                 : grpc::Status(grpc::StatusCode::CANCELLED,
                                "cancelled while its status was held back"));
}

void PlanCall::OnCancel() {
  HappensAfter(&constructed_);
  cancel_.store(true);
  // Gone (or past its deadline) while it waits: out of the queue now, its slot free for fresh
  // calls. Withdrawn, the job never runs, so this reaction makes the worker's final post instead.
  if (ticket_ != 0 && services_.pool->Withdraw(ticket_)) {
    queue_ms_ = MsSince(accepted_);
    FinishWith(StoppedStatus(/*queued=*/true));
    HappensBefore(this);  // OnDone
    return;
  }
  // A call holding its status back ends now rather than at the linger's end: the client is gone,
  // and a shutdown past its grace waits for every call's end.
  std::unique_lock lock(mu_);
  const bool lingering = phase_ == Phase::kLingering;
  if (phase_ == Phase::kSettingLinger) cancel_linger_ = true;  // Linger cancels after its Set
  lock.unlock();
  // The callback may run meanwhile and finish the call: OnDone still waits for this reaction.
  if (lingering) linger_alarm_->Cancel();
  HappensBefore(this);  // OnDone: gRPC runs it after this reaction has returned
}

void PlanCall::OnDone() {
  HappensAfter(&constructed_);
  HappensAfter(this);  // every Finish and every other reaction
  send_deadline_.Done();
  // Logged and counted here, when the result is delivered or dropped, not when it is handed to
  // gRPC: a result its client never got is a failed call.
  LogFinish(DeliveredStatus());
  services_.registry->Unregister(&cancel_);
  services_.memory->Release(reserved_bytes_);  // held until now, the result's bytes included
  const int64_t steps = total_steps_;
  delete this;                // frees the result (the arena)
  ReleaseFreedMemory(steps);  // gives it back when large (the worker trims its workspace's part)
}

void PlanCall::ArmSendDeadline() {
  if (!(services_.options->config.max_send_s > 0)) return;  // no bound
  const auto bound = std::chrono::duration_cast<std::chrono::system_clock::duration>(
      std::chrono::duration<double>(services_.options->config.max_send_s));
  send_deadline_.Arm(std::chrono::system_clock::now() + bound);
}

grpc::Status PlanCall::DeliveredStatus() const {
  if (!finish_status_.ok() || !context_->IsCancelled()) return finish_status_;
  if (send_deadline_.expired()) {
    return grpc::Status(
        grpc::StatusCode::CANCELLED,
        absl::StrFormat("the client did not read its result within %g s (--max_send_s): dropped",
                        services_.options->config.max_send_s));
  }
  return grpc::Status(grpc::StatusCode::CANCELLED,
                      "the result was not delivered: the client left or the stream broke");
}

void PlanCall::DoFinish(const grpc::Status& status) {
  finish_status_ = status;
  HappensBefore(this);  // OnDone
  Finish(status);       // `this` may be deleted from here on, unless in a reaction
}

void PlanCall::LogFinish(const grpc::Status& status) const {
  const bool logs = spdlog::should_log(spdlog::level::info);
  if (!logs && services_.metrics == nullptr) return;
  // What the client is told: the result's own status and iterations. A call that ends without
  // a result, or not OK after it (its reader gone), has no plan status.
  const pb::PlanResult* result =
      result_event_ != nullptr && status.ok() ? &result_event_->result() : nullptr;
  const std::string code = CodeName(status.error_code());
  const std::string plan_status = result ? pb::PlanStatus_Name(result->status()) : "";
  const int iterations = result ? static_cast<int>(result->iterations()) : iterations_;
  // One more pass over the message (gRPC sizes it again to serialise it), small next to the
  // serialisation itself.
  const size_t result_bytes = result ? result_event_->ByteSizeLong() : 0;
  if (services_.metrics != nullptr) {
    services_.metrics->CallEnded({code, pb::Algorithm_Name(algorithm_), plan_status, queued_,
                                  solved_, queue_ms_, solve_ms_, iterations, result_bytes});
  }
  if (!logs) return;
  // A client at gRPC's default receive limit refuses it only once it has it whole, after the
  // server's side of the call ended OK: the server cannot tell, so the line says it may.
  const bool over_default_receive = static_cast<int64_t>(result_bytes) > kDefaultClientReceiveBytes;
  if (CurrentLogFormat() == LogFormat::kJson) {
    nlohmann::ordered_json fields = {{"request_id", LogValue(request_id_)},
                                     {"peer", LogValue(peer_)},
                                     {"waypoints", waypoints_},
                                     {"code", code},
                                     {"plan_status", result ? plan_status : "-"},
                                     {"iterations", iterations},
                                     {"queue_ms", queue_ms_},
                                     {"solve_ms", solve_ms_},
                                     {"request_bytes", request_bytes_},
                                     {"result_bytes", result_bytes}};
    if (!status.ok()) fields["message"] = LogValue(status.error_message());
    if (over_default_receive) fields["over_default_receive_limit"] = true;
    LogEvent(spdlog::level::info, "PlanTrajectory", fields);
    return;
  }
  spdlog::info(
      "PlanTrajectory request_id={} peer={} waypoints={} status={} plan_status={} iterations={} "
      "queue_ms={:.1f} solve_ms={:.1f} request_bytes={} result_bytes={}{}{}{}",
      LogValue(request_id_), LogValue(peer_), waypoints_, code, result ? plan_status : "-",
      iterations, queue_ms_, solve_ms_, request_bytes_, result_bytes,
      over_default_receive ? " over_default_receive_limit=true" : "",
      status.ok() ? "" : " message=", status.ok() ? "" : LogValue(status.error_message()));
}

}  // namespace mspddp::server
