// Projects (.ssproj) as File > Open and `--project` read them. Raw, the input is the file, and
// the checksums stop almost every mutation at the container. With SS_FUZZ_FIX_CHECKSUMS the input
// is the manifest and the data section separated by kPartMarker; the target lays out the
// container around them and writes every checksum and size the loader verifies (the blobs' CRCs
// where the manifest's offsets fall inside the data), so mutations reach the manifest and
// payload validation behind them.
#include "core/io/project_file.hpp"
#include "tests/fuzz/fuzz_input.hpp"

#include <nlohmann/json.hpp>

#ifdef SS_FUZZ_FIX_CHECKSUMS
namespace {

using ss::fuzz::Bytes;

void put_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void put_u64(std::vector<std::uint8_t>& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}

// The manifest with the crc32 of every blob that lies inside `data` (file offsets from 16).
std::string with_blob_checksums(Bytes manifest, Bytes data) {
  const std::string text(reinterpret_cast<const char*>(manifest.data()), manifest.size());
  nlohmann::json json = nlohmann::json::parse(text, nullptr, false);
  if (!json.is_object() || !json.contains("blobs") || !json["blobs"].is_array()) return text;
  for (nlohmann::json& blob : json["blobs"]) {
    if (!blob.is_object() || !blob.contains("offset") || !blob.contains("size")) continue;
    if (!blob["offset"].is_number_unsigned() || !blob["size"].is_number_unsigned()) continue;
    const auto offset = blob["offset"].get<std::uint64_t>();
    const auto bytes = blob["size"].get<std::uint64_t>();
    if (offset < 16 || offset - 16 > data.size() || bytes > data.size() - (offset - 16)) continue;
    blob["crc32"] = ss::crc32(data.subspan(offset - 16, bytes));
  }
  return json.dump();
}

std::vector<std::uint8_t> container(Bytes manifest_part, Bytes data) {
  const std::string manifest = with_blob_checksums(manifest_part, data);
  const auto* m = reinterpret_cast<const std::uint8_t*>(manifest.data());
  std::vector<std::uint8_t> out = {0x89, 'S', 'S', 'P', 'R', 'O', 'J', '\n'};
  put_u32(out, ss::kProjectFormatVersion);
  put_u32(out, 16);
  out.insert(out.end(), data.begin(), data.end());
  const std::uint64_t manifest_offset = out.size();
  out.insert(out.end(), m, m + manifest.size());
  put_u64(out, manifest_offset);
  put_u64(out, manifest.size());
  put_u64(out, out.size() + 40 - 16);  // the file size once the rest of the trailer is in
  put_u32(out, ss::crc32({m, manifest.size()}));
  put_u32(out, 0);
  const char end[] = "SSPREND\n";
  out.insert(out.end(), end, end + 8);
  return out;
}

}  // namespace
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
#ifdef SS_FUZZ_FIX_CHECKSUMS
  const auto parts = ss::fuzz::split_parts({data, size}, 2);
  const std::vector<std::uint8_t> file = container(parts[0], parts.size() > 1 ? parts[1] : Bytes{});
  const auto path = ss::fuzz::write_input("input.ssproj", file);
#else
  const auto path = ss::fuzz::write_input("input.ssproj", {data, size});
#endif
  ss::fuzz::expect_clean([&] {
    ss::Scene scene;
    (void)ss::load_project(path, scene);
  });
  return 0;
}
