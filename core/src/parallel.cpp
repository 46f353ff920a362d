#include "skinning/parallel.h"

#include <algorithm>
#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include "skinning/error.h"

namespace skinning {
namespace {

std::mutex controlMutex;
std::unique_ptr<tbb::global_control> control;  // set by setThreadCount(n > 0)
std::atomic<int> requested{0};

}  // namespace

int hardwareThreads() { return std::max(1u, std::thread::hardware_concurrency()); }

void setThreadCount(int n) {
  if (n < 0) throw Error("threads: must be >= 0 (0: one per hardware thread), got " + std::to_string(n));
  std::lock_guard<std::mutex> lock(controlMutex);
  control.reset();
  requested = n;
  if (n > 0) control = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, n);
}

int threadCount() {
  const int n = requested.load();
  return n > 0 ? n : hardwareThreads();
}

std::int64_t chunkCount(std::int64_t n, std::int64_t grain) {
  if (n <= 0) return 0;
  if (grain < 1) throw Error("parallel loop: grain must be >= 1");
  return (n + grain - 1) / grain;
}

void parallelChunks(std::int64_t n, std::int64_t grain,
                    const std::function<void(std::int64_t, std::int64_t, std::int64_t)>& body) {
  const std::int64_t chunks = chunkCount(n, grain);
  if (chunks == 0) return;
  if (chunks == 1 || requested.load() == 1 || tbb::this_task_arena::max_concurrency() == 1) {
    for (std::int64_t c = 0; c < chunks; ++c) body(c, c * grain, std::min(n, (c + 1) * grain));
    return;
  }
  // One task per chunk (simple_partitioner with grain 1 over the chunk indices):
  // the cuts are fixed, only their assignment to threads varies.
  tbb::parallel_for(
      tbb::blocked_range<std::int64_t>(0, chunks, 1),
      [&](const tbb::blocked_range<std::int64_t>& r) {
        for (std::int64_t c = r.begin(); c < r.end(); ++c) body(c, c * grain, std::min(n, (c + 1) * grain));
      },
      tbb::simple_partitioner());
}

void parallelFor(std::int64_t n, std::int64_t grain, const std::function<void(std::int64_t, std::int64_t)>& body) {
  parallelChunks(n, grain, [&](std::int64_t, std::int64_t b, std::int64_t e) { body(b, e); });
}

void withThreadLimit(int threads, const std::function<void()>& body) {
  if (threads <= 0) {
    body();
    return;
  }
  tbb::task_arena arena(threads);
  arena.execute(body);
}

}  // namespace skinning
