#pragma once
// Frames handed from a simulation to one writer thread through a bounded queue, so the
// simulation does not wait on the disk unless the disk falls behind: then push() waits for a free
// slot (back-pressure), and memory stays at `capacity` frames. A write that throws stops the
// writing; its exception comes back, unchanged, from the next push() or finish().
#include "core/anim/rigid_pose.hpp"
#include "core/scene/strand_set.hpp"

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace ss {

class FrameWriteQueue {
 public:
  // Writes one frame; runs on the writer thread, one frame at a time, in push order.
  using Write = std::function<void(std::size_t frame, const anim::RigidPose& pose,
                                   const StrandSetData& strands)>;

  // Starts the writer thread with `capacity` (at least 1) frame slots.
  explicit FrameWriteQueue(Write write, std::size_t capacity = 3);
  FrameWriteQueue(const FrameWriteQueue&) = delete;
  FrameWriteQueue& operator=(const FrameWriteQueue&) = delete;
  // Stops the thread; frames still queued are dropped (call finish() to write them).
  ~FrameWriteQueue();

  // Copies the frame into a free slot (a slot's arrays are reused, so a frame of the same size
  // allocates nothing) and queues it, waiting while every slot is queued or being written.
  // Rethrows the writer's error, after which nothing more is written.
  void push(std::size_t frame, const anim::RigidPose& pose, const StrandSetData& strands);
  // Waits until every pushed frame is written and stops the thread; rethrows the writer's error.
  void finish();

  // Milliseconds the writer spent in `write`, and push() and finish() spent on the writer's
  // behalf: copying frames, waiting for a free slot and, in finish(), for the frames still queued
  // (the simulation held up by the writer). Read after finish().
  double write_ms() const { return write_ms_; }
  double wait_ms() const { return wait_ms_; }
  std::size_t frames_written() const { return written_; }

 private:
  struct Slot {
    std::size_t frame = 0;
    anim::RigidPose pose;
    StrandSetData strands;
  };
  void run();
  void rethrow_error();

  Write write_;
  std::vector<Slot> slots_;
  std::vector<std::size_t> free_;   // slot indices ready to fill
  std::deque<std::size_t> queued_;  // slot indices to write, in order
  std::mutex mutex_;
  std::condition_variable changed_;
  bool stopping_ = false;
  std::exception_ptr error_;
  double write_ms_ = 0, wait_ms_ = 0;
  std::size_t written_ = 0;
  std::thread thread_;  // last: starts once the members it uses exist
};

}  // namespace ss
