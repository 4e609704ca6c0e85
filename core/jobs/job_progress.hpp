#pragma once
// Progress counter and cancellation token shared between a running job and whoever watches it.
#include <atomic>
#include <mutex>
#include <stdexcept>
#include <string>

namespace ss {

class JobProgress {
 public:
  // Fraction done in [0, 1]; values outside are clamped.
  void set_fraction(double fraction);
  double fraction() const { return fraction_.load(std::memory_order_relaxed); }
  void set_status(std::string status);
  std::string status() const;

  void request_cancel() { cancel_.store(true, std::memory_order_relaxed); }
  bool cancelled() const { return cancel_.load(std::memory_order_relaxed); }
  // The flag request_cancel sets, for solvers that poll it themselves.
  const std::atomic<bool>* cancel_flag() const { return &cancel_; }

 private:
  std::atomic<double> fraction_{0.0};
  std::atomic<bool> cancel_{false};
  mutable std::mutex mutex_;
  std::string status_;
};

// Thrown by the pipeline jobs (core/*/*_job.hpp) when their JobProgress was asked to cancel.
struct JobCancelled : std::runtime_error {
  JobCancelled() : std::runtime_error("cancelled") {}
};

// The pipeline jobs take a JobProgress that may be null (nobody watching); these do nothing then.
void set_job_fraction(JobProgress* progress, double fraction);
void set_job_status(JobProgress* progress, std::string status);
bool job_cancelled(const JobProgress* progress);
// Throws JobCancelled when `progress` (may be null) was asked to cancel.
void throw_if_cancelled(const JobProgress* progress);

}  // namespace ss
