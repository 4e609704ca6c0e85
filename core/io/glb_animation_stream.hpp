#pragma once
// A baked animation streamed into one GLB, frame by frame, laid out as write_gltf lays out a
// BakedAnimation: the scene's exported nodes at rest, the rigid ones under an animated "Head
// motion" node (rotation and translation keyed per frame, LINEAR), and the strand frames as a
// flipbook of LINES nodes sharing one index buffer (and one colour buffer), each switched on for
// its frame by STEP scale keys.
//
// Only one frame is in memory at a time. GLB puts the JSON chunk before the BIN chunk, and the
// JSON needs what only the frames tell (POSITION min and max, the head's first pose), so the file
// starts with a JSON chunk reserved at its largest possible size (space padding, which GLB
// allows); the frames stream into the BIN chunk, and finish() writes the final JSON into the
// reserved room. Everything is known in advance except those numbers, so the file size is known
// when the writer opens: a sequence beyond GLB's 4 GiB (32-bit lengths) is refused at once.
#include "core/io/animation_file.hpp"

#include <cstdint>
#include <filesystem>
#include <memory>

namespace ss {

// GLB's largest file: the header's length is 32 bits.
inline constexpr std::uint64_t kGlbMaxBytes = 0xffffffffull;

// Bytes of a streamed GLB: the 12-byte header, the JSON chunk (8 + `json_bytes`, a multiple of 4)
// and the BIN chunk (8 + the static data rounded up to 4, then per frame the points as three
// floats, a quaternion and a translation).
std::uint64_t glb_animation_bytes(std::uint64_t json_bytes, std::uint64_t static_bytes,
                                  std::uint64_t frames, std::uint64_t points);

// The GLB writer for open_animation_file. Throws FileError naming `path` when the sequence would
// exceed kGlbMaxBytes (with the size; .usda or a folder of frame files hold it), when there is
// nothing to animate or the destination cannot be written; std::invalid_argument for a layout
// without frames, strand segments or a positive frame rate. The file appears at `path` only in
// finish(); until then it is a temporary in the same folder, removed if the writer is destroyed
// first.
std::unique_ptr<AnimationFileWriter> open_glb_animation(const std::filesystem::path& path,
                                                        const Scene& scene,
                                                        const SceneExportOptions& options,
                                                        const AnimationFileLayout& layout);

}  // namespace ss
