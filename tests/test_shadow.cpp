// glsl/common/shadow.glsl: select_cascade (1 to 4 cascades) and shadow_distance_fade over
// dense depth sweeps (registered in suite/shadow.cpp); the exact cascade index and the ends
// of the blend and fade ramps; the fragment-stage functions compiled and validated; the
// committed Poisson disks against their generator and their constraints.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>

#include "harness/error.h"
#include "harness/spirv_reflect.h"
#include "reference/shadow.h"
#include "tests/gpu_test.h"

SC_TEST_LIBRARY_FILE("common/shadow.glsl", "Shadow");

namespace sc::testing {
namespace {

class ShadowProperty : public GpuTest {};

GlobalUniformData global_of(const FunctionUnderTest& f) {
  GlobalUniformData g;
  std::memcpy(static_cast<void*>(&g), f.bound().at(0).bytes.data(), sizeof g);
  return g;
}

std::vector<const FunctionUnderTest*> registered(const std::string& function) {
  std::vector<const FunctionUnderTest*> out;
  for (const auto& f : Registry::global().functions())
    if (f.file == "common/shadow.glsl" && f.function == function) out.push_back(&f);
  return out;
}

// The cascade count the library selects with: the UBO's, clamped to [1, MAX_SHADOW_CASCADES]
// (two registrations hold 0 and 7 there).
int cascades_of(const GlobalUniformData& g) {
  return std::clamp(int(g.shadow_cascade_count), 1, int(MAX_SHADOW_CASCADES));
}

// Depths on both sides of every split and band start: 64 consecutive floats each way.
std::vector<float> edges_of(const GlobalUniformData& g) {
  std::vector<float> e{0.0f, g.shadow_max_distance, 2 * g.shadow_max_distance};
  for (int i = 0; i < cascades_of(g); ++i) {
    e.push_back(g.cascade_splits[int(i)]);
    e.push_back(g.cascade_splits[int(i)] * (1.0f - g.shadow_blend_width));
  }
  std::vector<float> v;
  for (float x : e) {
    float up = x, down = x;
    for (int i = 0; i < 64; ++i) {
      v.push_back(up);
      v.push_back(down);
      up = std::nextafter(up, 1e30f);
      down = std::nextafter(down, 0.0f);
    }
  }
  for (int i = 0; i <= 4096; ++i) v.push_back(1.25f * g.shadow_max_distance * float(i) / 4096.0f);
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

TEST_F(ShadowProperty, one_to_four_cascades_are_registered) {
  std::vector<uint32_t> counts;
  for (const auto* f : registered("select_cascade")) counts.push_back(global_of(*f).shadow_cascade_count);
  std::sort(counts.begin(), counts.end());
  // 0 and 7: counts outside [1, 4] that the library clamps (a kernel without the clamp fails).
  EXPECT_EQ(counts, (std::vector<uint32_t>{0, 1, 2, 3, 4, 7}));
}

// The cascade index, stated independently of the port: the number of splits at or below the
// depth (the splits increase), at most count - 1. Bit-exact on every driver, since it comes
// from exact comparisons of the input with UBO floats. The blend factor: exactly 0 before a
// band's start, in the last cascade, and at every split (where the next cascade takes over
// alone); in [0, 1] everywhere; inside its allowed set (the judge).
TEST_F(ShadowProperty, select_cascade_index_is_exact_and_blend_stays_in_its_band) {
  for (const auto* f : registered("select_cascade")) {
    const GlobalUniformData g = global_of(*f);
    const int count = cascades_of(g);
    const auto d = edges_of(g);
    const auto out = evaluate(*f, d);
    size_t bad = 0;
    for (size_t i = 0; i < d.size(); ++i) {
      int expected = 0;
      for (int c = 0; c < count; ++c) expected += g.cascade_splits[c] <= d[i];
      expected = std::min(expected, count - 1);
      const float cascade = out[2 * i], blend = out[2 * i + 1];
      const float split = g.cascade_splits[expected];
      const bool in_band = expected + 1 < count && d[i] > split * (1.0f - g.shadow_blend_width) * (1 + 0x1p-22f);
      const bool before_band = expected + 1 >= count || d[i] < split * (1.0f - g.shadow_blend_width) * (1 - 0x1p-22f);
      const bool ok = cascade == float(expected) && blend >= 0.0f && blend <= 1.0f &&
                      (!before_band || blend == 0.0f) && (!in_band || blend > 0.0f);
      if (!ok && ++bad <= 5)
        ADD_FAILURE() << f->name() << "(view_depth=" << hex(d[i]) << " (" << d[i] << ")) = (" << cascade << ", "
                      << blend << "), expected cascade " << expected << (before_band ? ", blend 0" : "")
                      << (in_band ? ", blend > 0" : "");
    }
    EXPECT_EQ(bad, 0u) << f->name() << " over " << d.size() << " depths";
  }
}

// Within one cascade the blend rises with depth. Not a conformance requirement (either-
// neighbour rounding may invert two adjacent values), but on lavapipe every operation is
// rounded to nearest, which is monotone: there it must not decrease.
TEST_F(ShadowProperty, blend_and_fade_do_not_decrease_on_lavapipe) {
  if (!gpu().info().is_lavapipe()) GTEST_SKIP() << "monotonicity holds for round-to-nearest drivers only";
  for (const auto* f : registered("select_cascade")) {
    const auto d = edges_of(global_of(*f));
    const auto out = evaluate(*f, d);
    for (size_t i = 1; i < d.size(); ++i)
      if (out[2 * i] == out[2 * i - 2]) {
        ASSERT_GE(out[2 * i + 1], out[2 * i - 1]) << f->name() << " between " << hex(d[i - 1]) << " and " << hex(d[i]);
      }
  }
  for (const auto* f : registered("shadow_distance_fade")) {
    const auto d = edges_of(global_of(*f));
    const auto out = evaluate(*f, d);
    for (size_t i = 1; i < d.size(); ++i)
      ASSERT_GE(out[i], out[i - 1]) << f->name() << " between " << hex(d[i - 1]) << " and " << hex(d[i]);
  }
}

// Fully lit from the maximum distance on, exactly (an exact comparison, not the end of the
// ramp); full-strength shadows, exactly 0, before the fade band; a hard cut with width 0.
TEST_F(ShadowProperty, distance_fade_reaches_fully_lit_at_the_maximum_distance) {
  for (const auto* f : registered("shadow_distance_fade")) {
    const GlobalUniformData g = global_of(*f);
    const float max = g.shadow_max_distance, start = max * (1.0f - g.shadow_distance_fade_width);
    const auto d = edges_of(g);
    const auto out = evaluate(*f, d);
    for (size_t i = 0; i < d.size(); ++i) {
      if (d[i] >= max) EXPECT_EQ(out[i], 1.0f) << f->name() << "(" << hex(d[i]) << ")";
      else if (d[i] < start * (1 - 0x1p-22f) || g.shadow_distance_fade_width == 0.0f)
        EXPECT_EQ(out[i], 0.0f) << f->name() << "(" << hex(d[i]) << ")";
      else EXPECT_TRUE(out[i] >= 0.0f && out[i] <= 1.0f) << f->name() << "(" << hex(d[i]) << ")";
    }
  }
}

// The texture and fragment-stage functions: each one called from a fragment shader with
// bindings.glsl, compiled, and run through the SPIR-V validator; the shadow-map bindings are
// the library's (set 2, bindings 5 and 6).
TEST(ShadowCompile, the_fragment_stage_functions_compile_and_validate) {
  const std::string src = R"(#version 460
#include "common/bindings.glsl"
#include "common/shadow.glsl"
layout(location = 0) in vec3 world_pos;
layout(location = 1) in vec3 world_normal;
layout(location = 2) in float view_depth;
layout(location = 0) out vec4 color;
void main() {
    float blend;
    int cascade = select_cascade(view_depth, blend);
    ShadowProjData proj = prepare_shadow_proj(world_pos, world_normal, cascade);
    float avg, n;
    blocker_search(proj, cascade, 0.5, avg, n);
    color = vec4(sample_shadow_pcf(world_pos, world_normal, cascade), sample_shadow_pcss(proj, cascade),
                 blend_cascade_shadow(world_pos, world_normal, view_depth), avg + n + shadow_distance_fade(view_depth));
})";
  const auto words = compiler().compile({"shadow fragment", src, Stage::fragment, {}});
  EXPECT_EQ(spirv::validate_vulkan_1_2(words), "");
  const spirv::Module m(words);
  ASSERT_NE(m.find_binding(2, 5), nullptr);
  EXPECT_EQ(m.find_binding(2, 5)->type, "sampler2DArrayShadow");
  EXPECT_EQ(m.find_binding(2, 6)->type, "sampler2DArray");
  // The same functions do not compile in a compute shader (no derivatives, no gl_FragCoord),
  // which is why the suite's kernels define HIMALAYA_STAGE_FREE.
  EXPECT_THROW(compiler().compile({"shadow compute",
                                   "#version 460\n#include \"common/bindings.glsl\"\n#include \"common/shadow.glsl\"\n"
                                   "layout(local_size_x = 1) in;\nvoid main() {}\n",
                                   Stage::compute, {}}),
               CompileError);
}

// A depth equal to a split belongs to the next cascade; `<=` instead of `<` puts it in the
// current one, and the dense test (its domain holds every split exactly) must fail.
TEST_F(ShadowProperty, a_split_assigned_to_the_wrong_cascade_fails) {
  ScratchLibrary lib;
  lib.replace("common/shadow.glsl", "if (view_depth < global.cascade_splits[i])", "if (view_depth <= global.cascade_splits[i])");
  Compiler mutated(lib.root());
  for (const auto* f : registered("select_cascade")) {
    if (cascades_of(global_of(*f)) == 1) continue;  // one cascade: every depth is in it either way
    const FunctionResult r = run_function(*f, mutated);
    EXPECT_EQ(r.verdict, "fail") << r.report(*f);
    EXPECT_GT(r.judgement.failed, 0u) << f->name();
  }
}

// ---- Poisson disks ---------------------------------------------------------------------------

std::string library_text(const std::string& file) {
  std::ifstream in(compiler().library_root() / file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The text between shadow.glsl's marker lines.
std::string committed_block() {
  const std::string text = library_text("common/shadow.glsl");
  const std::string begin = std::string(ref::kPoissonBegin) + "\n";
  const auto b = text.find(begin);
  const auto e = text.find(ref::kPoissonEnd, b == std::string::npos ? 0 : b);
  if (b == std::string::npos || e == std::string::npos) return "(markers not found)";
  return text.substr(b + begin.size(), e - b - begin.size());
}

// The points of `const vec2 name[n] = vec2[](...);` in GLSL text, parsed from the literals.
std::vector<glm::dvec2> parse_disk(const std::string& text, const std::string& name, int* declared) {
  std::smatch m;
  const std::regex decl("const vec2 " + name + R"(\[(\d+)\] = vec2\[\]\(([^;]*)\);)");
  if (!std::regex_search(text, m, decl)) return {};
  *declared = std::stoi(m[1]);
  const std::string body = m[2];
  std::vector<glm::dvec2> pts;
  const std::regex point(R"(vec2\(([-+0-9.eE]+), ([-+0-9.eE]+)\))");
  for (auto it = std::sregex_iterator(body.begin(), body.end(), point); it != std::sregex_iterator(); ++it)
    pts.push_back({double(std::stof((*it)[1])), double(std::stof((*it)[2]))});
  return pts;
}

// "" when every point lies in the open unit disk and every pair is at least `min_distance`
// apart (in double, on the floats as written), else the first violation.
std::string check_disk(const std::vector<glm::dvec2>& p, double min_distance) {
  for (size_t i = 0; i < p.size(); ++i) {
    if (!(p[i].x * p[i].x + p[i].y * p[i].y < 1.0))
      return "point " + std::to_string(i) + " (" + std::to_string(p[i].x) + ", " + std::to_string(p[i].y) +
             ") lies outside the unit disk";
    for (size_t j = 0; j < i; ++j)
      if (glm::distance(p[i], p[j]) < min_distance)
        return "points " + std::to_string(j) + " and " + std::to_string(i) + " are " +
               std::to_string(glm::distance(p[i], p[j])) + " apart, less than " + std::to_string(min_distance);
  }
  return "";
}

TEST(PoissonDisks, the_committed_arrays_are_what_the_generator_prints) {
  EXPECT_EQ(committed_block(), ref::poisson_glsl())
      << "regenerate with: build/tools/gen_poisson --write glsl/common/shadow.glsl";
}

TEST(PoissonDisks, every_point_lies_in_the_disk_and_keeps_the_minimum_distance) {
  const std::string text = library_text("common/shadow.glsl");
  for (const auto& d : ref::kPoissonDisks) {
    int declared = 0;
    const auto pts = parse_disk(text, d.name, &declared);
    EXPECT_EQ(declared, d.count) << d.name;
    EXPECT_EQ(int(pts.size()), d.count) << d.name;
    EXPECT_EQ(check_disk(pts, d.min_distance), "") << d.name;
  }
  // The interface's sizes.
  int n32 = 0, n49 = 0;
  parse_disk(text, "kBlockerSearchSamples", &n32);
  parse_disk(text, "kPCFSamples", &n49);
  EXPECT_EQ(n32, 32);
  EXPECT_EQ(n49, 49);
}

TEST(PoissonDisks, the_checks_catch_a_point_too_close_or_outside) {
  int declared = 0;
  auto pts = parse_disk(library_text("common/shadow.glsl"), "kPCFSamples", &declared);
  ASSERT_EQ(pts.size(), 49u);
  auto close = pts;
  close[7] = close[3] + glm::dvec2(0.1, 0.0);
  EXPECT_NE(check_disk(close, 0.16).find("and 7 are"), std::string::npos) << check_disk(close, 0.16);
  auto outside = pts;
  outside[5] = {0.8, 0.6};  // on the circle: x^2 + y^2 = 1 is not inside the open disk
  EXPECT_NE(check_disk(outside, 0.0).find("point 5"), std::string::npos);
}

// The generator is deterministic (a fixed seed, no transcendental functions).
TEST(PoissonDisks, the_generator_is_deterministic) {
  EXPECT_EQ(ref::poisson_glsl(), ref::poisson_glsl());
  EXPECT_EQ(ref::poisson_disk(ref::kPoissonDisks[0]).size(), 32u);
}

}  // namespace
}  // namespace sc::testing
