// glsl/common/shadow.glsl under test: the two functions of it that need no shadow map,
// select_cascade and shadow_distance_fade (the texture and fragment-stage functions run on
// shadow maps as scene functions, suite/shadow_maps.cpp). The kernels define
// HIMALAYA_STAGE_FREE, which leaves out the fragment-only functions of the file, and read the
// GlobalUBO through bindings.glsl, filled from GlobalUniformData.
//
// select_cascade is registered once per cascade count (1 to 4), with the split distances of a
// practical split scheme (log/uniform blend, lambda ~0.75, near 0.1, shadows to 100 m) and a
// 10 % blend band; its kernel returns (cascade index, blend factor). shadow_distance_fade is
// registered with a 10 % fade band and with a hard cut (width 0).
//
// Domain: 2^20 view depths over [0, 1.25 x the maximum distance] uniformly, plus runs of
// consecutive floats on both sides of every split, every blend-band start and the maximum
// distance (the exact comparisons and the ends of the ramps).
//
// Allowed error: the cascade index comes from exact comparisons of the input with UBO floats,
// so its allowed set is the one value (reference/shadow.h, exact_less). The blend and fade
// factors are clamp((d - s (1 - w)) / (s w), 0, 1): three rounded + - * in the numerator
// (any order, gamma_3 times |d| + |s| (1 + |w|)), one product in the denominator, the
// 2.5-ulp division, the exact clamp. Near the start of a band the numerator cancels, and the
// allowed set is wide in ULP there (absolute error ~1e-7 relative to s).
#include <cstring>
#include <string>

#include "harness/registry.h"
#include "reference/shadow.h"

namespace sc {
namespace {

constexpr float kMaxDistance = 100.0f;

// Splits of a practical split scheme (Zhang et al. 2006, "Parallel-Split Shadow Maps"):
// lambda-weighted blend of logarithmic and uniform splits between near 0.1 and 100, in float.
glm::vec4 practical_splits(int count) {
  glm::vec4 s(0.0f);
  const double n = 0.1, f = kMaxDistance, lambda = 0.75;
  for (int i = 1; i <= count; ++i) {
    const double t = double(i) / count;
    s[i - 1] = float(lambda * n * std::pow(f / n, t) + (1 - lambda) * (n + (f - n) * t));
  }
  s[count - 1] = kMaxDistance;
  return s;
}

GlobalUniformData shadow_global(int count, float blend_width, float fade_width) {
  GlobalUniformData g;
  std::memset(static_cast<void*>(&g), 0, sizeof g);
  g.feature_flags = FEATURE_SHADOWS;
  g.shadow_cascade_count = uint32_t(count);
  g.cascade_splits = practical_splits(count);
  // The splits past the count are not the library's to read: they hold a depth beyond the
  // whole domain (1.25 x the maximum distance), so a loop that reads one more split
  // (`i <= count`) selects a cascade that does not exist and fails, where zeros there would
  // never be below a depth and hide it.
  for (int i = count; i < int(MAX_SHADOW_CASCADES); ++i) g.cascade_splits[i] = 1000 * kMaxDistance;
  g.shadow_blend_width = blend_width;
  g.shadow_max_distance = kMaxDistance;
  g.shadow_distance_fade_width = fade_width;
  g.shadow_texel_size = 1.0f / 2048.0f;
  return g;
}

std::vector<float> depth_sweep(const GlobalUniformData& g) {
  std::vector<float> edges{g.shadow_max_distance, g.shadow_max_distance * (1.0f - g.shadow_distance_fade_width)};
  for (uint32_t i = 0; i < g.shadow_cascade_count; ++i) {
    edges.push_back(g.cascade_splits[int(i)]);
    edges.push_back(g.cascade_splits[int(i)] * (1.0f - g.shadow_blend_width));
  }
  std::vector<float> v;
  constexpr int kRun = 1024;
  for (float e : edges) {
    float up = e, down = e;
    for (int i = 0; i < kRun; ++i) {
      v.push_back(up);
      v.push_back(std::nextafter(down, 0.0f));
      up = std::nextafter(up, 1e30f);
      down = std::nextafter(down, 0.0f);
    }
  }
  const size_t n = (size_t(1) << 20) - v.size();
  const auto uniform = uniform_axis(0.0f, 1.25f * kMaxDistance, n);
  v.insert(v.end(), uniform.begin(), uniform.end());
  return v;
}

std::vector<std::byte> bytes_of(const GlobalUniformData& g) {
  std::vector<std::byte> b(sizeof g);
  std::memcpy(b.data(), &g, sizeof g);
  return b;
}

// `stored`: the cascade count the UBO holds where it is not `count` (-1: it is). The library
// clamps the count to [1, MAX_SHADOW_CASCADES], so 0 selects as 1 cascade and 7 as 4; a kernel
// that dropped the clamp selects cascade -1, or cascades past the splits, and fails.
FunctionUnderTest select_cascade_for(int count, int stored = -1) {
  const GlobalUniformData sweep = shadow_global(count, 0.1f, 0.1f);  // the splits the domain probes
  GlobalUniformData g = sweep;
  if (stored >= 0) g.shadow_cascade_count = uint32_t(stored);
  auto f = [g](auto d) { return ref::select_cascade(d, g); };
  const glm::vec4 s = g.cascade_splits;
  std::string note = "view_depth: 2^20 depths of [0, 125] with runs of consecutive floats at every split and band "
                     "start; " + std::to_string(count) + " cascades" +
                     (stored >= 0 ? " (the UBO holds " + std::to_string(stored) + ", which the library clamps to that)" : "") + ", splits";
  for (int i = 0; i < count; ++i) note += " " + std::to_string(s[i]);
  note += ", blend width 0.1; result (cascade, blend_factor)";
  return FunctionUnderTest{
      .function = "select_cascade",
    .abs_floor = 1.0,  // unit-vector components / [0, 1] values: absolute error near 0
      .file = "common/shadow.glsl",
      .params = {{"float", "view_depth"}},
      .result = "vec2",
      .includes = {"common/bindings.glsl"},
      .call = "sc_select_cascade(view_depth)",
      .preamble = "vec2 sc_select_cascade(float d) { float b; int c = select_cascade(d, b); return vec2(float(c), b); }",
      .domain_note = note,
      .domain = [sweep] { return Domain({scalar_factor(depth_sweep(sweep))}); },
      .bound = [g] { return std::vector<BoundData>{{0, 0, true, bytes_of(g)}}; },
      .judge = judge_with<1>(f),
      .values = values_of<1>(f),
      .id = stored >= 0 ? "select_cascade_count_" + std::to_string(stored) + "_as_" + std::to_string(count)
                   : "select_cascade_" + std::to_string(count) + (count == 1 ? "_cascade" : "_cascades"),
      .defines = {{"HIMALAYA_STAGE_FREE", ""}},
  };
}

FunctionUnderTest shadow_distance_fade_for(const std::string& id, float fade_width) {
  const GlobalUniformData g = shadow_global(4, 0.1f, fade_width);
  auto f = [g](auto d) { return ref::shadow_distance_fade(d, g); };
  return FunctionUnderTest{
      .function = "shadow_distance_fade",
    .abs_floor = 1.0,  // unit-vector components / [0, 1] values: absolute error near 0
      .file = "common/shadow.glsl",
      .params = {{"float", "view_depth"}},
      .result = "float",
      .includes = {"common/bindings.glsl"},
      .domain_note = "view_depth: 2^20 depths of [0, 125]; shadow_max_distance 100, fade width " +
                     std::to_string(fade_width),
      .domain = [g] { return Domain({scalar_factor(depth_sweep(g))}); },
      .bound = [g] { return std::vector<BoundData>{{0, 0, true, bytes_of(g)}}; },
      .judge = judge_with<1>(f),
      .values = values_of<1>(f),
      .id = id,
      .defines = {{"HIMALAYA_STAGE_FREE", ""}},
  };
}

const bool registered [[maybe_unused]] = [] {
  for (int count = 1; count <= int(MAX_SHADOW_CASCADES); ++count) Registry::global().add(select_cascade_for(count));
  // Counts outside [1, MAX_SHADOW_CASCADES], which the library clamps: 0 and 7.
  Registry::global().add(select_cascade_for(1, 0));
  Registry::global().add(select_cascade_for(int(MAX_SHADOW_CASCADES), 7));
  Registry::global().add(shadow_distance_fade_for("shadow_distance_fade", 0.1f));
  Registry::global().add(shadow_distance_fade_for("shadow_distance_fade_hard_cut", 0.0f));
  return true;
}();

}  // namespace
}  // namespace sc
