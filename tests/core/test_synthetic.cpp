#include "core/synthetic/demo_scene.hpp"
#include <gtest/gtest.h>
TEST(Synthetic, Placeholder) { EXPECT_TRUE(true); }
