#pragma once
// CPU-side vertex data for drawing strands: interleaved position, tangent, arc parameter and
// colour, plus a GL_LINES index list ordered so that any prefix is an evenly spread subset of
// strands (level of detail is then a shorter draw of the same buffers).
#include "core/scene/strand_set.hpp"

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

namespace ss {

struct StrandVertex {
  float position[3];
  float tangent[3];  // unit direction towards the tip (the last point repeats the previous one)
  float param;       // 0 at the root, 1 at the tip
  float color[3];
};
static_assert(sizeof(StrandVertex) == 40, "tightly packed vertex");

constexpr std::uint32_t kStripRestart = 0xFFFFFFFFu;

// Leaves elements uninitialised on resize: the vertex array of a big set (400 MB for 10 M points)
// is written once anyway, and zeroing it first cost a third of building it.
template <class T>
struct UninitialisedAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = UninitialisedAllocator<U>;
  };
  UninitialisedAllocator() = default;
  template <class U>
  UninitialisedAllocator(const UninitialisedAllocator<U>&) noexcept {}
  template <class U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

struct StrandGeometry {
  std::vector<StrandVertex, UninitialisedAllocator<StrandVertex>> vertices;
  // Each drawn strand's point indices followed by kStripRestart, strands in draw order. Strands
  // with fewer than two points are left out.
  std::vector<std::uint32_t> strip_indices;
  // For the first k strands in draw order: index_prefix[k] indices, segment_prefix[k] segments.
  std::vector<std::uint32_t> index_prefix, segment_prefix;

  // How many of the drawn strands `fraction` covers (at least one when any exist).
  std::size_t strands_for(float fraction) const;
  std::uint32_t index_count_for(float fraction) const {
    return index_prefix[strands_for(fraction)];
  }
  std::uint32_t segment_count_for(float fraction) const {
    return segment_prefix[strands_for(fraction)];
  }
};

// The strands with at least two points, in the fixed pseudo-random draw order that level of detail
// takes prefixes of (`seed` picks the permutation). Every strand style uses this order, so a given
// fraction shows the same strands in each style.
std::vector<std::uint32_t> strand_draw_order(const StrandSetData& strands,
                                             std::uint64_t seed = 0x5eed);

// Builds the drawing data. `default_color` is used where the set has no colours. `draw_order_seed`
// fixes the strand permutation so level of detail picks the same strands every time.
StrandGeometry build_strand_geometry(const StrandSetData& strands, const float default_color[3],
                                     std::uint64_t draw_order_seed = 0x5eed);

}  // namespace ss
