#include "core/jobs/job_progress.hpp"

#include <algorithm>

namespace ss {

void JobProgress::set_fraction(double fraction) {
  if (!(fraction >= 0.0)) fraction = 0.0;  // also catches NaN
  fraction_.store(std::min(fraction, 1.0), std::memory_order_relaxed);
}

void JobProgress::set_status(std::string status) {
  std::lock_guard<std::mutex> lock(mutex_);
  status_ = std::move(status);
}

std::string JobProgress::status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return status_;
}

void set_job_fraction(JobProgress* progress, double fraction) {
  if (progress) progress->set_fraction(fraction);
}

void set_job_status(JobProgress* progress, std::string status) {
  if (progress) progress->set_status(std::move(status));
}

bool job_cancelled(const JobProgress* progress) {
  return progress && progress->cancelled();
}

void throw_if_cancelled(const JobProgress* progress) {
  if (job_cancelled(progress)) throw JobCancelled();
}

}  // namespace ss
