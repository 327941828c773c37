// Work over [0, n) in blocks on a few threads: the extraction's per-face, per-edge and per-point passes.
// Supports: any n (0 included), any thread count (0: one per hardware thread). Does not support: work that
// throws, or results that depend on which worker did a block.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace tapeline::geometry::detail {

// Work over [0, n) in blocks of `block` items on up to `threads` threads (0: the hardware's), the caller's
// included: f(worker, begin, end), worker < worker_count(...), so that callers can keep per-worker
// storage. Which worker does a block is unspecified; results must not depend on it. f must not throw.
inline std::size_t worker_count(std::size_t n, int threads, std::size_t block) {
  const std::size_t want = threads > 0 ? std::size_t(threads) : std::max(1u, std::thread::hardware_concurrency());
  return std::max<std::size_t>(1, std::min(want, (n + block - 1) / block));
}
template <typename F>
void parallel_blocks(std::size_t n, int threads, std::size_t block, F&& f) {
  const std::size_t workers = worker_count(n, threads, block);
  std::atomic<std::size_t> next{0};
  auto work = [&](std::size_t worker) {
    for (;;) {
      const std::size_t b = next.fetch_add(block);
      if (b >= n) return;
      f(worker, b, std::min(n, b + block));
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t w = 1; w < workers; ++w) pool.emplace_back(work, w);
  work(0);
  for (auto& t : pool) t.join();
}

}  // namespace tapeline::geometry::detail
