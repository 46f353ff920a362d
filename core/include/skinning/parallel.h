#pragma once
// Data-parallel loops for the per-frame kernels, the binds and the hosts, on
// oneTBB (docs/performance.md says why TBB and not OpenMP). TBB stays inside
// core's .cpp: plugins and hosts include only this header.
//
// Determinism: a loop is cut into chunks that depend on n and grain alone,
// never on the number of threads. A kernel that writes only the outputs of its
// own chunk, and combines per-chunk partial results in chunk order (as
// parallelSum does), therefore gives bit-identical results on 1 and N threads.
#include <cstdint>
#include <functional>
#include <vector>

namespace skinning {

// The number of threads the loops may use, process-wide: n >= 1, or 0 for one
// per hardware thread (the default). Throws Error for n < 0. Hosts expose it as
// `--threads N` (CLI, viewer) and skinning.set_threads(N) (Python).
void setThreadCount(int n);
// The limit in effect (>= 1): the last setThreadCount, or hardwareThreads().
int threadCount();
// Hardware threads of this machine (>= 1).
int hardwareThreads();

// Runs body(begin, end) on the chunks [c*grain, min((c+1)*grain, n)) of [0, n),
// on up to threadCount() threads (in the calling task arena). grain >= 1; n <= 0
// does nothing; one chunk runs on the calling thread. The first exception a
// chunk throws reaches the caller (the other chunks may or may not have run).
void parallelFor(std::int64_t n, std::int64_t grain, const std::function<void(std::int64_t, std::int64_t)>& body);

// Runs body(chunk, begin, end) like parallelFor and returns the number of chunks;
// for reductions: give each chunk its own slot, then combine the slots in order.
std::int64_t chunkCount(std::int64_t n, std::int64_t grain);
void parallelChunks(std::int64_t n, std::int64_t grain,
                    const std::function<void(std::int64_t chunk, std::int64_t begin, std::int64_t end)>& body);

// Sum over [0, n) of the partial sums body(begin, end) returns, added in chunk
// order: the same value for every thread count.
template <class T, class Body>
T parallelSum(std::int64_t n, std::int64_t grain, T zero, const Body& body) {
  std::vector<T> partial(static_cast<std::size_t>(chunkCount(n, grain)), zero);
  parallelChunks(n, grain, [&](std::int64_t c, std::int64_t b, std::int64_t e) {
    partial[static_cast<std::size_t>(c)] = body(b, e);
  });
  T sum = zero;
  for (const T& p : partial) sum += p;
  return sum;
}

// Runs `body` with at most `threads` threads for the loops inside it (0: no
// limit beyond threadCount()), e.g. the evaluation harness's workers.
void withThreadLimit(int threads, const std::function<void()>& body);

// Grain for per-vertex kernels: large enough that a chunk outweighs the
// scheduling (~1 us), small enough to balance two to dozens of cores.
constexpr std::int64_t kVertexGrain = 8192;

}  // namespace skinning
