// Domain factors shared by the suite files of normal, transform, noise and the path-tracing
// sampling: directions, signed axes, shuffled rows. Deterministic, so a failing input is the
// same on every run.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "harness/judge/domain.h"
#include "suite/scenes/generators.h"

namespace sc::domains {

// [-1, 1]: unit_axis(n / 2) and its negation (edges, ramps towards 0 and 1, special values).
inline Factor signed_axis(size_t n) {
  Factor f{1, {}};
  for (float x : unit_axis(n / 2)) {
    f.values.push_back(x);
    f.values.push_back(-x);
  }
  return f;
}

// Rows of `width` components, each component an independent fixed shuffle of `axis` (the
// first stays in order), so that every component meets every value in different company.
inline Factor rows_of(const Factor& axis, int width, uint32_t seed) {
  const size_t n = axis.values.size();
  Factor f{width, std::vector<float>(n * size_t(width))};
  for (int c = 0; c < width; ++c) {
    std::vector<size_t> perm(n);
    for (size_t i = 0; i < n; ++i) perm[i] = i;
    uint64_t state = seed * 0x9E3779B97F4A7C15ull + uint64_t(c);
    if (c > 0)
      for (size_t i = n; i > 1; --i) {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        std::swap(perm[i - 1], perm[size_t((state >> 33) % i)]);
      }
    for (size_t i = 0; i < n; ++i) f.values[i * size_t(width) + size_t(c)] = axis.values[perm[i]];
  }
  return f;
}

}  // namespace sc::domains
