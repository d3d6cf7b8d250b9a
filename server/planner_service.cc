#include "server/planner_service.h"

#include <chrono>
#include <memory>
#include <mutex>
#include <optional>

#include "absl/strings/str_cat.h"
#include "core/mission.h"
#include "google/protobuf/arena.h"
#include "grpcpp/alarm.h"
#include "server/convert.h"
#include "spdlog/spdlog.h"

// gRPC runs a reactor's reactions (OnCancel, OnWriteDone, OnDone) only after its constructor, and
// OnDone only after Finish, but it orders them inside Debian's libgrpc, which is not built with
// ThreadSanitizer: TSan cannot see those orders and would report e.g. OnDone's delete as racing
// with the thread that finished. These annotations state them (no-ops in other builds).
#if defined(__SANITIZE_THREAD__)
#define MSPDDP_TSAN 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define MSPDDP_TSAN 1
#endif
#endif
#ifdef MSPDDP_TSAN
extern "C" void __tsan_acquire(void* addr);
extern "C" void __tsan_release(void* addr);
#endif

namespace mspddp::server {
namespace {

void HappensBefore(void* tag) {
#ifdef MSPDDP_TSAN
  __tsan_release(tag);
#else
  (void)tag;
#endif
}

void HappensAfter(void* tag) {
#ifdef MSPDDP_TSAN
  __tsan_acquire(tag);
#else
  (void)tag;
#endif
}

namespace pb = ::mspddp::planner::v1;
using Clock = std::chrono::steady_clock;
constexpr auto kMinProgressInterval = std::chrono::milliseconds(1);  // see PostProgress

double MsSince(Clock::time_point since) {
  return std::chrono::duration<double, std::milli>(Clock::now() - since).count();
}

const char* CodeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK:
      return "OK";
    case grpc::StatusCode::CANCELLED:
      return "CANCELLED";
    case grpc::StatusCode::INVALID_ARGUMENT:
      return "INVALID_ARGUMENT";
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return "DEADLINE_EXCEEDED";
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::UNAVAILABLE:
      return "UNAVAILABLE";
    case grpc::StatusCode::INTERNAL:
      return "INTERNAL";
    default:
      return "OTHER";
  }
}

// The client's deadline on the solver's clock; none when the client gave none.
std::optional<Clock::time_point> SteadyDeadline(std::chrono::system_clock::time_point deadline) {
  const auto left = deadline - std::chrono::system_clock::now();
  if (left > std::chrono::hours(24 * 365)) return std::nullopt;  // gRPC's "infinite"
  return Clock::now() + std::chrono::duration_cast<Clock::duration>(left);
}

// One PlanTrajectory call. Lives until OnDone. The worker touches it only between the job's start
// and its final post (PostResult or FinishWith); Finish happens only after that final post.
class PlanCall final : public grpc::ServerWriteReactor<pb::PlanEvent> {
 public:
  PlanCall(PlannerService* service, grpc::CallbackServerContext* context,
           const pb::PlanRequest& request)
      : service_(service),
        peer_(context->peer()),
        request_id_(request.request_id().empty() ? service->NextRequestId() : request.request_id()),
        waypoints_(request.waypoints_size()),
        deadline_(SteadyDeadline(context->deadline())) {
    const uint32_t every = request.progress_every();
    progress_every_ = every > 0 ? static_cast<int>(std::min<uint32_t>(every, 1u << 30))
                                : std::max(1, service->options().default_progress_every);
    service_->Register(&cancel_);
    service_->CallStarted(peer_);
    HappensBefore(&constructed_);  // every reaction
    Start(request);
  }

  void OnWriteDone(bool ok) override;
  void OnCancel() override {
    HappensAfter(&constructed_);
    cancel_.store(true);
    // A call holding its status back ends now rather than at the linger's end: the client is
    // gone, and a shutdown past its grace waits for every call's end.
    std::unique_lock lock(mu_);
    if (!linger_alarm_ || done_) return;
    if (setting_linger_) {
      cancel_linger_ = true;  // Linger cancels the alarm once its Set has returned
      return;
    }
    CancelLinger(lock);
    DeleteIfDone(lock);
  }
  void OnDone() override {
    HappensAfter(&constructed_);
    HappensAfter(this);  // the Finish in DoFinish
    service_->Unregister(&cancel_);
    std::unique_lock lock(mu_);
    done_ = true;
    DeleteIfDone(lock);
  }

 private:
  void Start(const pb::PlanRequest& request);
  void Run(WorkerContext& worker);
  void PostProgress(const IterationInfo& info);
  void PostResult();
  void FinishWith(grpc::Status status);
  // Each unlocks `lock` and starts a write: of `event` (kept in progress_in_flight_ until
  // OnWriteDone), or of *result_event_ together with the OK status. The caller must not touch
  // `this` afterwards, since the call may finish (and be deleted) on another thread as soon as the
  // lock is released.
  void StartProgressWrite(std::unique_lock<std::mutex>& lock, pb::PlanEvent event);
  void WriteResultAndFinish(std::unique_lock<std::mutex>& lock);
  // After the result's write when the status is held back: finishes OK at the service's LingerEnd
  // (CANCELLED at once if the call is cancelled first).
  void Linger(std::unique_lock<std::mutex>& lock);
  // Makes the linger's alarm fire now (its callback finishes the call); `lock` held on return.
  void CancelLinger(std::unique_lock<std::mutex>& lock);
  // The alarm's callback can finish the call, and OnDone come, while another thread is still in
  // the alarm's Set or Cancel: OnDone then leaves the delete to the last of them.
  bool AlarmInUse() const { return setting_linger_ || cancelling_linger_ > 0; }
  void DeleteIfDone(std::unique_lock<std::mutex>& lock);  // unlocks if it deletes
  // Marks the call finished, unlocks `lock` and finishes; the caller must not touch `this`
  // afterwards.
  void FinishLocked(std::unique_lock<std::mutex>& lock, grpc::Status status);
  void DoFinish(const grpc::Status& status);
  void LogFinish(const grpc::Status& status) const;
  grpc::Status StoppedStatus() const;

  PlannerService* const service_;
  const std::string peer_;
  const std::string request_id_;
  const int waypoints_;
  const std::optional<Clock::time_point> deadline_;
  int progress_every_ = 1;
  TrajectoryOutput trajectory_output_;
  Clock::time_point last_progress_;  // of the last progress posted (the epoch: none yet)
  Mission mission_;
  SolveOptions solve_options_;
  const Clock::time_point accepted_ = Clock::now();
  std::atomic<bool> cancel_{false};
  char constructed_ = 0;  // the address the constructor's happens-before annotation names
  // Filled by the worker before its final post, read when finishing (ordered by mu_).
  int iterations_ = 0;
  double queue_ms_ = 0, solve_ms_ = 0;

  // The result lives on the call's arena: a trajectory's thousands of point messages are then
  // one allocation, freed at once with the call (bench_convert: 16 us to build on the heap, 5 us
  // here, for scenario 2).
  google::protobuf::Arena arena_;
  pb::PlanEvent* result_event_ = nullptr;  // the worker's until its PostResult, gRPC's until OnDone

  std::mutex mu_;
  pb::PlanEvent progress_in_flight_;  // gRPC reads it until OnWriteDone
  bool write_in_flight_ = false;
  bool result_pending_ = false;  // *result_event_ waits for the write in flight
  bool write_failed_ = false;
  bool finish_called_ = false;
  std::optional<pb::PlanEvent> pending_progress_;
  std::optional<grpc::Status> pending_finish_;
  bool result_lingers_ = false;  // the result was written alone; Linger finishes the call
  std::unique_ptr<grpc::Alarm> linger_alarm_;  // made by Linger only
  bool setting_linger_ = false;                // Linger is in linger_alarm_'s Set
  bool cancel_linger_ = false;                 // OnCancel came meanwhile
  int cancelling_linger_ = 0;                  // threads in linger_alarm_'s Cancel
  bool done_ = false;                          // OnDone has come
};

void PlanCall::Start(const pb::PlanRequest& request) {
  const google::rpc::BadRequest bad = ValidateRequest(request, service_->options().limits);
  if (bad.field_violations_size() > 0) {
    FinishWith(InvalidArgumentStatus(bad));
    return;
  }
  mission_ = ToMission(request);
  solve_options_ = ToSolveOptions(request.options());
  trajectory_output_ = ToTrajectoryOutput(request);
  if (!service_->pool()->TrySubmit([this](WorkerContext& worker) { Run(worker); })) {
    FinishWith(grpc::Status(
        grpc::StatusCode::RESOURCE_EXHAUSTED,
        absl::StrCat("solver queue is full (", service_->pool()->max_queue(), " waiting, ",
                     service_->pool()->workers(), " workers); retry later")));
  }
}

void PlanCall::Run(WorkerContext& worker) {
  queue_ms_ = MsSince(accepted_);
  if (cancel_.load()) {
    FinishWith(StoppedStatus());
    return;
  }
  SolveOptions options = solve_options_;
  options.cancel = &cancel_;
  options.deadline = deadline_;
  options.on_iteration = [this](const IterationInfo& info) {
    if (info.iteration % progress_every_ == 0) PostProgress(info);
  };
  const absl::Status solved = SolveMission(mission_, options, &worker.solver, &worker.result);
  if (!solved.ok()) {
    FinishWith(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, std::string(solved.message())));
    return;
  }
  iterations_ = worker.result.iterations;
  solve_ms_ = worker.result.solve_time_ms;
  if (worker.result.status == SolveStatus::kStopped) {
    FinishWith(StoppedStatus());
    return;
  }
  result_event_ = google::protobuf::Arena::CreateMessage<pb::PlanEvent>(&arena_);
  pb::PlanResult* result = result_event_->mutable_result();
  ToPlanResult(mission_, worker.result, trajectory_output_, result);
  result->set_queue_time_ms(queue_ms_);
  result->set_request_id(request_id_);
  PostResult();
}

grpc::Status PlanCall::StoppedStatus() const {
  if (service_->shutting_down()) {
    return grpc::Status(grpc::StatusCode::CANCELLED, "the server is shutting down");
  }
  if (deadline_ && Clock::now() >= *deadline_) {
    return grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED, "deadline passed during the solve");
  }
  return grpc::Status(grpc::StatusCode::CANCELLED, "cancelled by the client");
}

void PlanCall::PostProgress(const IterationInfo& info) {
  // Sampled in time as well: a write costs the solver thread tens of microseconds, as much as a
  // few iterations of a small plan, and nobody watches progress faster than this.
  const Clock::time_point now = Clock::now();
  if (now - last_progress_ < kMinProgressInterval) return;
  last_progress_ = now;
  pb::PlanEvent event;
  ToProgress(info, event.mutable_progress());
  std::unique_lock lock(mu_);
  if (write_failed_ || finish_called_) return;
  if (write_in_flight_) {
    pending_progress_ = std::move(event);  // coalesce: OnWriteDone sends the newest
    return;
  }
  // Written from this (the worker's) thread: serialising and sending it costs the solve a few
  // tens of microseconds, about 1 ms apart at most. Handing it to gRPC's executor (a grpc::Alarm)
  // kept that off the solve but cost a thread wake-up more: 0.03-0.07 ms more server CPU a
  // progress event, and a longer wait for the result behind it (bench_load, scenario 2, C = 1).
  StartProgressWrite(lock, std::move(event));
}

void PlanCall::FinishLocked(std::unique_lock<std::mutex>& lock, grpc::Status status) {
  finish_called_ = true;
  lock.unlock();
  DoFinish(status);
}

void PlanCall::PostResult() {
  std::unique_lock lock(mu_);
  if (finish_called_) return;
  if (write_failed_) {
    FinishLocked(lock, grpc::Status(grpc::StatusCode::CANCELLED, "the client stopped reading"));
    return;
  }
  if (write_in_flight_) {
    result_pending_ = true;  // after the progress in flight
    return;
  }
  WriteResultAndFinish(lock);
}

void PlanCall::FinishWith(grpc::Status status) {
  std::unique_lock lock(mu_);
  if (finish_called_) return;
  if (write_in_flight_) {
    pending_finish_ = std::move(status);
    return;
  }
  FinishLocked(lock, std::move(status));
}

void PlanCall::StartProgressWrite(std::unique_lock<std::mutex>& lock, pb::PlanEvent event) {
  progress_in_flight_ = std::move(event);
  write_in_flight_ = true;
  lock.unlock();  // StartWrite may call back inline; the event stays untouched until OnWriteDone
  StartWrite(&progress_in_flight_);
}

// The result goes out with the trailers in one batch: one write and one completion fewer than
// StartWrite then Finish. It has no OnWriteDone; the call is over at OnDone. When the call's end
// may close its connection (a drain, an aged connection), the result goes alone and the status
// follows after the linger (OnWriteDone, Linger).
void PlanCall::WriteResultAndFinish(std::unique_lock<std::mutex>& lock) {
  finish_called_ = true;
  if (service_->HoldsStatusBack(peer_)) {
    result_lingers_ = true;  // OnWriteDone goes on
    write_in_flight_ = true;
    lock.unlock();
    StartWrite(result_event_);
    return;
  }
  lock.unlock();
  LogFinish(grpc::Status::OK);
  HappensBefore(this);  // OnDone
  StartWriteAndFinish(result_event_, grpc::WriteOptions(), grpc::Status::OK);
}

void PlanCall::OnWriteDone(bool ok) {
  HappensAfter(&constructed_);
  std::unique_lock lock(mu_);
  write_in_flight_ = false;
  if (result_lingers_) {
    if (ok) {
      Linger(lock);
    } else {
      lock.unlock();
      DoFinish(grpc::Status(grpc::StatusCode::CANCELLED, "the client stopped reading"));
    }
    return;
  }
  std::optional<grpc::Status> finish;
  if (!ok) {
    write_failed_ = true;
    cancel_.store(true);  // nobody is listening: stop the solve
    if (result_pending_ || pending_finish_) {
      finish = pending_finish_.value_or(
          grpc::Status(grpc::StatusCode::CANCELLED, "the client stopped reading"));
    }
  } else if (pending_progress_) {
    pb::PlanEvent next = std::move(*pending_progress_);
    pending_progress_.reset();
    StartProgressWrite(lock, std::move(next));
    return;
  } else if (result_pending_) {
    result_pending_ = false;
    WriteResultAndFinish(lock);
    return;
  } else if (pending_finish_) {
    finish = std::move(pending_finish_);
  }
  if (!finish || finish_called_) return;
  FinishLocked(lock, std::move(*finish));
}

void PlanCall::Linger(std::unique_lock<std::mutex>& lock) {
  setting_linger_ = true;
  linger_alarm_ = std::make_unique<grpc::Alarm>();
  lock.unlock();
  // Nothing else finishes the call now (finish_called_ is set): the alarm's callback does, at the
  // linger's end or at once if OnCancel cancels the alarm.
  HappensBefore(&linger_alarm_);  // the callback, on gRPC's executor
  linger_alarm_->Set(service_->LingerEnd(), [this](bool fired) {
    HappensAfter(&linger_alarm_);
    DoFinish(fired ? grpc::Status::OK
                   : grpc::Status(grpc::StatusCode::CANCELLED,
                                  "cancelled while its status was held back"));
  });
  lock.lock();
  setting_linger_ = false;
  if (cancel_linger_ && !done_) CancelLinger(lock);
  DeleteIfDone(lock);  // else ~lock unlocks
}

void PlanCall::CancelLinger(std::unique_lock<std::mutex>& lock) {
  ++cancelling_linger_;
  lock.unlock();  // the callback may run on another thread meanwhile, and OnDone come
  linger_alarm_->Cancel();
  lock.lock();
  --cancelling_linger_;
}

void PlanCall::DeleteIfDone(std::unique_lock<std::mutex>& lock) {
  if (!done_ || AlarmInUse()) return;
  lock.unlock();
  delete this;
}

void PlanCall::DoFinish(const grpc::Status& status) {
  LogFinish(status);
  HappensBefore(this);  // OnDone
  Finish(status);       // `this` may be deleted from here on
}

void PlanCall::LogFinish(const grpc::Status& status) const {
  spdlog::info(
      "PlanTrajectory request_id={} peer={} waypoints={} status={} plan_status={} iterations={} "
      "queue_ms={:.1f} solve_ms={:.1f}{}{}",
      request_id_, peer_, waypoints_, CodeName(status.error_code()),
      result_event_ ? pb::PlanStatus_Name(result_event_->result().status()) : "-", iterations_,
      queue_ms_, solve_ms_, status.ok() ? "" : " message=", status.error_message());
}

}  // namespace

PlannerService::PlannerService(ServiceOptions options, WorkerPool* pool)
    : options_(std::move(options)),
      pool_(pool),
      connection_ages_(options_.max_connection_age_s, options_.max_connection_age_grace_s) {}

// Destroyed only after the gRPC server has shut down, so every call's OnDone (Unregister) is
// over; taking the lock orders the last Unregister before the set's destruction for TSan too.
PlannerService::~PlannerService() { std::lock_guard lock(calls_mu_); }

std::string PlannerService::NextRequestId() {
  return absl::StrCat(options_.instance_id, "-", next_call_.fetch_add(1));
}

void PlannerService::BeginDrain(std::chrono::system_clock::time_point grace_deadline) {
  drain_deadline_ = grace_deadline;
  draining_.store(true);
}

void PlannerService::CallStarted(const std::string& peer) {
  connection_ages_.Seen(peer, ConnectionAges::Clock::now());
}

bool PlannerService::HoldsStatusBack(const std::string& peer) const {
  return draining() || connection_ages_.MayBeClosing(peer, ConnectionAges::Clock::now());
}

std::chrono::system_clock::time_point PlannerService::LingerEnd() const {
  const auto end = std::chrono::system_clock::now() + options_.drain_linger;
  // The load orders BeginDrain's write of drain_deadline_ before the read, on this thread too.
  return draining_.load() ? std::min(end, drain_deadline_) : end;
}

void PlannerService::CancelAll() {
  shutting_down_.store(true);
  std::lock_guard lock(calls_mu_);
  for (std::atomic<bool>* cancel : cancels_) cancel->store(true);
}

void PlannerService::Register(std::atomic<bool>* cancel) {
  std::lock_guard lock(calls_mu_);
  cancels_.insert(cancel);
  ++registrations_;
  calls_cv_.notify_all();  // no system call unless WaitForQuiet waits
}

void PlannerService::Unregister(std::atomic<bool>* cancel) {
  std::lock_guard lock(calls_mu_);
  cancels_.erase(cancel);
  calls_cv_.notify_all();
}

bool PlannerService::WaitForQuiet(std::chrono::milliseconds quiet,
                                  std::chrono::system_clock::time_point deadline) {
  std::unique_lock lock(calls_mu_);
  while (true) {
    if (!calls_cv_.wait_until(lock, deadline, [&] { return cancels_.empty(); })) return false;
    const uint64_t seen = registrations_;
    if (!calls_cv_.wait_for(lock, quiet, [&] { return registrations_ != seen; })) return true;
  }
}

grpc::ServerWriteReactor<pb::PlanEvent>* PlannerService::PlanTrajectory(
    grpc::CallbackServerContext* context, const pb::PlanRequest* request) {
  return new PlanCall(this, context, *request);
}

grpc::ServerUnaryReactor* PlannerService::GetServerInfo(grpc::CallbackServerContext* context,
                                                        const pb::GetServerInfoRequest* /*request*/,
                                                        pb::ServerInfo* info) {
  info->set_version(options_.version);
  info->add_algorithms(pb::ALGORITHM_MSPDDP);
  info->add_algorithms(pb::ALGORITHM_MSDDP);
  info->mutable_limits()->set_max_waypoints(options_.limits.max_waypoints);
  info->mutable_limits()->set_max_steps_per_segment(options_.limits.max_steps_per_segment);
  info->mutable_limits()->set_max_queue(pool_->max_queue());
  info->mutable_limits()->set_max_total_steps(options_.limits.max_total_steps);
  info->mutable_limits()->set_max_request_bytes(options_.max_request_bytes);
  info->set_workers(pool_->workers());
  info->set_instance_id(options_.instance_id);
  info->set_default_progress_every(options_.default_progress_every);
  info->set_queued_calls(pool_->queued());
  info->set_running_calls(pool_->running());
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  reactor->Finish(grpc::Status::OK);
  return reactor;
}

}  // namespace mspddp::server
