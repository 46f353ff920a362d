#pragma once
// Checks of a glTF file's bytes before tinygltf parses them. tinygltf recurses
// once per JSON nesting level (a legal file nested 30,000 levels deep overflows
// the stack), replaces out-of-range integers with defaults or wraps them
// (byteOffset -12 becomes 0, an index of 2^32 + 3 becomes 3), accepts any
// required extension and version, and reads whatever a URI names (a FIFO blocks
// forever). Here, before it sees anything:
//   - the file is a regular file of at most 4 GiB; a GLB's header and chunk
//     lengths agree with its size;
//   - JSON nests at most kMaxJsonDepth levels (counted outside strings);
//   - asset.version and asset.minVersion are 2.x (1.x gets the conversion hint);
//   - extensionsRequired names only extensions that change no geometry
//     (materials, textures, lights), others are refused by name;
//   - buffer and image URIs are relative paths or data: URIs (an absolute
//     path is refused with the reason: it would not travel with the file);
//   - every index and byte offset, length, count and stride of the glTF schema
//     (outside "extras" and "extensions") is a whole number from 0 to 2^31 - 1
//     (byte offsets and lengths: to 2^53), named by its JSON path when it is not.
#include <filesystem>
#include <string>
#include <vector>

#include <tiny_gltf.h>

namespace skinning::plugins::gltf {

constexpr int kMaxJsonDepth = 1000;

struct CheckedFile {
  std::vector<unsigned char> bytes;  // the whole file
  bool binary = false;               // GLB (starts with "glTF")
};

// Reads and checks `file` as above; throws FileError(file, 0, problem).
CheckedFile preflight(const std::filesystem::path& file);

// File callbacks for tinygltf that read only regular files (a folder or FIFO
// named by a buffer or image URI is an error naming it) of at most 4 GiB.
tinygltf::FsCallbacks regularFileCallbacks();

}  // namespace skinning::plugins::gltf
