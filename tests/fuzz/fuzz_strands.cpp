// The strand readers as `convert`, `metrics` and File > Import reach them: read_strands with the
// units and up axis guessed, for the format given by SS_FUZZ_EXT (hair, data, bin, ply, obj).
#include "core/io/strand_file.hpp"
#include "tests/fuzz/fuzz_input.hpp"

namespace {
const std::string kName = std::string("input.") + SS_FUZZ_STRING(SS_FUZZ_EXT);
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = ss::fuzz::write_input(kName, {data, size});
  ss::fuzz::expect_clean([&] {
    std::string note;
    const ss::StrandSetData strands = ss::read_strands(path, {}, &note);
    ss::fuzz::check_line(note, "the import note");
    if (const std::string problem = strands.validate(); !problem.empty())
      ss::fuzz::fail("read_strands returned strands that fail validate(): " + problem);
  });
  return 0;
}
