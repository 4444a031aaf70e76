// The deterministic generators of the constructed scenes, which the suite's domains
// (suite/domains.h) use as well: a scene and a domain are the same on every machine. Here,
// below the suite, because the suite's files run the scenes and not the other way round.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace sc::domains {

// The linear congruential generator of the suite's constructed scenes (Numerical Recipes'
// constants): deterministic, so a scene is the same on every machine.
struct Lcg {
  uint32_t s;
  uint32_t next() { return s = s * 1664525u + 1013904223u; }
  float unit() { return float(next() >> 8) * 0x1p-24f; }  // [0, 1), exactly representable
  float in(float lo, float hi) { return lo + (hi - lo) * unit(); }
};

// n points of the unit sphere on a Fibonacci spiral (evenly spread, no pole clustering).
inline std::vector<glm::dvec3> fibonacci_sphere(int n) {
  std::vector<glm::dvec3> v;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n, r = std::sqrt(1.0 - z * z), phi = golden * i;
    v.push_back({r * std::cos(phi), r * std::sin(phi), z});
  }
  return v;
}

}  // namespace sc::domains
