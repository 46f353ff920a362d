#include "skinning/huge_pages.h"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <map>
#include <mutex>
#include <unordered_map>

#if defined(__linux__)
#include <malloc.h>
#include <sys/mman.h>
#endif

namespace skinning {

void adviseHugePages(void* data, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (!data || bytes < kHugePageMinimum) return;
  constexpr std::uintptr_t huge = std::uintptr_t{2} << 20;
  const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(data) + huge - 1) & ~(huge - 1);
  const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(data) + bytes) & ~(huge - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

void* adviseMalloc(std::size_t bytes) {
  void* p = std::malloc(bytes);
  adviseHugePages(p, bytes);
  return p;
}

void* adviseCalloc(std::size_t count, std::size_t size) {
  // Fresh large blocks come zeroed from mmap, untouched: the advice still applies.
  void* p = std::calloc(count, size);
  if (p && size && count <= SIZE_MAX / size) adviseHugePages(p, count * size);
  return p;
}

namespace {

#if defined(__linux__) && defined(MADV_HUGEPAGE)
constexpr std::size_t kHugePage = std::size_t{2} << 20;

// The blocks hugePageMalloc mapped itself: start -> mapped length (whole huge
// pages) and the bytes asked for.
struct Mapping {
  std::size_t length, bytes;
};
std::mutex& mappingsMutex() {
  static std::mutex mutex;
  return mutex;
}
std::unordered_map<void*, Mapping>& mappings() {
  static std::unordered_map<void*, Mapping> all;
  return all;
}

// Freed mappings kept for the next block of the same length (up to
// kSpareLimit bytes in all): their pages are already faulted in, as glibc keeps
// freed heap memory for reuse. Guarded by mappingsMutex().
constexpr std::size_t kSpareLimit = std::size_t{64} << 20;
std::multimap<std::size_t, void*>& spares() {
  static std::multimap<std::size_t, void*> all;
  return all;
}
std::size_t spareBytes = 0;

bool ownMapping(std::size_t bytes) { return bytes >= kHugePageAlignedFrom && bytes < kHugePageMinimum; }

// bytes rounded up to whole huge pages, at a huge-page boundary: a spare
// mapping of that length (`fresh` false: its contents are old), or a new one
// (the slop of the over-sized mapping given back), with the advice.
void* mapHugePages(std::size_t bytes, bool& fresh) {
  const std::size_t length = (bytes + kHugePage - 1) & ~(kHugePage - 1);
  {
    std::lock_guard<std::mutex> lock(mappingsMutex());
    const auto [first, last] = spares().equal_range(length);
    if (first != last) {
      const auto spare = std::prev(last);  // the last one freed: its pages are the likeliest in cache
      void* p = spare->second;
      try {
        mappings()[p] = {length, bytes};
      } catch (...) {
        return nullptr;
      }
      spares().erase(spare);
      spareBytes -= length;
      fresh = false;
      return p;
    }
  }
  fresh = true;
  void* base = mmap(nullptr, length + kHugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (base == MAP_FAILED) return nullptr;
  const std::uintptr_t start = reinterpret_cast<std::uintptr_t>(base);
  const std::uintptr_t aligned = (start + kHugePage - 1) & ~(kHugePage - 1);
  if (aligned > start) munmap(base, aligned - start);
  const std::size_t tail = start + length + kHugePage - (aligned + length);
  if (tail > 0) munmap(reinterpret_cast<void*>(aligned + length), tail);
  void* p = reinterpret_cast<void*>(aligned);
  madvise(p, length, MADV_HUGEPAGE);
  try {
    std::lock_guard<std::mutex> lock(mappingsMutex());
    mappings()[p] = {length, bytes};
  } catch (...) {
    munmap(p, length);
    return nullptr;
  }
  return p;
}

// The mapping of p (and forgets it when `release`), or nothing.
bool findMapping(void* p, Mapping& found, bool release) {
  std::lock_guard<std::mutex> lock(mappingsMutex());
  const auto it = mappings().find(p);
  if (it == mappings().end()) return false;
  found = it->second;
  if (release) mappings().erase(it);
  return true;
}
#endif

}  // namespace

void* hugePageMalloc(std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  bool fresh = true;
  if (ownMapping(bytes)) return mapHugePages(bytes, fresh);
#endif
  return adviseMalloc(bytes);
}

void* hugePageCalloc(std::size_t count, std::size_t size) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (size && count <= SIZE_MAX / size && ownMapping(count * size)) {
    bool fresh = true;
    void* p = mapHugePages(count * size, fresh);
    if (p && !fresh) std::memset(p, 0, count * size);  // fresh anonymous pages read as zero already
    return p;
  }
#endif
  return adviseCalloc(count, size);
}

void* hugePageRealloc(void* p, std::size_t bytes) {
  if (!p) return hugePageMalloc(bytes);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  Mapping mapping{};
  const bool mine = findMapping(p, mapping, false);
  if (!mine && !ownMapping(bytes)) return std::realloc(p, bytes);
  if (mine && ownMapping(bytes) && bytes <= mapping.length) {
    std::lock_guard<std::mutex> lock(mappingsMutex());
    mappings()[p].bytes = bytes;
    return p;
  }
  void* q = hugePageMalloc(bytes);
  if (!q) return nullptr;
  std::memcpy(q, p, std::min(bytes, mine ? mapping.bytes : malloc_usable_size(p)));
  hugePageFree(p);
  return q;
#else
  return std::realloc(p, bytes);
#endif
}

void hugePageFree(void* p) {
  if (!p) return;
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  Mapping mapping{};
  if (findMapping(p, mapping, true)) {
    {
      std::lock_guard<std::mutex> lock(mappingsMutex());
      if (spareBytes + mapping.length <= kSpareLimit) {
        try {
          spares().emplace(mapping.length, p);
          spareBytes += mapping.length;
          return;
        } catch (...) {  // no room to remember it: give it back
        }
      }
    }
    munmap(p, mapping.length);
    return;
  }
#endif
  std::free(p);
}

std::size_t hugePageBytesMapped() {
  std::size_t bytes = 0;
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  std::lock_guard<std::mutex> lock(mappingsMutex());
  for (const auto& [start, mapping] : mappings()) bytes += mapping.length;
#endif
  return bytes;
}

}  // namespace skinning
