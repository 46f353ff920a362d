#pragma once
// Fast text output shared by core's writers (OBJ, DMAT); private to core.
// Numbers are formatted with std::to_chars (shortest text that reads back to
// the same double; no locale, no iostream per value), in parallel chunks that
// are written in order, so a file is the same for any thread count.
#include <algorithm>
#include <charconv>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "skinning/parallel.h"

namespace skinning::io::detail {

inline void appendNumber(std::string& text, double x) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, x);
  text.append(buffer, result.ptr);
}

inline void appendNumber(std::string& text, long long x) {
  char buffer[24];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, x);
  text.append(buffer, result.ptr);
}

// Writes format(text, i) for i in [0, count) to out, in order. format appends
// one item's text (e.g. an OBJ statement with its line break).
template <class Format>
void writeItems(std::ostream& out, std::int64_t count, const Format& format) {
  constexpr std::int64_t kChunk = 1 << 15;
  constexpr std::int64_t kInFlight = 64;  // chunks formatted before they are written
  const std::int64_t chunks = chunkCount(count, kChunk);
  for (std::int64_t c0 = 0; c0 < chunks; c0 += kInFlight) {
    const std::int64_t c1 = std::min(chunks, c0 + kInFlight);
    std::vector<std::string> text(static_cast<std::size_t>(c1 - c0));
    parallelFor(c1 - c0, 1, [&](std::int64_t b, std::int64_t e) {
      for (std::int64_t c = b; c < e; ++c) {
        std::string& t = text[static_cast<std::size_t>(c)];
        const std::int64_t first = (c0 + c) * kChunk, last = std::min(count, first + kChunk);
        t.reserve(static_cast<std::size_t>(last - first) * 64);
        for (std::int64_t i = first; i < last; ++i) format(t, i);
      }
    });
    for (const std::string& t : text) out.write(t.data(), static_cast<std::streamsize>(t.size()));
  }
}

}  // namespace skinning::io::detail
