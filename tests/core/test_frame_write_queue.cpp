// The bounded frame queue between a simulation and its writer thread: frames written in order
// with their own data, back-pressure when the writer is slower, and a writer's error coming
// back from push() or finish().
#include "core/io/file_error.hpp"
#include "core/io/frame_write_queue.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

namespace ss {
namespace {

StrandSetData frame_strands(std::size_t f) {
  StrandSetData s = StrandSetData::uniform(4, 3);
  s.positions.setConstant(static_cast<float>(f));
  return s;
}

TEST(FrameWriteQueue, WritesEveryFrameInOrderWithItsOwnData) {
  std::vector<std::size_t> frames;
  std::vector<float> values;
  {
    FrameWriteQueue queue(
        [&](std::size_t f, const anim::RigidPose& pose, const StrandSetData& s) {
          frames.push_back(f);
          values.push_back(s.positions(5, 1));
          EXPECT_FLOAT_EQ(pose.translation.x(), static_cast<float>(f));
        },
        2);
    for (std::size_t f = 0; f < 7; ++f) {
      anim::RigidPose pose;
      pose.translation.x() = static_cast<float>(f);
      StrandSetData s = frame_strands(f);
      queue.push(f, pose, s);
      s.positions.setConstant(-1);  // the queue holds its own copy
    }
    queue.finish();
    EXPECT_EQ(queue.frames_written(), 7u);
  }
  EXPECT_EQ(frames, (std::vector<std::size_t>{0, 1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(values, (std::vector<float>{0, 1, 2, 3, 4, 5, 6}));
}

TEST(FrameWriteQueue, APushWaitsWhileTheSlotsAreFull) {
  FrameWriteQueue queue(
      [&](std::size_t, const anim::RigidPose&, const StrandSetData&) {
        std::this_thread::sleep_for(std::chrono::milliseconds(15));
      },
      2);
  const StrandSetData s = frame_strands(0);
  for (std::size_t f = 0; f < 6; ++f) queue.push(f, {}, s);
  queue.finish();
  // Six frames of 15 ms through two slots: the pushes wait for most of the writing.
  EXPECT_GT(queue.wait_ms(), 40.0);
  EXPECT_GT(queue.write_ms(), 80.0);
}

TEST(FrameWriteQueue, AWriteErrorComesBackAndStopsTheWriting) {
  std::vector<std::size_t> written;
  FrameWriteQueue queue(
      [&](std::size_t f, const anim::RigidPose&, const StrandSetData&) {
        if (f == 2) throw FileError("out/frame_0002.hair", "disk full");
        written.push_back(f);
      },
      1);
  const StrandSetData s = frame_strands(0);
  bool thrown = false;
  try {
    for (std::size_t f = 0; f < 50; ++f) queue.push(f, {}, s);
    queue.finish();
  } catch (const FileError& e) {
    thrown = true;
    EXPECT_EQ(std::string(e.what()), "out/frame_0002.hair: disk full");
  }
  EXPECT_TRUE(thrown);
  EXPECT_EQ(written, (std::vector<std::size_t>{0, 1}));
  EXPECT_THROW(queue.finish(), FileError);
}

}  // namespace
}  // namespace ss
