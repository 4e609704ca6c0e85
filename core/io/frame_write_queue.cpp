#include "core/io/frame_write_queue.hpp"

#include <chrono>
#include <stdexcept>

namespace ss {

namespace {

using Clock = std::chrono::steady_clock;

double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

}  // namespace

FrameWriteQueue::FrameWriteQueue(Write write, std::size_t capacity)
    : write_(std::move(write)), slots_(capacity < 1 ? 1 : capacity) {
  for (std::size_t i = slots_.size(); i-- > 0;) free_.push_back(i);
  thread_ = std::thread([this] { run(); });
}

FrameWriteQueue::~FrameWriteQueue() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    queued_.clear();
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void FrameWriteQueue::rethrow_error() {
  if (error_) std::rethrow_exception(error_);
}

void FrameWriteQueue::push(std::size_t frame, const anim::RigidPose& pose,
                           const StrandSetData& strands) {
  std::size_t slot;
  const auto t0 = Clock::now();
  {
    std::unique_lock lock(mutex_);
    if (stopping_) throw std::logic_error("FrameWriteQueue::push after finish");
    changed_.wait(lock, [&] { return !free_.empty() || error_; });
    if (error_) wait_ms_ += ms_between(t0, Clock::now());
    rethrow_error();
    slot = free_.back();
    free_.pop_back();
  }
  // The slot is ours alone until queued: copy without holding the lock.
  Slot& s = slots_[slot];
  s.frame = frame;
  s.pose = pose;
  s.strands = strands;
  {
    std::lock_guard lock(mutex_);
    queued_.push_back(slot);
    wait_ms_ += ms_between(t0, Clock::now());
  }
  changed_.notify_all();
}

void FrameWriteQueue::finish() {
  {
    std::unique_lock lock(mutex_);
    const auto t0 = Clock::now();
    changed_.wait(lock, [&] { return free_.size() == slots_.size() || error_; });
    wait_ms_ += ms_between(t0, Clock::now());
    stopping_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
  rethrow_error();
}

void FrameWriteQueue::run() {
  std::unique_lock lock(mutex_);
  for (;;) {
    changed_.wait(lock, [&] { return !queued_.empty() || stopping_; });
    if (queued_.empty()) return;  // stopping with nothing left
    const std::size_t slot = queued_.front();
    queued_.pop_front();
    lock.unlock();
    const Slot& s = slots_[slot];
    std::exception_ptr error;
    const auto t0 = Clock::now();
    try {
      write_(s.frame, s.pose, s.strands);
    } catch (...) {
      error = std::current_exception();
    }
    const auto t1 = Clock::now();
    lock.lock();
    write_ms_ += ms_between(t0, t1);
    free_.push_back(slot);
    if (error) {
      error_ = error;
      queued_.clear();  // the frames after a failed one are not written
      changed_.notify_all();
      return;
    }
    ++written_;
    changed_.notify_all();
  }
}

}  // namespace ss
