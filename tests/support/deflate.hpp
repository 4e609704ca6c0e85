#pragma once
// Raw DEFLATE (no zlib header), as ZIP entries store it; tests build archives with it.
#include <cstdint>
#include <vector>

namespace ss::test {

// Compresses `in` with zlib at the default level; throws std::runtime_error if zlib fails.
std::vector<std::uint8_t> deflate_raw(const std::vector<std::uint8_t>& in);

}  // namespace ss::test
