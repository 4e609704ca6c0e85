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

}  // namespace ss
