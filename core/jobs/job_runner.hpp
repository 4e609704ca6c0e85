#pragma once
// Runs long work on worker threads. A job's body runs off the caller's thread and returns a
// completion; completions run on the thread that calls poll() (the UI thread), in finish order.
#include "core/jobs/job_progress.hpp"

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace ss {

using JobId = std::uint64_t;
// The body may throw; the exception message becomes the job's error.
using JobCompletion = std::function<void()>;
using JobBody = std::function<JobCompletion(JobProgress&)>;

struct JobInfo {
  JobId id = 0;
  std::string name;
  double fraction = 0.0;
  std::string status;
  bool running = false;  // false while queued
};

struct JobOutcome {
  JobId id = 0;
  std::string name;
  bool cancelled = false;
  std::string error;  // empty on success
};

class JobRunner {
 public:
  explicit JobRunner(unsigned workers = 1);
  ~JobRunner();  // cancels what is left and joins the workers
  JobRunner(const JobRunner&) = delete;
  JobRunner& operator=(const JobRunner&) = delete;

  JobId submit(std::string name, JobBody body);
  void cancel(JobId id);
  void cancel_all();
  // Runs finished jobs' completions on this thread; returns their outcomes.
  std::vector<JobOutcome> poll();
  // Jobs queued or running, oldest first.
  std::vector<JobInfo> active() const;
  bool idle() const;
  // Blocks until every submitted job has finished (completions still wait for poll()).
  void wait_all();

 private:
  struct Job {
    JobId id;
    std::string name;
    JobBody body;
    std::shared_ptr<JobProgress> progress;
    bool running = false;
  };
  struct Finished {
    JobOutcome outcome;
    JobCompletion completion;
  };
  void work();

  mutable std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::deque<std::shared_ptr<Job>> queue_;
  std::vector<std::shared_ptr<Job>> running_;
  std::vector<Finished> finished_;
  std::vector<std::thread> threads_;
  JobId next_id_ = 1;
  bool stopping_ = false;
};

}  // namespace ss
