// Tests of the exact Euclidean distance transform against brute force, including empty and
// full feature sets, and its size checks.
#include "core/geom/distance_transform.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

namespace ss::geom {
namespace {

TEST(DistanceTransform, MatchesBruteForce) {
  const int nx = 23, ny = 17, nz = 11;
  std::mt19937 gen(5);
  for (double density : {0.002, 0.02, 0.3}) {
    std::vector<std::uint8_t> f(nx * ny * nz);
    std::bernoulli_distribution b(density);
    for (auto& v : f) v = b(gen);
    f[100] = 1;
    const auto d = squared_distance_transform(f, nx, ny, nz);
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          float best = std::numeric_limits<float>::infinity();
          for (int c = 0; c < nz; ++c)
            for (int bb = 0; bb < ny; ++bb)
              for (int a = 0; a < nx; ++a)
                if (f[a + nx * (bb + ny * c)])
                  best = std::min(best, static_cast<float>((a - i) * (a - i) + (bb - j) * (bb - j) +
                                                           (c - k) * (c - k)));
          ASSERT_EQ(d[i + nx * (j + ny * k)], best) << i << " " << j << " " << k;
        }
  }
}

TEST(DistanceTransform, EmptyFullAndThreadCounts) {
  std::vector<std::uint8_t> none(4 * 5 * 6, 0), all(4 * 5 * 6, 1);
  for (float v : squared_distance_transform(none, 4, 5, 6)) EXPECT_TRUE(std::isinf(v));
  for (float v : squared_distance_transform(all, 4, 5, 6)) EXPECT_EQ(v, 0.0f);
  std::vector<std::uint8_t> one(40 * 30 * 20, 0);
  one[12 + 40 * (7 + 30 * 3)] = 1;
  const auto many = squared_distance_transform(one, 40, 30, 20);
  tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
  EXPECT_EQ(many, squared_distance_transform(one, 40, 30, 20));
  EXPECT_EQ(many[0], 12.0f * 12 + 7 * 7 + 3 * 3);
}

TEST(DistanceTransform, RejectsBadSizes) {
  EXPECT_THROW(squared_distance_transform(std::vector<std::uint8_t>(10), 2, 2, 2),
               std::invalid_argument);
  EXPECT_THROW(squared_distance_transform({}, 0, 1, 1), std::invalid_argument);
}

}  // namespace
}  // namespace ss::geom
