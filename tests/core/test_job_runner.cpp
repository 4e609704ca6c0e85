// Job runner: completions on the polling thread, progress, cancellation of queued, running and
// finished jobs, errors, shutdown with work in flight.
#include "core/jobs/job_runner.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <future>
#include <limits>
#include <stdexcept>

namespace ss {
namespace {

using namespace std::chrono_literals;

// Generous bound for anything that should happen "soon"; only reached when something is broken.
constexpr auto kTimeout = 10s;

// Spins (with short sleeps) until `cond` holds or the timeout passes.
template <class Cond>
bool eventually(Cond cond) {
  const auto deadline = std::chrono::steady_clock::now() + kTimeout;
  while (!cond()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

// A gate a job body waits on; the test opens it. Bodies also give up when cancelled.
struct Gate {
  std::atomic<bool> open{false};
  std::atomic<bool> entered{false};
  // Returns true if the gate opened, false if the job was cancelled first.
  bool wait(const JobProgress& p) {
    entered = true;
    const auto deadline = std::chrono::steady_clock::now() + kTimeout;
    while (!open) {
      if (p.cancelled()) return false;
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(1ms);
    }
    return true;
  }
};

// Runs `fn` on another thread and fails the whole program if it has not returned within the
// timeout: a hung destructor must show up as a failure, not as a stuck test run.
template <class Fn>
void must_return(const char* what, Fn fn) {
  std::promise<void> done;
  std::future<void> f = done.get_future();
  std::thread t([&] {
    fn();
    done.set_value();
  });
  if (f.wait_for(kTimeout) != std::future_status::ready) {
    std::fprintf(stderr, "%s did not return within the timeout\n", what);
    std::fflush(stderr);
    std::_Exit(1);
  }
  t.join();
}

TEST(JobProgress, ClampsAndReportsStatus) {
  JobProgress p;
  EXPECT_EQ(p.fraction(), 0.0);
  p.set_fraction(0.25);
  EXPECT_EQ(p.fraction(), 0.25);
  p.set_fraction(1.5);
  EXPECT_EQ(p.fraction(), 1.0);
  p.set_fraction(-2.0);
  EXPECT_EQ(p.fraction(), 0.0);
  p.set_fraction(std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(p.fraction(), 0.0);
  p.set_fraction(std::numeric_limits<double>::infinity());
  EXPECT_EQ(p.fraction(), 1.0);
  p.set_status("reading");
  EXPECT_EQ(p.status(), "reading");
  EXPECT_FALSE(p.cancelled());
  p.request_cancel();
  EXPECT_TRUE(p.cancelled());
}

TEST(JobRunner, CompletionRunsOnlyOnThePollingThread) {
  JobRunner runner(2);
  const std::thread::id ui = std::this_thread::get_id();
  std::atomic<int> body_runs{0};
  std::atomic<bool> body_off_ui{true};
  int completions = 0;
  std::vector<std::thread::id> completion_threads;
  std::vector<JobId> ids;
  for (int i = 0; i < 6; ++i)
    ids.push_back(runner.submit("job " + std::to_string(i), [&](JobProgress&) -> JobCompletion {
      ++body_runs;
      if (std::this_thread::get_id() == ui) body_off_ui = false;
      return [&] {
        ++completions;
        completion_threads.push_back(std::this_thread::get_id());
      };
    }));
  for (std::size_t i = 1; i < ids.size(); ++i) EXPECT_GT(ids[i], ids[i - 1]);

  runner.wait_all();
  EXPECT_EQ(body_runs, 6);
  EXPECT_TRUE(body_off_ui);
  EXPECT_TRUE(runner.idle());
  EXPECT_TRUE(runner.active().empty());
  EXPECT_EQ(completions, 0);  // nothing ran before poll()

  const std::vector<JobOutcome> outcomes = runner.poll();
  ASSERT_EQ(outcomes.size(), 6u);
  EXPECT_EQ(completions, 6);
  for (std::thread::id t : completion_threads) EXPECT_EQ(t, ui);
  for (const JobOutcome& o : outcomes) {
    EXPECT_FALSE(o.cancelled);
    EXPECT_TRUE(o.error.empty()) << o.error;
    EXPECT_EQ(o.name, "job " + std::to_string(o.id - ids[0]));
  }
  EXPECT_TRUE(runner.poll().empty());  // each outcome is reported once
}

TEST(JobRunner, CompletionsRunInFinishOrder) {
  JobRunner runner(1);
  std::vector<int> seen;
  for (int i = 0; i < 5; ++i)
    runner.submit("ordered", [&seen, i](JobProgress&) -> JobCompletion {
      return [&seen, i] { seen.push_back(i); };
    });
  runner.wait_all();
  const auto outcomes = runner.poll();
  ASSERT_EQ(outcomes.size(), 5u);
  EXPECT_EQ(seen, (std::vector<int>{0, 1, 2, 3, 4}));
  for (std::size_t i = 1; i < outcomes.size(); ++i) EXPECT_GT(outcomes[i].id, outcomes[i - 1].id);
}

TEST(JobRunner, ProgressIsVisibleFromActive) {
  JobRunner runner(1);
  Gate gate;
  const JobId running = runner.submit("fit", [&](JobProgress& p) -> JobCompletion {
    p.set_fraction(0.5);
    p.set_status("iteration 50 of 100");
    gate.wait(p);
    p.set_fraction(1.0);
    return nullptr;
  });
  const JobId queued = runner.submit("scan", [](JobProgress&) -> JobCompletion { return nullptr; });

  ASSERT_TRUE(eventually([&] {
    const auto a = runner.active();
    return !a.empty() && a[0].fraction == 0.5;
  }));
  const std::vector<JobInfo> active = runner.active();
  ASSERT_EQ(active.size(), 2u);
  EXPECT_EQ(active[0].id, running);
  EXPECT_EQ(active[0].name, "fit");
  EXPECT_TRUE(active[0].running);
  EXPECT_EQ(active[0].status, "iteration 50 of 100");
  EXPECT_EQ(active[1].id, queued);
  EXPECT_EQ(active[1].name, "scan");
  EXPECT_FALSE(active[1].running);
  EXPECT_EQ(active[1].fraction, 0.0);
  EXPECT_FALSE(runner.idle());

  gate.open = true;
  runner.wait_all();
  EXPECT_TRUE(runner.active().empty());
  EXPECT_EQ(runner.poll().size(), 2u);
}

TEST(JobRunner, CancelQueuedJob) {
  JobRunner runner(1);
  Gate gate;
  runner.submit("blocker", [&](JobProgress& p) -> JobCompletion {
    gate.wait(p);
    return nullptr;
  });
  std::atomic<bool> queued_ran{false};
  bool queued_completed = false;
  const JobId queued = runner.submit("queued", [&](JobProgress&) -> JobCompletion {
    queued_ran = true;
    return [&] { queued_completed = true; };
  });
  ASSERT_TRUE(eventually([&] { return gate.entered.load(); }));

  runner.cancel(queued);
  std::vector<JobOutcome> outcomes = runner.poll();  // reported at once, before the blocker ends
  ASSERT_EQ(outcomes.size(), 1u);
  EXPECT_EQ(outcomes[0].id, queued);
  EXPECT_EQ(outcomes[0].name, "queued");
  EXPECT_TRUE(outcomes[0].cancelled);
  ASSERT_EQ(runner.active().size(), 1u);

  gate.open = true;
  runner.wait_all();
  outcomes = runner.poll();
  ASSERT_EQ(outcomes.size(), 1u);
  EXPECT_FALSE(outcomes[0].cancelled);
  EXPECT_FALSE(queued_ran);
  EXPECT_FALSE(queued_completed);
  runner.cancel(queued);  // cancelling what is gone is harmless
  runner.cancel(9999);
  EXPECT_TRUE(runner.poll().empty());
}

TEST(JobRunner, CancelRunningJobSkipsItsCompletion) {
  JobRunner runner(1);
  std::atomic<bool> started{false};
  std::atomic<bool> saw_cancel{false};
  bool completed = false;
  const JobId id = runner.submit("long", [&](JobProgress& p) -> JobCompletion {
    started = true;
    const auto deadline = std::chrono::steady_clock::now() + kTimeout;
    while (!p.cancelled() && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(1ms);
    saw_cancel = p.cancelled();
    // A body that ignores cancellation and returns a completion anyway must not have it run.
    return [&] { completed = true; };
  });
  ASSERT_TRUE(eventually([&] { return started.load(); }));
  runner.cancel(id);
  runner.wait_all();
  EXPECT_TRUE(saw_cancel);
  const auto outcomes = runner.poll();
  ASSERT_EQ(outcomes.size(), 1u);
  EXPECT_EQ(outcomes[0].id, id);
  EXPECT_TRUE(outcomes[0].cancelled);
  EXPECT_FALSE(completed);
}

TEST(JobRunner, CancelAfterFinishBeforePollSkipsCompletion) {
  // The UI cannot know whether a job has just finished; a cancel it issues before the next poll
  // must still keep the result out of the scene.
  JobRunner runner(1);
  bool completed = false;
  const JobId id = runner.submit(
      "quick", [&](JobProgress&) -> JobCompletion { return [&] { completed = true; }; });
  runner.wait_all();
  runner.cancel(id);
  const auto outcomes = runner.poll();
  ASSERT_EQ(outcomes.size(), 1u);
  EXPECT_TRUE(outcomes[0].cancelled);
  EXPECT_FALSE(completed);
}

TEST(JobRunner, CancelAll) {
  JobRunner runner(1);
  Gate gate;
  bool completed = false;
  runner.submit("running", [&](JobProgress& p) -> JobCompletion {
    gate.wait(p);
    return [&] { completed = true; };
  });
  for (int i = 0; i < 3; ++i)
    runner.submit("queued",
                  [&](JobProgress&) -> JobCompletion { return [&] { completed = true; }; });
  ASSERT_TRUE(eventually([&] { return gate.entered.load(); }));
  runner.cancel_all();
  runner.wait_all();
  const auto outcomes = runner.poll();
  ASSERT_EQ(outcomes.size(), 4u);
  for (const JobOutcome& o : outcomes) EXPECT_TRUE(o.cancelled) << o.name;
  EXPECT_FALSE(completed);
  EXPECT_TRUE(runner.idle());
}

TEST(JobRunner, ExceptionsBecomeErrors) {
  JobRunner runner(1);
  bool completed = false;
  runner.submit("throws", [](JobProgress&) -> JobCompletion {
    throw std::runtime_error("scan.json:3: missing \"frames\"");
  });
  runner.submit("throws int", [](JobProgress&) -> JobCompletion { throw 42; });
  runner.submit("completion throws", [](JobProgress&) -> JobCompletion {
    return [] { throw std::invalid_argument("bad result"); };
  });
  runner.submit("completion throws int",
                [](JobProgress&) -> JobCompletion { return [] { throw 7; }; });
  runner.submit("no body", JobBody{});
  runner.submit("fine", [&](JobProgress&) -> JobCompletion { return [&] { completed = true; }; });
  runner.wait_all();
  std::vector<JobOutcome> outcomes;
  ASSERT_NO_THROW(outcomes = runner.poll());
  ASSERT_EQ(outcomes.size(), 6u);
  EXPECT_EQ(outcomes[0].error, "scan.json:3: missing \"frames\"");
  EXPECT_FALSE(outcomes[0].cancelled);
  EXPECT_FALSE(outcomes[1].error.empty());
  EXPECT_EQ(outcomes[2].error, "bad result");
  EXPECT_FALSE(outcomes[3].error.empty());
  EXPECT_FALSE(outcomes[4].error.empty());
  EXPECT_TRUE(outcomes[5].error.empty());
  EXPECT_TRUE(completed);  // one failing job does not stop the others' completions
}

TEST(JobRunner, WorkersRunInParallel) {
  JobRunner runner(2);
  std::atomic<int> inside{0};
  std::atomic<bool> both{false};
  for (int i = 0; i < 2; ++i)
    runner.submit("parallel", [&](JobProgress&) -> JobCompletion {
      ++inside;
      both = eventually([&] { return inside.load() == 2; });
      return nullptr;
    });
  runner.wait_all();
  EXPECT_TRUE(both);
  EXPECT_EQ(runner.poll().size(), 2u);
}

TEST(JobRunner, ZeroWorkersStillRuns) {
  JobRunner runner(0);
  bool completed = false;
  runner.submit("one", [&](JobProgress&) -> JobCompletion { return [&] { completed = true; }; });
  runner.wait_all();
  runner.poll();
  EXPECT_TRUE(completed);
}

TEST(JobRunner, WaitAllOnIdleRunnerReturns) {
  JobRunner runner(1);
  must_return("wait_all on an idle runner", [&] { runner.wait_all(); });
  EXPECT_TRUE(runner.idle());
  EXPECT_TRUE(runner.poll().empty());
}

TEST(JobRunner, WaitAllWaitsForEveryJob) {
  JobRunner runner(2);
  std::atomic<int> done{0};
  for (int i = 0; i < 8; ++i)
    runner.submit("sleep", [&](JobProgress& p) -> JobCompletion {
      for (int k = 1; k <= 5; ++k) {
        std::this_thread::sleep_for(1ms);
        p.set_fraction(k / 5.0);
      }
      ++done;
      return nullptr;
    });
  runner.wait_all();
  EXPECT_EQ(done, 8);
  EXPECT_TRUE(runner.idle());
  EXPECT_EQ(runner.poll().size(), 8u);
}

TEST(JobRunner, DestructorWithRunningJobsDoesNotHang) {
  std::atomic<bool> started{false};
  std::atomic<bool> saw_cancel{false};
  std::atomic<int> queued_runs{0};
  bool completed = false;
  auto runner = std::make_unique<JobRunner>(1);
  runner->submit("long", [&](JobProgress& p) -> JobCompletion {
    started = true;
    const auto deadline = std::chrono::steady_clock::now() + kTimeout;
    while (!p.cancelled() && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(1ms);
    saw_cancel = p.cancelled();
    return [&] { completed = true; };
  });
  for (int i = 0; i < 3; ++i)
    runner->submit("queued", [&](JobProgress&) -> JobCompletion {
      ++queued_runs;
      return nullptr;
    });
  ASSERT_TRUE(eventually([&] { return started.load(); }));
  const auto t0 = std::chrono::steady_clock::now();
  must_return("~JobRunner", [&] { runner.reset(); });
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);
  EXPECT_TRUE(saw_cancel);
  EXPECT_EQ(queued_runs, 0);
  EXPECT_FALSE(completed);
}

TEST(JobRunner, DestructorWithFinishedUnpolledJobs) {
  bool completed = false;
  {
    JobRunner runner(2);
    for (int i = 0; i < 4; ++i)
      runner.submit("done",
                    [&](JobProgress&) -> JobCompletion { return [&] { completed = true; }; });
    runner.wait_all();
  }
  EXPECT_FALSE(completed);
}

TEST(JobRunner, CompletionMaySubmitMoreWork) {
  // A completion may queue follow-up work (e.g. a fit chaining a bake).
  JobRunner runner(1);
  int follow_up = 0;
  runner.submit("first", [&](JobProgress&) -> JobCompletion {
    return [&] {
      runner.submit("second", [&](JobProgress&) -> JobCompletion { return [&] { ++follow_up; }; });
    };
  });
  runner.wait_all();
  EXPECT_EQ(runner.poll().size(), 1u);
  runner.wait_all();
  EXPECT_EQ(runner.poll().size(), 1u);
  EXPECT_EQ(follow_up, 1);
}

}  // namespace
}  // namespace ss
