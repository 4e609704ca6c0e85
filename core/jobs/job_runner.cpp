#include "core/jobs/job_runner.hpp"

#include <algorithm>
#include <exception>

namespace ss {

JobRunner::JobRunner(unsigned workers) {
  workers = std::max(1u, workers);
  for (unsigned i = 0; i < workers; ++i) threads_.emplace_back([this] { work(); });
}

JobRunner::~JobRunner() {
  std::deque<std::shared_ptr<Job>> never_started;  // released after the lock
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    for (auto& job : running_) job->progress->request_cancel();
    never_started.swap(queue_);
  }
  wake_.notify_all();
  for (auto& t : threads_) t.join();
}

JobId JobRunner::submit(std::string name, JobBody body) {
  auto job = std::make_shared<Job>();
  job->name = std::move(name);
  job->body = std::move(body);
  job->progress = std::make_shared<JobProgress>();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job->id = next_id_++;
    queue_.push_back(job);
  }
  wake_.notify_one();
  return job->id;
}

void JobRunner::cancel(JobId id) {
  // Captured state is released after the lock: destroying it may take time or re-enter.
  std::shared_ptr<Job> dropped_job;
  JobCompletion dropped_completion;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& job : running_)
      if (job->id == id) job->progress->request_cancel();
    auto it = std::find_if(queue_.begin(), queue_.end(), [&](auto& j) { return j->id == id; });
    if (it != queue_.end()) {
      finished_.push_back({{id, (*it)->name, true, {}}, nullptr});
      dropped_job = std::move(*it);
      queue_.erase(it);
      done_.notify_all();
    }
    // A job that finished but whose completion has not been polled yet is still cancellable:
    // the caller cannot tell it apart from a running one, and its result must not land.
    for (auto& f : finished_)
      if (f.outcome.id == id && !f.outcome.cancelled) {
        f.outcome.cancelled = true;
        dropped_completion = std::move(f.completion);
        f.completion = nullptr;
      }
  }
}

void JobRunner::cancel_all() {
  std::vector<JobId> ids;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& j : queue_) ids.push_back(j->id);
    for (auto& j : running_) ids.push_back(j->id);
    for (auto& f : finished_) ids.push_back(f.outcome.id);
  }
  for (JobId id : ids) cancel(id);
}

void JobRunner::work() {
  for (;;) {
    std::shared_ptr<Job> job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      job = queue_.front();
      queue_.pop_front();
      job->running = true;
      running_.push_back(job);
    }
    Finished result{{job->id, job->name, false, {}}, nullptr};
    try {
      result.completion = job->body(*job->progress);
    } catch (const std::exception& e) {
      result.outcome.error = e.what();
    } catch (...) {
      result.outcome.error = "unknown error";
    }
    JobCompletion dropped;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      // Checked under the lock cancel() takes: a cancel either lands here or finds the job in
      // finished_, never in between.
      result.outcome.cancelled = job->progress->cancelled();
      if (result.outcome.cancelled) {  // a cancelled job changes nothing
        dropped = std::move(result.completion);
        result.completion = nullptr;
      }
      running_.erase(std::remove(running_.begin(), running_.end(), job), running_.end());
      finished_.push_back(std::move(result));
    }
    done_.notify_all();
    dropped = nullptr;
    job.reset();
  }
}

std::vector<JobOutcome> JobRunner::poll() {
  std::vector<Finished> finished;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    finished.swap(finished_);
  }
  std::vector<JobOutcome> outcomes;
  for (auto& f : finished) {
    if (f.completion && f.outcome.error.empty()) {
      // A throwing completion must not lose the outcomes polled with it.
      try {
        f.completion();
      } catch (const std::exception& e) {
        f.outcome.error = e.what();
      } catch (...) {
        f.outcome.error = "unknown error";
      }
    }
    outcomes.push_back(std::move(f.outcome));
  }
  return outcomes;
}

std::vector<JobInfo> JobRunner::active() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<JobInfo> out;
  for (auto& j : running_)
    out.push_back({j->id, j->name, j->progress->fraction(), j->progress->status(), true});
  for (auto& j : queue_) out.push_back({j->id, j->name, 0.0, "queued", false});
  std::sort(out.begin(), out.end(), [](auto& a, auto& b) { return a.id < b.id; });
  return out;
}

bool JobRunner::idle() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return queue_.empty() && running_.empty();
}

void JobRunner::wait_all() {
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [&] { return queue_.empty() && running_.empty(); });
}

}  // namespace ss
