#pragma once

// What a server-streaming call still has to send, and in which order: progress events, then one
// final item (the result, or a status alone); nothing after it. gRPC allows one write in flight:
// meanwhile the newest progress event replaces an unsent older one (so a slow reader never blocks
// the solver, and reads the latest progress), and the final item waits behind the write.
//
// Not thread-safe and free of gRPC: the call holds its lock around each method and carries out the
// returned Step (StartWrite, StartWriteAndFinish, Finish) after releasing it.

#include <optional>
#include <utility>

namespace mspddp::server {

template <class Event, class Status>
class Outbox {
 public:
  enum class Send {
    kNothing,        // wait for the write in flight, or drop (after the final item)
    kProgress,       // write progress() (untouched until WriteDone)
    kResult,         // write the result (the caller holds it), with the status or alone
    kResultWritten,  // the result written alone is out: finish with the status when ready
    kStatus,         // finish with `status`
  };
  struct Step {
    Send send = Send::kNothing;
    std::optional<Status> status;  // kStatus only
  };

  // `reader_gone`: the status a call ends with when a write failed before its result was out.
  explicit Outbox(Status reader_gone) : reader_gone_(std::move(reader_gone)) {}

  Step PostProgress(Event event) {
    if (failed_ || final_ != Final::kNone) return {};
    if (writing_ != Writing::kNone) {
      next_progress_ = std::move(event);  // coalesce: WriteDone sends the newest
      return {};
    }
    progress_ = std::move(event);
    writing_ = Writing::kProgress;
    return {Send::kProgress, std::nullopt};
  }

  Step PostResult() { return PostFinal(Final::kResult, std::nullopt); }
  Step PostStatus(Status status) { return PostFinal(Final::kStatus, std::move(status)); }

  // The write in flight has completed (ok = false: the client is gone, nothing more goes out).
  Step WriteDone(bool ok) {
    const Writing was = writing_;
    writing_ = Writing::kNone;
    if (was == Writing::kResult) {
      return ok ? Step{Send::kResultWritten, std::nullopt} : FinalStatus(reader_gone_);
    }
    if (!ok) {
      failed_ = true;
      next_progress_.reset();
      if (final_ == Final::kNone || final_sent_) return {};
      return FinalStatus(final_ == Final::kStatus ? *final_status_ : reader_gone_);
    }
    if (next_progress_) {
      progress_ = std::move(*next_progress_);
      next_progress_.reset();
      writing_ = Writing::kProgress;
      return {Send::kProgress, std::nullopt};
    }
    return SendFinal();
  }

  const Event& progress() const { return progress_; }
  bool writing() const { return writing_ != Writing::kNone; }
  // The final item has been handed out (as kResult or kStatus): nothing more will be.
  bool final_sent() const { return final_sent_; }

 private:
  enum class Writing { kNone, kProgress, kResult };
  enum class Final { kNone, kResult, kStatus };

  Step PostFinal(Final final, std::optional<Status> status) {
    if (final_ != Final::kNone) return {};  // only the first final item counts
    final_ = final;
    final_status_ = std::move(status);
    if (failed_ && final == Final::kResult) return FinalStatus(reader_gone_);
    if (writing_ != Writing::kNone) return {};  // WriteDone sends it
    return SendFinal();
  }

  Step SendFinal() {
    if (final_ == Final::kNone || final_sent_) return {};
    if (final_ == Final::kStatus) return FinalStatus(*final_status_);
    final_sent_ = true;
    // A result written with its status has no WriteDone: the call is over, and this stays set.
    writing_ = Writing::kResult;
    return {Send::kResult, std::nullopt};
  }

  Step FinalStatus(Status status) {
    final_sent_ = true;
    return {Send::kStatus, std::move(status)};
  }

  const Status reader_gone_;
  Event progress_;  // written, or being written
  std::optional<Event> next_progress_;
  Writing writing_ = Writing::kNone;
  Final final_ = Final::kNone;
  std::optional<Status> final_status_;
  bool final_sent_ = false;
  bool failed_ = false;  // a write failed
};

}  // namespace mspddp::server
