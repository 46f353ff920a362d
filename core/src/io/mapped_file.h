#pragma once
// A whole file as bytes, private to core's readers (TextReader, the DMAT
// reader): a regular file is memory-mapped (no copy, no zero-fill: the pages
// are read in as they are used), anything else (a pipe, /dev/stdin) is read
// into memory, at most kSpecialFileLimit bytes (/dev/zero is refused, not read
// until memory runs out), and a FIFO without a writer reads as empty instead of
// blocking.
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

namespace skinning::io::detail {

constexpr std::size_t kSpecialFileLimit = std::size_t(256) << 20;

struct FileBytes {
  std::shared_ptr<const void> owner;  // the mapping or the string; bytes are valid while it lives
  std::string_view bytes;
};

// Throws FileError(name, 0, ...) when `path` is a directory, cannot be opened,
// mapped or read. populate: read every page in at once (one pass in the kernel;
// best for data used whole, such as a binary matrix; without it, pages come in
// as the parse touches them, which parallel parsers do in parallel).
FileBytes readFileBytes(const std::filesystem::path& path, const std::string& name, bool populate = false);

}  // namespace skinning::io::detail
