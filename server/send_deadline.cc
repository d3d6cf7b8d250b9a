#include "server/send_deadline.h"

#include <condition_variable>
#include <mutex>
#include <thread>

namespace mspddp::server {

struct SendDeadline::Shared {
  std::mutex mu;
  std::condition_variable cancelled;  // a cancel in progress is over
  grpc::CallbackServerContext* context = nullptr;
  bool done = false;        // OnDone has come: `context` is not to be touched
  bool cancelling = false;  // TryCancel runs on `canceller`
  bool expired = false;
  std::thread::id canceller;
};

SendDeadline::SendDeadline(grpc::CallbackServerContext* context)
    : shared_(std::make_shared<Shared>()) {
  shared_->context = context;
}

SendDeadline::~SendDeadline() = default;  // the alarm's destruction cancels it: fired = false

void SendDeadline::Arm(std::chrono::system_clock::time_point deadline) {
  if (alarm_ != nullptr) return;
  alarm_ = std::make_unique<grpc::Alarm>();
  alarm_->Set(deadline, [shared = shared_](bool fired) {
    if (!fired) return;
    grpc::CallbackServerContext* context = nullptr;
    {
      std::lock_guard lock(shared->mu);
      if (shared->done) return;
      shared->cancelling = true;
      shared->expired = true;
      shared->canceller = std::this_thread::get_id();
      context = shared->context;
    }
    context->TryCancel();  // OnDone follows, perhaps inline
    std::lock_guard lock(shared->mu);
    shared->cancelling = false;
    shared->cancelled.notify_all();
  });
}

void SendDeadline::Done() {
  std::unique_lock lock(shared_->mu);
  shared_->done = true;
  if (shared_->canceller == std::this_thread::get_id()) return;  // inline in the cancel
  shared_->cancelled.wait(lock, [this] { return !shared_->cancelling; });
}

bool SendDeadline::expired() const {
  std::lock_guard lock(shared_->mu);
  return shared_->expired;
}

}  // namespace mspddp::server
