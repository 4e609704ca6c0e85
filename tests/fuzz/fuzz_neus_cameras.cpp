// cameras.npz of NeuS / IDR / Neural Haircut captures: the archive and array reader (read_npz)
// and the projection decomposition behind it (read_neus_cameras).
#include "core/io/neus_cameras.hpp"
#include "core/io/npz_archive.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = ss::fuzz::write_input("cameras.npz", {data, size});
  ss::fuzz::expect_clean([&] { (void)ss::read_npz(path); });
  ss::fuzz::expect_clean([&] { (void)ss::read_neus_cameras(path, 64, 48); });
  return 0;
}
