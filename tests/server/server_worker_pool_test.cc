// The pool lending an idle worker to a running solve (WorkerContext::help, core/parallel_help.h):
// only when a worker is idle and no call waits, and never at a call's expense.

#include <gtest/gtest.h>

#include <condition_variable>
#include <mutex>
#include <thread>

#include "server/worker_pool.h"

namespace mspddp::server {
namespace {

TEST(WorkerPoolHelpTest, AnIdleWorkerRunsTheOfferedTask) {
  WorkerPool pool(2, 0);
  pool.WaitReady();
  std::mutex mu;
  std::condition_variable cv;
  bool done = false, offered = false, joined = false;
  std::thread::id job_thread, task_thread;
  ASSERT_TRUE(pool.TrySubmit([&](WorkerContext& context) {
    job_thread = std::this_thread::get_id();
    auto task = [&] { task_thread = std::this_thread::get_id(); };
    offered = context.help->TryStart(task);
    if (offered) joined = context.help->Join();
    std::lock_guard lock(mu);
    done = true;
    cv.notify_all();
  }));
  {
    std::unique_lock lock(mu);
    cv.wait(lock, [&] { return done; });
  }
  ASSERT_TRUE(offered);
  // The idle worker may not have woken before Join: then the task was withdrawn, unrun.
  if (joined) {
    EXPECT_NE(task_thread, job_thread);
    EXPECT_NE(task_thread, std::thread::id());
  } else {
    EXPECT_EQ(task_thread, std::thread::id());
  }
  pool.Stop();
  EXPECT_EQ(pool.helped(), joined ? 1 : 0);
}

TEST(WorkerPoolHelpTest, OneWorkerHasNoneToLend) {
  WorkerPool pool(1, 0);
  pool.WaitReady();
  bool offered = true;
  ASSERT_TRUE(
      pool.TrySubmit([&](WorkerContext& context) { offered = context.help->TryStart([] {}); }));
  pool.Stop();
  EXPECT_FALSE(offered);
  EXPECT_EQ(pool.helped(), 0);
}

// A call submitted from the solve itself is waiting or running on the other worker: no help.
TEST(WorkerPoolHelpTest, NoHelpWhileACallWaitsOrRunsOnTheOtherWorker) {
  WorkerPool pool(2, 1);
  pool.WaitReady();
  std::mutex mu;
  std::condition_variable cv;
  bool release = false, offered = true, submitted = false;
  ASSERT_TRUE(pool.TrySubmit([&](WorkerContext& context) {
    submitted = pool.TrySubmit([&](WorkerContext&) {
      std::unique_lock lock(mu);
      cv.wait(lock, [&] { return release; });
    });
    offered = context.help->TryStart([] {});
    if (offered) context.help->Join();
    std::lock_guard lock(mu);
    release = true;
    cv.notify_all();
  }));
  {
    std::unique_lock lock(mu);
    cv.wait(lock, [&] { return release; });  // before Stop, which refuses new calls
  }
  pool.Stop();
  EXPECT_TRUE(submitted);
  EXPECT_FALSE(offered);
}

// While the other worker runs a help task, a call arriving at a full pool (max_queue 0) is taken,
// not refused, and runs once the task returns.
TEST(WorkerPoolHelpTest, ACallArrivingDuringHelpIsQueuedForTheHelpingWorker) {
  WorkerPool pool(2, 0);
  pool.WaitReady();
  std::mutex mu;
  std::condition_variable cv;
  bool task_started = false, task_release = false, call_ran = false, submitted = false;
  bool joined = false, offered = false;
  ASSERT_TRUE(pool.TrySubmit([&](WorkerContext& context) {
    auto task = [&] {
      std::unique_lock lock(mu);
      task_started = true;
      cv.notify_all();
      cv.wait(lock, [&] { return task_release; });
    };
    // Offer until the idle worker takes one (it may not have woken before a Join); bounded.
    for (int attempt = 0; attempt < 1000 && !joined; ++attempt) {
      offered = context.help->TryStart(task);
      if (offered) joined = context.help->Join();
      if (!joined) std::this_thread::yield();
    }
  }));
  {
    std::unique_lock lock(mu);
    ASSERT_TRUE(cv.wait_for(lock, std::chrono::seconds(30), [&] { return task_started; }));
  }
  submitted = pool.TrySubmit([&](WorkerContext&) {
    std::lock_guard lock(mu);
    call_ran = true;
  });
  {
    std::lock_guard lock(mu);
    EXPECT_FALSE(call_ran);
    task_release = true;
  }
  cv.notify_all();
  pool.Stop();
  EXPECT_TRUE(submitted);
  EXPECT_TRUE(call_ran);
  EXPECT_TRUE(joined);
  EXPECT_EQ(pool.helped(), 1);
}

}  // namespace
}  // namespace mspddp::server
