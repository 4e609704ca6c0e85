#pragma once
// Arc-length resampling of strands.
#include "core/scene/strand_set.hpp"

#include <cstdint>

namespace ss {

// Resamples every strand to `points` points spaced uniformly in arc length along its polyline
// (linear interpolation between input vertices). The first and last points are copied exactly.
// Colours and thickness, when present, are interpolated the same way; root normals are kept.
// Strands with fewer than two points or zero total length are dropped, since they carry no
// direction. Metres in, metres out.
// Throws std::invalid_argument when points < 2 or `strands` fails StrandSetData::validate()
// (including non-finite positions).
StrandSetData resample_strands(const StrandSetData& strands, std::uint32_t points);

}  // namespace ss
