#pragma once
// Transparent-huge-page advice for large fresh buffers.
#include <cstddef>

namespace ss {

// First touches of fresh memory fault in one 4 KiB page at a time, and under virtualisation a
// fault costs about 10 us: for buffers of tens of megabytes that outweighs the work done on them.
// Advises the kernel to back the 2 MiB-aligned interior of [data, data + bytes) with huge pages.
// Only advice: a no-op where the platform has no such hint or the buffer is too small.
void advise_huge_pages(const void* data, std::size_t bytes);

}  // namespace ss
