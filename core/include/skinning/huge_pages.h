#pragma once
// Large buffers that are filled right after they are allocated (weights,
// right-hand sides, parsed meshes, factors): on Linux, ask the kernel to back
// them with transparent huge pages (2 MiB), which Debian enables on request
// ("madvise" mode). The first touch of fresh memory costs one page fault per
// page; with 4 KiB pages that dominates the million-vertex binds, on virtual
// machines most of all (this one: 0.25 GB/s first touch with 4 KiB pages,
// 8 GB/s with huge pages; docs/performance.md). Elsewhere, or for buffers under
// kHugePageMinimum bytes, nothing happens.
#include <cstddef>

#include <Eigen/Core>

namespace skinning {

constexpr std::size_t kHugePageMinimum = std::size_t{8} << 20;
// hugePageMalloc gives blocks from this size up to kHugePageMinimum whole,
// aligned huge pages of their own.
constexpr std::size_t kHugePageAlignedFrom = std::size_t{512} << 10;

// Advises the whole 2 MiB pages inside [data, data + bytes). Never fails (the
// advice is only a hint).
void adviseHugePages(void* data, std::size_t bytes);

// M.resize(rows, cols), then the advice for its storage: for a matrix about to
// be written everywhere (its values are unspecified until then).
template <class Dense>
void resizeLarge(Dense& M, Eigen::Index rows, Eigen::Index cols) {
  M.resize(rows, cols);
  adviseHugePages(M.data(), static_cast<std::size_t>(M.size()) * sizeof(typename Dense::Scalar));
}

// v.reserve(n), then the advice for its storage: for a vector about to be
// filled (resize or push_back after; its elements are then written first).
template <class Vector>
void reserveLarge(Vector& v, std::size_t n) {
  v.reserve(n);
  adviseHugePages(v.data(), v.capacity() * sizeof(typename Vector::value_type));
}

// malloc and calloc that advise huge pages for large blocks: for libraries that
// take allocator hooks (CHOLMOD's SuiteSparse_config). Free with std::free.
void* adviseMalloc(std::size_t bytes);
void* adviseCalloc(std::size_t count, std::size_t size);

// An allocator family for CHOLMOD's hooks (its factor's columns and work
// arrays): blocks of kHugePageAlignedFrom to kHugePageMinimum bytes get whole
// huge pages mapped for them alone (mmap, so glibc's own thresholds do not
// matter), which fault in at one 2 MiB page each instead of hundreds of 4 KiB
// ones; freed, up to 64 MiB of them are kept for the next block of the same size
// (faulted in already, as glibc keeps freed heap memory), the rest go back to
// the kernel. Other blocks are adviseMalloc's.
// Use the four together: hugePageFree and hugePageRealloc accept only what
// these (or malloc) returned. Thread-safe.
void* hugePageMalloc(std::size_t bytes);
void* hugePageCalloc(std::size_t count, std::size_t size);
void* hugePageRealloc(void* p, std::size_t bytes);
void hugePageFree(void* p);
// Bytes mapped by hugePageMalloc and not yet freed (whole huge pages; the kept
// spares not included), which glibc's statistics (mallinfo2) do not see.
std::size_t hugePageBytesMapped();

}  // namespace skinning
