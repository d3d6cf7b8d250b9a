// The outbox's order of sending, without gRPC: progress events are ints, statuses strings.

#include <string>

#include "gtest/gtest.h"
#include "server/outbox.h"

namespace mspddp::server {
namespace {

using TestOutbox = Outbox<int, std::string>;
using Send = TestOutbox::Send;
constexpr char kReaderGone[] = "the client stopped reading";

// The step ends the call with `status`.
void ExpectStatus(const TestOutbox::Step& step, const std::string& status) {
  EXPECT_EQ(step.send, Send::kStatus);
  EXPECT_EQ(step.status, status);
}

TEST(OutboxTest, ProgressIsWrittenAtOnceWhenNothingIsInFlight) {
  TestOutbox outbox(kReaderGone);
  EXPECT_EQ(outbox.PostProgress(1).send, Send::kProgress);
  EXPECT_EQ(outbox.progress(), 1);
  EXPECT_TRUE(outbox.writing());
  EXPECT_EQ(outbox.WriteDone(true).send, Send::kNothing);
  EXPECT_FALSE(outbox.writing());
  EXPECT_EQ(outbox.PostProgress(2).send, Send::kProgress);
  EXPECT_EQ(outbox.progress(), 2);
}

TEST(OutboxTest, ProgressPostedWhileAWriteIsInFlightCoalescesToTheNewest) {
  TestOutbox outbox(kReaderGone);
  ASSERT_EQ(outbox.PostProgress(1).send, Send::kProgress);
  EXPECT_EQ(outbox.PostProgress(2).send, Send::kNothing);
  EXPECT_EQ(outbox.PostProgress(3).send, Send::kNothing);
  EXPECT_EQ(outbox.progress(), 1);  // the one in flight stays put
  EXPECT_EQ(outbox.WriteDone(true).send, Send::kProgress);
  EXPECT_EQ(outbox.progress(), 3);
  EXPECT_EQ(outbox.WriteDone(true).send, Send::kNothing);
}

TEST(OutboxTest, TheResultGoesAfterThePendingProgress) {
  TestOutbox outbox(kReaderGone);
  ASSERT_EQ(outbox.PostProgress(1).send, Send::kProgress);
  ASSERT_EQ(outbox.PostProgress(2).send, Send::kNothing);
  EXPECT_EQ(outbox.PostResult().send, Send::kNothing);
  EXPECT_FALSE(outbox.final_sent());
  EXPECT_EQ(outbox.WriteDone(true).send, Send::kProgress);
  EXPECT_EQ(outbox.progress(), 2);
  EXPECT_EQ(outbox.WriteDone(true).send, Send::kResult);
  EXPECT_TRUE(outbox.final_sent());
}

// Whether the progress write ahead of it succeeds or fails, a waiting status ends the call as it
// is (a failed write does not replace it with the reader-gone status).
TEST(OutboxTest, AStatusGoesAfterThePendingProgressWhateverTheWrite) {
  for (bool write_ok : {true, false}) {
    TestOutbox outbox(kReaderGone);
    ASSERT_EQ(outbox.PostProgress(1).send, Send::kProgress);
    EXPECT_EQ(outbox.PostStatus("deadline").send, Send::kNothing);
    ExpectStatus(outbox.WriteDone(write_ok), "deadline");
  }
}

TEST(OutboxTest, TheResultGoesAtOnceWhenNothingIsInFlight) {
  TestOutbox outbox(kReaderGone);
  EXPECT_EQ(outbox.PostResult().send, Send::kResult);
  EXPECT_TRUE(outbox.final_sent());
}

TEST(OutboxTest, NothingGoesAfterTheFinalItem) {
  TestOutbox outbox(kReaderGone);
  ASSERT_EQ(outbox.PostStatus("invalid").send, Send::kStatus);
  EXPECT_EQ(outbox.PostProgress(1).send, Send::kNothing);
  EXPECT_EQ(outbox.PostResult().send, Send::kNothing);
  EXPECT_EQ(outbox.PostStatus("again").send, Send::kNothing);

  TestOutbox with_result(kReaderGone);
  ASSERT_EQ(with_result.PostResult().send, Send::kResult);
  EXPECT_EQ(with_result.PostProgress(1).send, Send::kNothing);
  EXPECT_EQ(with_result.PostStatus("late").send, Send::kNothing);
}

TEST(OutboxTest, ProgressPostedAfterTheFinalItemIsDroppedEvenBehindAWrite) {
  TestOutbox outbox(kReaderGone);
  ASSERT_EQ(outbox.PostProgress(1).send, Send::kProgress);
  ASSERT_EQ(outbox.PostResult().send, Send::kNothing);
  EXPECT_EQ(outbox.PostProgress(2).send, Send::kNothing);
  EXPECT_EQ(outbox.WriteDone(true).send, Send::kResult);  // not progress 2
}

TEST(OutboxTest, AResultWrittenAloneReportsWhenItIsOut) {
  TestOutbox outbox(kReaderGone);
  ASSERT_EQ(outbox.PostResult().send, Send::kResult);
  EXPECT_EQ(outbox.WriteDone(true).send, Send::kResultWritten);

  TestOutbox lost(kReaderGone);
  ASSERT_EQ(lost.PostResult().send, Send::kResult);
  ExpectStatus(lost.WriteDone(false), kReaderGone);
}

TEST(OutboxTest, AFailedWriteDropsPendingProgressAndEndsAWaitingResult) {
  TestOutbox outbox(kReaderGone);
  ASSERT_EQ(outbox.PostProgress(1).send, Send::kProgress);
  ASSERT_EQ(outbox.PostProgress(2).send, Send::kNothing);
  ASSERT_EQ(outbox.PostResult().send, Send::kNothing);
  ExpectStatus(outbox.WriteDone(false), kReaderGone);
  EXPECT_TRUE(outbox.final_sent());
}

TEST(OutboxTest, AfterAFailedWriteProgressIsDroppedAndTheFinalItemEndsTheCallAtOnce) {
  TestOutbox outbox(kReaderGone);
  ASSERT_EQ(outbox.PostProgress(1).send, Send::kProgress);
  ASSERT_EQ(outbox.WriteDone(false).send, Send::kNothing);  // nothing final yet: the solve goes on
  EXPECT_EQ(outbox.PostProgress(2).send, Send::kNothing);
  const TestOutbox::Step result = outbox.PostResult();
  EXPECT_EQ(result.send, Send::kStatus);
  EXPECT_EQ(result.status, kReaderGone);

  TestOutbox stopped(kReaderGone);
  ASSERT_EQ(stopped.PostProgress(1).send, Send::kProgress);
  ASSERT_EQ(stopped.WriteDone(false).send, Send::kNothing);
  const TestOutbox::Step status = stopped.PostStatus("cancelled by the client");
  EXPECT_EQ(status.send, Send::kStatus);
  EXPECT_EQ(status.status, "cancelled by the client");
}

}  // namespace
}  // namespace mspddp::server
