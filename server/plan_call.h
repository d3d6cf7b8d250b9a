#pragma once

// One PlanTrajectory call on gRPC's callback API: validated on arrival, solved on a worker, its
// progress and final item sent through an Outbox.
//
// Lifetime: the call deletes itself in OnDone, and only there. gRPC calls OnDone once Finish's
// batch has completed and every other reaction (OnWriteDone, OnCancel) has returned, so a reaction
// may touch the call to its end. Two other threads touch it, and never after calling Finish:
// - the worker, from the job's start to its final post (PostResult or FinishWith); nothing
//   finishes the call before that post (the outbox hands out a final status only after it);
// - the linger alarm's callback, which finishes the call when its status was held back. The
//   alarm's Set and Cancel run in reactions (OnWriteDone, OnCancel), so the alarm outlives them.

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "core/mission.h"
#include "google/protobuf/arena.h"
#include "grpcpp/alarm.h"
#include "mspddp/planner/v1/planner.grpc.pb.h"
#include "server/convert.h"
#include "server/outbox.h"
#include "server/send_deadline.h"

namespace mspddp::server {

class CallRegistry;
class DrainPolicy;
class MemoryBudget;
class Metrics;
class WorkerPool;
struct ServiceOptions;
struct WorkerContext;

class PlanCall final : public grpc::ServerWriteReactor<::mspddp::planner::v1::PlanEvent> {
 public:
  using PlanEvent = ::mspddp::planner::v1::PlanEvent;
  using Clock = std::chrono::steady_clock;

  // What a call uses of its service; each outlives every call.
  struct Services {
    const ServiceOptions* options;
    WorkerPool* pool;
    CallRegistry* registry;
    DrainPolicy* drain;
    Metrics* metrics;  // null = no metrics
    MemoryBudget* memory;
  };

  // `refused`, when not OK: the call ends with it at once (its request's bytes did not parse:
  // `request` is empty), logged like any refused call.
  PlanCall(const Services& services, grpc::CallbackServerContext* context,
           const ::mspddp::planner::v1::PlanRequest& request, std::string request_id,
           grpc::Status refused = grpc::Status::OK);

  void OnWriteDone(bool ok) override;
  void OnCancel() override;
  void OnDone() override;

 private:
  // Where the call is. Each phase says who ends it.
  enum class Phase {
    kSolving,        // queued or solving: the worker's final post ends it
    kSending,        // the final item waits in the outbox, or the result is being written alone
    kSettingLinger,  // the result is out, its status held back: Linger is in the alarm's Set
    kLingering,      // the alarm's callback finishes the call (at once if OnCancel cancels it)
    kFinished,       // Finish has been called: OnDone comes next
  };
  using CallOutbox = Outbox<PlanEvent, grpc::Status>;

  void Start(const ::mspddp::planner::v1::PlanRequest& request, const grpc::Status& refused);
  void Run(WorkerContext& worker);
  // How a stopped call ends; `queued`: it never reached the solver.
  grpc::Status StoppedStatus(bool queued = false) const;
  // Reserves the plan's estimated memory in the server's budget, or says why not.
  grpc::Status ReserveMemory();
  // The worker's posts; PostResult and FinishWith are its last touch of the call.
  void PostProgress(const IterationInfo& info);
  void PostResult();
  void FinishWith(grpc::Status status);
  // Unlocks `lock` and carries out what the outbox says to send.
  void Send(std::unique_lock<std::mutex>& lock, CallOutbox::Step step);
  // After the result's write when the status is held back: finishes OK at the drain policy's
  // LingerEnd (CANCELLED at once if the call is cancelled first).
  void Linger(std::unique_lock<std::mutex>& lock);
  void EndLinger(bool fired);  // the alarm's callback
  void ArmSendDeadline();      // the final item goes to gRPC: it has max_send_s to arrive
  void DoFinish(const grpc::Status& status);  // `this` may be deleted once it returns
  // What the call's end came to, at OnDone: the status it finished with, unless that was OK and
  // the client never got it (it left, the stream broke, or it did not read within max_send_s).
  grpc::Status DeliveredStatus() const;
  // The call's end, once, at OnDone: its log line and its metrics.
  void LogFinish(const grpc::Status& status) const;

  const Services services_;
  grpc::CallbackServerContext* const context_;
  const std::string peer_;
  const std::string request_id_;
  const int waypoints_;
  const size_t request_bytes_;
  int64_t reserved_bytes_ = 0;  // of the memory budget, given back at OnDone
  int64_t total_steps_ = 0;     // steps_per_segment x segments
  uint64_t ticket_ = 0;         // the queued job's (WorkerPool::Withdraw); 0 = never queued
  const ::mspddp::planner::v1::Algorithm algorithm_;
  const std::optional<Clock::time_point> deadline_;
  int progress_every_ = 1;
  TrajectoryOutput trajectory_output_;
  Clock::time_point last_progress_;  // of the last progress posted (the epoch: none yet)
  Mission mission_;
  SolveOptions solve_options_;
  const Clock::time_point accepted_ = Clock::now();
  std::atomic<bool> cancel_{false};
  char constructed_ = 0;  // the tag of the constructor's happens-before annotation
  // Filled by the worker before its final post, read when finishing (ordered by mu_).
  bool queued_ = false, solved_ = false;  // reached a worker; the solver ran
  int iterations_ = 0;
  double queue_ms_ = 0, solve_ms_ = 0;

  // The result lives on the call's arena: a trajectory's thousands of point messages are then
  // one allocation, freed at once with the call (bench_convert measures the difference).
  google::protobuf::Arena arena_;
  PlanEvent* result_event_ = nullptr;  // the worker's until its PostResult, gRPC's until OnDone

  std::mutex mu_;
  Phase phase_ = Phase::kSolving;
  CallOutbox outbox_;
  std::unique_ptr<grpc::Alarm> linger_alarm_;  // made by Linger only
  bool cancel_linger_ = false;                 // OnCancel came in kSettingLinger
  // Set when Finish (or StartWriteAndFinish) is called, read at OnDone.
  grpc::Status finish_status_;
  SendDeadline send_deadline_;  // armed when the final item goes to gRPC
};

}  // namespace mspddp::server
