// glsl/common/depth.glsl under test.
//
// linearize_depth reads global.projection, so each camera is its own function under test: the
// kernel reads the GlobalUBO at set 0, binding 0 through bindings.glsl, filled from
// GlobalUniformData (reference/common/bindings.h) with a Reverse-Z projection built in float as a
// renderer builds it. The reference takes the uploaded floats P[3][2] and P[2][2] as exact.
//
// Domain: 2^20 Reverse-Z depths of (0, 1]: a geometric ramp towards 0 (the far distances,
// where Reverse-Z keeps its precision), a uniform grid, the floats just below 1 (the near
// plane) and the special values down to the smallest denormal.
//
// Allowed error (reference/numerics/interval.h): d + P[2][2] is one correctly rounded addition (either
// neighbour), then the 2.5-ulp division; outside the division rule's divisor range
// [2^-126, 2^126] nothing is promised (infinite far plane with d below 2^-126: n / denormal),
// and those values are unconstrained.
#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "harness/registry/declare.h"
#include "reference/common/depth.h"

namespace sc {
namespace {

// n distinct depths of (0, 1], sorted: the special values (smallest denormal, smallest
// normal, 2^-24, 0.5, 1 - 2^-24, 1), half the points on a geometric ramp from 2^-40 to 1 (the
// far distances: an infinite camera at near 0.1 reaches 1e11 there), half uniform, topped up
// with the consecutive floats below 1 (the near plane). Built directly: unit_axis's top-up
// loop costs seconds at 2^20 points. Each part is generated in order and the three merged in
// one pass, each value once (linear, where the two sorts of a million floats this replaced
// were ~60 ms of a run that includes a depth function); the top-up is merged into the tail
// it belongs to, not into a copy of the whole (each 4 MB written is ~1000 first-touch page
// faults on this machine, issue 17). The set and so the sorted vector are the same.
std::vector<float> reverse_z_depths(size_t n) {
  const size_t half = n / 2;
  // exp2(-40 i / (half - 1)) falls with i, i / half rises: each read in ascending order.
  std::vector<float> ramp(half), uniform(half);
  for (size_t i = 0; i < half; ++i) {
    ramp[half - 1 - i] = float(std::exp2(-40.0 * double(i) / double(half - 1)));
    uniform[i] = float(double(i + 1) / double(half));
  }
  const float special[] = {0x1p-149f, 0x1p-126f, 0x1p-24f, 0.5f, 0x1.fffffep-1f, 1.0f};
  const size_t ns = std::size(special);
  std::vector<float> v;
  v.reserve(n + ns);
  constexpr float kPast = std::numeric_limits<float>::infinity();  // above every depth
  for (size_t a = 0, b = 0, c = 0; a < half || b < half || c < ns;) {
    const float x = std::min({a < half ? ramp[a] : kPast, b < half ? uniform[b] : kPast, c < ns ? special[c] : kPast});
    if (a < half && ramp[a] == x) ++a;
    if (b < half && uniform[b] == x) ++b;
    if (c < ns && special[c] == x) ++c;
    if (v.empty() || v.back() != x) v.push_back(x);
  }
  // The floats just below 1 not in the set yet, descending; merged into the tail of the set
  // at or above the lowest of them, the only part they interleave with.
  std::vector<float> near;
  const size_t have = v.size();
  for (float x = 1.0f; have + near.size() < n;) {
    x = std::nextafter(x, 0.0f);
    if (!std::binary_search(v.begin(), v.end(), x)) near.push_back(x);
  }
  if (!near.empty()) {
    const auto from = std::lower_bound(v.begin(), v.end(), near.back());
    const std::vector<float> tail(from, v.end());
    v.erase(from, v.end());
    std::merge(tail.begin(), tail.end(), near.rbegin(), near.rend(), std::back_inserter(v));
  }
  v.resize(n);
  return v;
}

// The 2^20 depths of every linearize_depth camera, built once: its two sorts of a million
// floats were 5 % of the CPU time of a whole `shaderconf run`, rebuilt for each camera.
const std::vector<float>& domain_depths() {
  static const std::vector<float> depths = reverse_z_depths(size_t(1) << 20);
  return depths;
}


constexpr float kFovY = 1.0471975512f;  // 60 degrees
constexpr float kAspect = 16.0f / 9.0f;

FunctionUnderTest linearize_depth_for(const std::string& id, const std::string& camera, const glm::mat4& P) {
  const GlobalUniformData g = ref::global_with_projection(P);
  std::vector<std::byte> bytes(sizeof g);
  std::memcpy(bytes.data(), &g, sizeof g);
  const float P32 = P[3][2], P22 = P[2][2];
  auto f = [P32, P22](auto d) {
    using T = decltype(d);
    return ref::linearize_depth(d, T(P32), T(P22));
  };
  return declare<float(float), by_intervals | with_strict>({"d"}, f, {
      .function = "linearize_depth",
      .includes = {"common/bindings.glsl"},
      .domain_note = "d: 2^20 Reverse-Z depths of (0, 1]; " + camera,
      .domain = [] { return Domain({scalar_factor(domain_depths())}); },
      .bound = [bytes] { return std::vector<BoundData>{{0, 0, true, bytes}}; },
      .id = id,
  });
}

struct Camera {
  const char* id;
  float n, f;  // f = 0: infinite far plane
};
// Typical game cameras, a short and a very deep frustum, and two infinite ones.
constexpr Camera kCameras[] = {
    {"linearize_depth_near_0_1_far_1000", 0.1f, 1000.0f},
    {"linearize_depth_near_0_01_far_100", 0.01f, 100.0f},
    {"linearize_depth_near_1_far_10", 1.0f, 10.0f},
    {"linearize_depth_near_0_5_far_100000", 0.5f, 100000.0f},
    {"linearize_depth_near_0_1_infinite", 0.1f, 0.0f},
    {"linearize_depth_near_0_01_infinite", 0.01f, 0.0f},
};

std::vector<FunctionUnderTest> linearize_depth_cameras() {
  std::vector<FunctionUnderTest> out;
  for (const Camera& c : kCameras) {
    const std::string camera = "near " + std::to_string(c.n) +
                               (c.f > 0 ? ", far " + std::to_string(c.f) : std::string(", infinite far plane"));
    const glm::mat4 P = c.f > 0 ? ref::reverse_z_perspective(kFovY, kAspect, c.n, c.f)
                                : ref::reverse_z_infinite_perspective(kFovY, kAspect, c.n);
    out.push_back(linearize_depth_for(c.id, camera, P));
  }
  return out;
}
SC_REGISTER_FUNCTIONS(linearize_depth_cameras());

}  // namespace
}  // namespace sc
