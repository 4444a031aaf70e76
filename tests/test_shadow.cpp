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

#include "harness/compile/spirv_reflect.h"
#include "harness/core/error.h"
#include "reference/common/shadow.h"
#include "suite/scenes/set_memo.h"
#include "suite/scenes/shadow_checks.h"
#include "tests/gpu_test.h"

namespace sc::testing {
namespace {

class ShadowProperty : public GpuTest {};

// The scenes' sets are kept per process (mutate runs the same scenes for every mutant), found
// by every byte they come from: the same inputs give the kept sets, a map that differs in one
// texel (or in the sign of a zero) computes them again, never another scene's.
TEST(SetMemo, KeepsSetsOnlyForTheSameBytes) {
  ref::Texture2DArray map;
  map.width = 2;
  map.texels = {0.25f, 0.5f};
  int computed = 0;
  auto sets_of = [&](const ref::Texture2DArray& m, int bits) {
    return scene::memo_sets<Interval>(scene::SetKey("SetMemo.test").add(m).add(bits), [&] {
      ++computed;
      return std::vector<Interval>{Interval(m.texels[0])};
    });
  };
  const auto first = sets_of(map, 8);
  EXPECT_EQ(sets_of(map, 8), first);
  EXPECT_EQ(computed, 1);
  EXPECT_NE(sets_of(map, 4), first);  // another part of the key
  EXPECT_EQ(computed, 2);
  ref::Texture2DArray other = map;
  other.texels[1] = std::nextafter(0.5f, 1.0f);
  EXPECT_NE(sets_of(other, 8), first);
  other = map;
  other.texels[0] = 0.0f;
  const auto plus = sets_of(other, 8);
  other.texels[0] = -0.0f;
  EXPECT_NE(sets_of(other, 8), plus);
  EXPECT_EQ(computed, 5);
  // What a key names is part of it: another scene with the same inputs has its own sets.
  const auto elsewhere = scene::memo_sets<Interval>(scene::SetKey("SetMemo.other").add(map).add(8), [&] {
    ++computed;
    return std::vector<Interval>{};
  });
  EXPECT_TRUE(elsewhere->empty());
  EXPECT_EQ(computed, 6);
}

GlobalUniformData global_of(const FunctionUnderTest& f) {
  GlobalUniformData g;
  std::memcpy(static_cast<void*>(&g), f.kernel().bound().at(0).bytes.data(), sizeof g);
  return g;
}

std::vector<const FunctionUnderTest*> registered(const std::string& function) {
  std::vector<const FunctionUnderTest*> out;
  for (const auto& f : Registry::global().functions())
    if (placed_file(f, compiler()) == "common/shadow.glsl" && f.function == function) out.push_back(&f);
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
    EXPECT_EQ(r.verdict, Verdict::fail) << r.report(*f);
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
      << "regenerate with: build/tools/generators/gen_poisson --write glsl/common/shadow.glsl";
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

// ---- The shadow-map functions --------------------------------------------------------------------
//
// glsl/common/shadow.glsl against real shadow maps: the synthetic scenes of suite/scenes/shadow_scene.h
// (a step edge, a tilted plane, a random field, an occluder floating above a receiver, as a D32
// 2D-array image bound where bindings.glsl declares it, the GlobalUBO from GlobalUniformData).
// The main job's table runs a subset of the same checks (the second half of suite/shadow.cpp); here every
// configuration runs, with the properties and the wrong changes they exist to catch.
//
//   sample_shadow_pcf, blocker_search   compute kernels (HIMALAYA_STAGE_FREE), judged against
//                                       reference/common/shadow.h's allowed sets
//   prepare_shadow_proj                 fragment stage (dFdx/dFdy): receiver-plane gradients of
//                                       tilted planes against their analytic slopes
//   sample_shadow_pcss                  fragment stage (gl_FragCoord rotation): behaviours
//   blend_cascade_shadow                fragment stage: continuity across every split and the
//                                       distance fade, PCF and PCSS
//
// Each property has a companion test that applies the wrong change the property exists to
// catch (a one-texel shift of the PCF grid, a wrong sign in the receiver-plane solve, the
// blocker test inverted, the cascade cross-fade reversed) to a scratch copy of glsl/ and
// demands that the same check fails on a stated share of its values, printing the first
// failure it reports. tests/mutations.json applies the same four changes to the registered
// scene functions (the second half of suite/shadow.cpp) and demands only that the spec judge rejects them.
namespace sc::testing {
namespace {

using namespace sc::scene;

class ShadowMaps : public GpuTest {};

// A check run as the main job runs it: the registered scene function `id` (the kernels from its
// file, prerequisites and defines), on `with` (a mutated copy of the library in the wrong-change
// tests), recording into a Judgement of the test's own.
struct Check {
  Judgement judgement;
  FunctionUnderTest f;  // placed in `with`, as a run places it
  SceneRun run;
  explicit Check(const std::string& id, Compiler& with = compiler())
      : f(placed(function(id), with)), run{{with, judgement, f}, gpu()} {}
  // The count and the worst values, as a run's report lists them, for a failure's message.
  std::string summary() const {
    std::string s = run.f.name() + ": " + std::to_string(judgement.failed) + " of " +
                    std::to_string(judgement.values) + " values outside the allowed set\n";
    for (const auto& line : judgement.findings) s += "  " + line + "\n";
    for (const auto& w : judgement.worst) s += "  " + describe_failure(run.f.function, run.f.input_names(), w) + "\n";
    return s;
  }
};

// Every map, radius 0 to 3, 1 to 4 cascades: each GPU value inside the allowed set of
// reference/common/shadow.h (the tolerance is derived there: Interval projection, the
// subTexelPrecisionBits weight box, 4 x 2^-24 of hardware summation per tap, gamma_(n-1) for
// the loop's float sum and 2.5 ULP for the division by the tap count).
TEST_F(ShadowMaps, sample_shadow_pcf_lies_in_the_reference_range) {
  size_t total = 0;
  for (MapKind kind : {MapKind::step_edge, MapKind::tilted_plane, MapKind::random_field, MapKind::occluder})
    for (int cascades = 1; cascades <= 4; ++cascades)
      for (int radius = 0; radius <= 3; ++radius) {
        Check c("sample_shadow_pcf");
        check_pcf(c.run, kind, cascades, radius, 384, uint32_t(17 + cascades * 4 + radius));
        total += c.judgement.values;
        EXPECT_EQ(c.judgement.failed, 0u) << name_of(kind) << " map, " << cascades << " cascades, radius " << radius
                                          << ": " << c.summary();
      }
  EXPECT_GT(total, 0u);
}

// The range is not so wide that it accepts a neighbour: the PCF grid shifted by one texel
// along u fails on the random field (and the failure names the sample and the miss).
TEST_F(ShadowMaps, a_one_texel_shift_of_the_pcf_grid_fails) {
  ScratchLibrary lib;
  lib.replace("common/shadow.glsl", "vec2 uv = p.xy + vec2(x, y) * texel;", "vec2 uv = p.xy + vec2(x + 1, y) * texel;");
  Compiler mutated(lib.root());
  for (int radius = 1; radius <= 3; ++radius) {
    Check c("sample_shadow_pcf", mutated);
    check_pcf(c.run, MapKind::random_field, 2, radius, 384, 5);
    EXPECT_GT(c.judgement.failed, c.judgement.values / 4) << "radius " << radius << ": a shifted PCF grid went unnoticed";
    std::printf("shifted PCF grid, radius %d: %s\n", radius, c.summary().c_str());
  }
}

// Receiver-plane gradients of tilted planes against their analytic slopes, within what
// derivatives of rounded positions allow (the Interval solve of reference/common/shadow.h
// over the derivative boxes); shadow_uv and ref_depth against the projection. The quads that
// span two cascades (columns 14-15, 30-31, 46-47) are included: shadow.glsl differentiates the
// world position and projects the derivative through the pixel's own cascade, so the gradient
// there is that cascade's slope, not garbage and not zero (see the report).
TEST_F(ShadowMaps, prepare_shadow_proj_gradients_match_the_analytic_slopes) {
  for (const auto& plane : gradient_planes()) {
    Check c("prepare_shadow_proj");
    check_gradients(c.run, plane);
    EXPECT_EQ(c.judgement.failed, 0u) << "the " << plane.name << " plane: " << c.summary();
  }
}

// Slopes beyond SHADOW_MAX_RECEIVER_PLANE_GRADIENT come back as exactly +-0.01 (clamp is exact).
TEST_F(ShadowMaps, prepare_shadow_proj_clamps_gradients_at_0_01) {
  Check c("prepare_shadow_proj");
  check_gradients(c.run, steep_plane(), true);
  EXPECT_EQ(c.judgement.failed, 0u) << c.summary();
}

// A wrong sign in the solve (the u numerator negated) fails, naming the pixel and the miss.
TEST_F(ShadowMaps, a_wrong_sign_in_the_receiver_plane_solve_fails) {
  ScratchLibrary lib;
  lib.replace("common/shadow.glsl", "grad = vec2(dy.y * dx.z - dx.y * dy.z,", "grad = vec2(dx.y * dy.z - dy.y * dx.z,");
  Compiler mutated(lib.root());
  Check c("prepare_shadow_proj", mutated);
  check_gradients(c.run, gradient_planes()[0]);
  EXPECT_GT(c.judgement.failed, c.judgement.values / 10) << "a sign error in the receiver-plane solve went unnoticed";
  std::printf("receiver-plane sign error: %s\n", c.summary().c_str());
}

// The count is exact (a float integer) and equal to the reference's wherever every tap's
// verdict is clear of rounding; the average depth of the blockers within sum / n's rounding.
TEST_F(ShadowMaps, blocker_search_counts_and_averages_the_blockers) {
  for (MapKind kind : {MapKind::occluder, MapKind::random_field, MapKind::step_edge})
    for (int cascades : {1, 4})
      for (uint32_t taps : {32u, 16u}) {
        Check c("blocker_search");
        const BlockerCoverage r = check_blockers(c.run, kind, cascades, taps, 1024, 11 + taps + uint32_t(cascades));
        // The check must see blockers (and mostly unambiguous taps) to mean anything.
        EXPECT_GT(r.with_blockers, 1024u / 4) << name_of(kind) << ": too few receivers with blockers";
        EXPECT_GT(r.unambiguous, 1024u / 2) << name_of(kind) << ": too many taps decided by rounding";
        EXPECT_EQ(c.judgement.failed, 0u) << name_of(kind) << " map, " << cascades << " cascades, " << taps
                                          << " taps: " << c.summary();
      }
}

// The blocker test inverted (`stored > receiver` turned into `stored <= receiver`) fails.
TEST_F(ShadowMaps, an_inverted_blocker_test_fails) {
  ScratchLibrary lib;
  lib.replace("common/shadow.glsl", "if (stored > receiver) {", "if (stored <= receiver) {");
  Compiler mutated(lib.root());
  Check c("blocker_search", mutated);
  check_blockers(c.run, MapKind::occluder, 4, 32, 512, 3);
  EXPECT_GT(c.judgement.failed, c.judgement.values / 8) << "an inverted blocker test went unnoticed";
  std::printf("inverted blocker test: %s\n", c.summary().c_str());
}

// No texel nearer the light than the receiver: no blocker, exactly 1 (lit) everywhere.
TEST_F(ShadowMaps, sample_shadow_pcss_without_blockers_is_lit) {
  Check pcss("sample_shadow_pcss");
  const auto img = render_pcss(pcss.run, column_map(0, 0, 0), pcss_global(0.3f, 0));
  for (size_t i = 0; i < img.size(); ++i)
    ASSERT_EQ(img[i], 1.0f) << "sample_shadow_pcss at pixel (" << i % kPcssW << ", " << i / kPcssW
                            << ") with no blocker in the map: GPU " << img[i] << ", expected exactly 1";
}

// A 16-texel occluder strip (columns 120-135) at depth 0.9, a blocker search of 2 texels and a
// penumbra clamped to 64 texels: at the strip's centre (pixels 124-131) every search tap is a
// blocker. With PCSS_FLAG_BLOCKER_EARLY_OUT the result is exactly 0; without it the 64-texel
// PCF reaches the lit floor beside the strip and the result is well above 0 -- so the flag
// is what made it 0.
TEST_F(ShadowMaps, sample_shadow_pcss_early_out_when_every_tap_is_a_blocker) {
  Check pcss("sample_shadow_pcss");
  const auto map = column_map(120, 136, 0.9f);
  const auto with = render_pcss(pcss.run, map, pcss_global(2.0f / kMapSize, kPcssFlagBlockerEarlyOut));
  const auto without = render_pcss(pcss.run, map, pcss_global(2.0f / kMapSize, 0));
  for (uint32_t y = 0; y < kPcssH; ++y)
    for (uint32_t x = 124; x < 132; ++x) {
      const size_t i = size_t(y) * kPcssW + x;
      EXPECT_EQ(with[i], 0.0f) << "sample_shadow_pcss at pixel (" << x << ", " << y
                               << ") with every blocker tap blocked and the early-out flag: GPU " << with[i];
      EXPECT_GT(without[i], 0.5f) << "sample_shadow_pcss at pixel (" << x << ", " << y
                                  << ") without the flag: GPU " << without[i]
                                  << "; a 64-texel penumbra over a 16-texel strip is mostly lit";
    }
}

// Contact hardening: the penumbra is (avg_blocker - receiver) * cascade_pcss_scale, so the
// transition widens with the occluder's height above the receiver; below one texel it is
// clamped to one texel (heights 1e-4 and 2e-3, i.e. 0.03 and 0.5 texel, give the same image);
// above 64 texels to 64 (heights 0.4 and 0.6, 102 and 154 texels, give the same image, and the
// transition stays within 65 texels).
TEST_F(ShadowMaps, sample_shadow_pcss_penumbra_grows_with_the_blocker_distance_and_is_clamped) {
  Check pcss("sample_shadow_pcss");
  const GlobalUniformData g = pcss_global(0.3f, 0);
  const double texel = 1.0 / kMapSize;
  double previous = -1;
  for (double h : {0.01, 0.03, 0.08, 0.15}) {  // 2.6, 7.7, 20.5, 38.4 texels
    const auto img = render_pcss(pcss.run, column_map(0, 128, float(kReceiver + h)), g);
    const double p = std::clamp(h, texel, 64 * texel) / texel;
    const auto t = transition(img, p);
    EXPECT_EQ(t.beyond, 0u) << "sample_shadow_pcss, occluder " << h << " above the receiver: " << t.first_beyond;
    // The 49 rotated taps reach at least half the disk's radius across the edge in every
    // direction (the disk's outermost points are at 0.96, spread around it).
    EXPECT_GE(t.half_width, 0.5 * p) << "sample_shadow_pcss, occluder " << h
                                     << " above the receiver: transition only " << t.half_width
                                     << " texels wide for a penumbra of " << p << " texels";
    EXPECT_GT(t.half_width, previous) << "the penumbra did not grow from the previous height to " << h;
    previous = t.half_width;
  }
  auto same_image = [&](double h1, double h2, const char* what) {
    const auto a = render_pcss(pcss.run, column_map(0, 128, float(kReceiver + h1)), g);
    const auto b = render_pcss(pcss.run, column_map(0, 128, float(kReceiver + h2)), g);
    size_t differ = 0, first = 0;
    for (size_t i = 0; i < a.size(); ++i)
      if (a[i] != b[i] && differ++ == 0) first = i;
    EXPECT_EQ(differ, 0u) << what << ": occluder heights " << h1 << " and " << h2 << " differ at " << differ
                          << " pixels, first (" << first % kPcssW << ", " << first / kPcssW << "): " << a[first]
                          << " vs " << b[first];
    return a;
  };
  const auto low = same_image(1e-4, 2e-3, "penumbra clamped to one texel");
  const auto t_low = transition(low, 1.0);
  EXPECT_EQ(t_low.beyond, 0u) << "one-texel penumbra: " << t_low.first_beyond;
  const auto high = same_image(0.4, 0.6, "penumbra clamped to 64 texels");
  const auto t_high = transition(high, 64.0);
  EXPECT_EQ(t_high.beyond, 0u) << "64-texel penumbra: " << t_high.first_beyond;
  EXPECT_GE(t_high.half_width, 32.0) << "64-texel penumbra only " << t_high.half_width << " texels wide";
}

TEST_F(ShadowMaps, blend_cascade_shadow_is_continuous_across_every_split_and_fades_to_lit) {
  for (uint32_t mode : {SHADOW_MODE_PCF, SHADOW_MODE_PCSS}) {
    Check c("blend_cascade_shadow");
    const Continuity r = check_continuity(c.run, mode);
    EXPECT_EQ(c.judgement.failed, 0u) << (mode == SHADOW_MODE_PCSS ? "PCSS: " : "PCF: ") << c.summary();
    EXPECT_GT(r.lit_checked, 0u);
    // The sweep must see the cascades disagree, or continuity is not being tested.
    EXPECT_GT(r.largest_step, 0.005) << "the cascades' shadows never differed";
  }
}

// The cross-fade reversed (mix(next, this, blend)) jumps at every split and fails.
TEST_F(ShadowMaps, a_reversed_cascade_cross_fade_fails) {
  ScratchLibrary lib;
  lib.replace("common/shadow.glsl", "shadow = mix(shadow, shadow_next, blend);", "shadow = mix(shadow_next, shadow, blend);");
  Compiler mutated(lib.root());
  for (uint32_t mode : {SHADOW_MODE_PCF, SHADOW_MODE_PCSS}) {
    Check c("blend_cascade_shadow", mutated);
    check_continuity(c.run, mode);
    EXPECT_GT(c.judgement.failed, 0u) << "a reversed cross-fade went unnoticed";
    std::printf("reversed cross-fade: %s\n", c.summary().c_str());
  }
}

}  // namespace
}  // namespace sc::testing
