#include <gtest/gtest.h>

#include "virial/integrate/timeline.hpp"

using namespace virial;

TEST(Timeline, BinsArePowersOfTwoAlignedToNow) {
  Timeline tl(0.0, 1.0);
  EXPECT_EQ(tl.bin_for_step(1.0, 0), kMaxTimeBin);
  EXPECT_EQ(tl.bin_for_step(2.0, 0), kMaxTimeBin);
  EXPECT_EQ(tl.bin_for_step(0.5, 0), kMaxTimeBin - 1);
  EXPECT_EQ(tl.bin_for_step(0.3, 0), kMaxTimeBin - 2);        // 0.25 <= 0.3 < 0.5
  EXPECT_DOUBLE_EQ(tl.step_time(kMaxTimeBin - 2), 0.25);
  // At t = 0.25 a step of 0.5 would not start on its own grid: it must shrink to 0.25.
  EXPECT_EQ(tl.bin_for_step(0.5, kTimeBase / 4), kMaxTimeBin - 2);
  EXPECT_EQ(tl.bin_for_step(0.5, kTimeBase / 2), kMaxTimeBin - 1);
  // Shorter than one tick.
  EXPECT_EQ(tl.bin_for_step(0.1 * tl.tick(), 0), -1);
}

TEST(Timeline, TimeOfTicks) {
  Timeline tl(2.0, 6.0);
  EXPECT_DOUBLE_EQ(tl.time(0), 2.0);
  EXPECT_DOUBLE_EQ(tl.time(kTimeBase), 6.0);
  EXPECT_DOUBLE_EQ(tl.time(kTimeBase / 4), 3.0);
}
