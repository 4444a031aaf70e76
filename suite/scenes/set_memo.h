// Allowed sets of a scene, kept for the life of the process and found by everything they are
// computed from.
//
// A scene's sets are a function of its inputs alone: the shadow map's texels, the uniform
// block, the receiver plane, the device's sub-texel bits. They never depend on the GPU's
// values. `shaderconf mutate` runs the same scenes once for every mutant of common/shadow.glsl,
// all in one worker process, and the reference (49 taps of box lookups a pixel for PCSS, four
// cascades of it for the blend) was most of the campaign's time (issue 30: "the observers'
// work is shared"). A plain `run` computes each scene once, as before.
//
// The key is every byte the sets are computed from, compared whole, never a hash of them: a
// collision would hand one scene another's sets, a pass the GPU did not earn. Bytes that differ
// where the values do not (padding, -0 against 0) only miss the memo and compute the sets again.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstring>
#include <exception>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "harness/core/parallel.h"

#include "reference/texture/sampling.h"

namespace sc::scene {

class SetKey {
 public:
  explicit SetKey(const char* what) : bytes_(what) { bytes_.push_back('\0'); }
  template <class T>
  SetKey& add(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>, "a key part is its bytes");
    append(&value, sizeof value);
    return *this;
  }
  SetKey& add(const ref::Texture2DArray& t) {
    add(t.width).add(t.height).add(t.layers).add(t.border);
    append(t.texels.data(), t.texels.size() * sizeof(float));
    return *this;
  }
  const std::string& bytes() const { return bytes_; }

 private:
  void append(const void* p, size_t n) { bytes_.append(static_cast<const char*>(p), n); }
  std::string bytes_;
};

// The sets of `key`, computed by `compute` the first time and kept. Thread-safe: a caller
// that finds them being computed (by a run's work ahead, harness/run/suite_runner.h) waits for them rather than
// computing them twice. A compute that throws keeps nothing, and whoever waited for it
// computes them itself (and meets the same error, on its own thread, under its own limit).
template <class T>
std::shared_ptr<const std::vector<T>> memo_sets(const SetKey& key, const std::function<std::vector<T>()>& compute) {
  using Sets = std::shared_ptr<const std::vector<T>>;
  static std::mutex m;
  static std::map<std::string, std::shared_future<Sets>> kept;
  std::promise<Sets> promise;
  std::shared_future<Sets> found;
  {
    const std::lock_guard<std::mutex> lock(m);
    if (const auto it = kept.find(key.bytes()); it != kept.end()) found = it->second;
    else kept.emplace(key.bytes(), promise.get_future().share());
  }
  if (found.valid()) {
    try {
      return found.get();
    } catch (...) {
      return std::make_shared<const std::vector<T>>(compute());
    }
  }
  try {
    Sets sets = std::make_shared<const std::vector<T>>(compute());
    promise.set_value(sets);
    return sets;
  } catch (...) {
    promise.set_exception(std::current_exception());
    const std::lock_guard<std::mutex> lock(m);
    kept.erase(key.bytes());
    throw;
  }
}

// set(i) for every i in [0, n) on every core (judge_threads()), handed out `block` indices at
// a time to whichever thread is free. A scene's sets cost very unequally (a PCSS pixel whose
// taps all lie in one texel region settles at once, one beside an edge searches every
// footprint), and parallel_parts' fixed halves of a scene leave a core idle while the other
// finishes the costlier half. Sound for sets: set(i) depends on i alone and is written to its
// own element, so the order and the thread that computes it change nothing.
template <class T, class Set>
std::vector<T> sets_on_every_core(size_t n, size_t block, const Set& set) {
  block = std::max<size_t>(block, 1);
  std::vector<T> out(n);
  std::atomic<size_t> next{0};
  const auto work = [&] {
    for (size_t a; (a = next.fetch_add(block, std::memory_order_relaxed)) < n;)
      for (size_t i = a, b = std::min(n, a + block); i < b; ++i) out[i] = set(i);
  };
  const size_t blocks = (n + block - 1) / block;
  const unsigned helpers = blocks > 1 ? unsigned(std::min<size_t>(judge_threads(), blocks)) - 1 : 0;
  std::vector<std::thread> pool;
  std::vector<std::exception_ptr> errors(helpers + 1);
  for (unsigned t = 0; t < helpers; ++t)
    pool.emplace_back([&, t] {
      try {
        work();
      } catch (...) {
        errors[t + 1] = std::current_exception();
        next.store(n);  // the others stop at their next block
      }
    });
  try {
    work();
  } catch (...) {
    errors[0] = std::current_exception();
    next.store(n);
  }
  for (auto& th : pool) th.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  return out;
}

}  // namespace sc::scene
