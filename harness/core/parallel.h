// Work split over the machine's cores: the judges run on the CPU while the device is idle, so
// one thread would leave the other cores unused (2 on the CI machine).
#pragma once

#include <algorithm>
#include <cstddef>
#include <exception>
#include <functional>
#include <thread>
#include <vector>

namespace sc {

inline unsigned judge_threads() {
  static const unsigned threads = std::max(1u, std::min(8u, std::thread::hardware_concurrency()));
  return threads;
}

// Runs body(part, begin, end) over [0, n) in contiguous ranges, one per thread (judge_threads(),
// fewer where a range would hold less than `min_per_part`), and returns once all are done.
// Parts are numbered in order, so a caller that keeps one result per part and merges them in
// part order gets a result independent of the thread count. An exception escaping a
// std::thread ends the process: each part keeps its own, and the first is rethrown here, on
// the caller's thread, after every thread is joined.
inline void parallel_parts(size_t n, size_t min_per_part,
                           const std::function<void(unsigned part, size_t begin, size_t end)>& body) {
  const size_t most = std::max<size_t>(1, n / std::max<size_t>(1, min_per_part));
  const unsigned parts = unsigned(std::min<size_t>(judge_threads(), most));
  if (parts <= 1) {
    body(0, 0, n);
    return;
  }
  std::vector<std::thread> pool;
  std::vector<std::exception_ptr> errors(parts);
  const size_t per = (n + parts - 1) / parts;
  const auto part = [&](unsigned t, size_t a, size_t b) {
    try {
      body(t, a, b);
    } catch (...) {
      errors[t] = std::current_exception();
    }
  };
  // Part 0 runs on the calling thread, which would otherwise only wait: one thread fewer to
  // start per call (a run starts one per judged chunk and per set-up).
  for (unsigned t = 1; t < parts; ++t) {
    const size_t a = t * per, b = std::min(n, a + per);
    if (a >= b) break;
    pool.emplace_back(part, t, a, b);
  }
  part(0, 0, std::min(n, per));
  for (auto& th : pool) th.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace sc
