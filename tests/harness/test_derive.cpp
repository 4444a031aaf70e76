// The derived reference (harness/derive/derive.h, issue 27's first slice): allowed sets
// computed from the SPIR-V of a function's generated kernel, held against the hand port of
// the BRDF (reference/common/brdf.h) and against lavapipe's values.
//   - sound: where the code and its port compute the same maths, the port's exact value
//     (long double) lies in every derived set;
//   - the GPU's values lie in the derived sets;
//   - a library whose maths differ from the port (a constant scaled by 1.001) gives sets that
//     leave out the port's value;
//   - what the evaluator does not model (a texture lookup, a loop) is "not derivable", with
//     the op and the library function and file it is in.
// The derived sets' widths are printed beside the port's (median and p99, ULP).
#include <gtest/gtest.h>

#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <type_traits>

#include "harness/derive/derive.h"
#include "harness/judge/stats.h"
#include "reference/common/brdf.h"
#include "suite/scenes/shadow_scene.h"
#include "tests/gpu_test.h"

namespace sc::testing {
namespace {

using ref::vec3;
using scene::LightFrame;
using scene::shadow_global;
// The scalar of FunctionUnderTest::values (long double since the derived reference holds the
// port's value against its sets, double before).
using ValueScalar = std::conditional_t<std::is_invocable_v<ValueFn, const float*, double*>, double, long double>;

// The port's allowed sets of one sample (the Interval instantiation the judge runs).
using PortFn = std::function<void(const float*, Interval*)>;
const std::map<std::string, PortFn>& ports() {
  static const std::map<std::string, PortFn> p = {
      {"D_GGX", [](const float* x, Interval* o) { o[0] = ref::D_GGX(Interval(x[0]), Interval(x[1])); }},
      {"V_SmithGGX",
       [](const float* x, Interval* o) { o[0] = ref::V_SmithGGX(Interval(x[0]), Interval(x[1]), Interval(x[2])); }},
      {"F_Schlick",
       [](const float* x, Interval* o) {
         const vec3<Interval> r = ref::F_Schlick(Interval(x[0]), vec3<Interval>(Interval(x[1]), Interval(x[2]), Interval(x[3])));
         for (int c = 0; c < 3; ++c) o[c] = r[c];
       }},
      {"Fd_Lambert",
       [](const float* x, Interval* o) {
         const vec3<Interval> r = ref::Fd_Lambert(vec3<Interval>(Interval(x[0]), Interval(x[1]), Interval(x[2])));
         for (int c = 0; c < 3; ++c) o[c] = r[c];
       }},
  };
  return p;
}

// The buffers the suite fills for f (FunctionUnderTest::bound), as the derived reference takes
// them: the runner converts its BoundData the same way.
std::vector<derive::UploadedBuffer> uploaded_of(const FunctionUnderTest& f) {
  std::vector<derive::UploadedBuffer> u;
  if (const auto& bound = f.kernel().bound)
    for (const BoundData& b : bound()) u.push_back({b.set, b.binding, b.uniform, b.bytes});
  return u;
}

derive::Program derived(const FunctionUnderTest& declared, Compiler& c = compiler(), bool with_uploads = true) {
  const FunctionUnderTest f = placed(declared, c);
  const HarnessBindings io = harness_bindings(f, c);
  return derive::Program(c.compile(kernel_shader(f, false, io)), io, f.input_width(), f.output_width(),
                         &c.library_index(), with_uploads ? uploaded_of(f) : std::vector<derive::UploadedBuffer>{});
}

// n samples spread over the whole domain (a stride coprime with its 2^20 points, so every
// factor's values mix rather than the first factor standing still).
std::vector<float> spread_samples(const FunctionUnderTest& f, size_t n) {
  const Domain d = f.kernel().domain();
  const size_t w = size_t(d.width());
  std::vector<float> in(n * w);
  for (size_t i = 0; i < n; ++i) d.fill((i * 1000003 + 12345) % d.size(), 1, std::span<float>(&in[i * w], w));
  return in;
}

bool holds(const AllowedFloats& a, double x) {
  if (a.any) return true;
  return !std::isnan(x) && double(a.first) <= x && x <= double(a.last);
}

void add_width(ErrorStats& w, const AllowedFloats& a) {
  if (!a.any && std::isfinite(a.first) && std::isfinite(a.last)) w.add_finite(ulp_distance(a.first, a.last));
}

constexpr size_t kSamples = 4096;

class Derive : public GpuTest {};

// (a) and (b), with the widths: each BRDF function on 4096 samples of its domain.
TEST_F(Derive, BrdfSetsHoldThePortsExactValueAndTheGpuValues) {
  for (const auto& [name, port] : ports()) {
    SCOPED_TRACE(name);
    const FunctionUnderTest& f = function(name);
    const derive::Program p = derived(f);
    ASSERT_TRUE(p.derivable()) << p.not_derivable();
    const int win = f.input_width(), nout = f.output_width();
    const std::vector<float> in = spread_samples(f, kSamples);
    const std::vector<float> gpu = evaluate(f, in);
    ASSERT_EQ(gpu.size(), kSamples * size_t(nout));
    ErrorStats derived_width, port_width;
    size_t unsound = 0, gpu_outside = 0, unconstrained = 0, port_unconstrained = 0, same_as_port = 0;
    // Per-sample cost, both on the scalar Interval (a rough figure: the benchmark and
    // IntervalLanes come later).
    using clock = std::chrono::steady_clock;
    const auto tw = clock::now();
    for (size_t i = 0; i < kSamples; ++i) {
      Interval d[4];
      (void)p.evaluate_walked(&in[i * size_t(win)], d);
    }
    const auto t0 = clock::now();
    std::vector<Interval> batch(kSamples * size_t(nout));
    EXPECT_EQ(p.evaluate(in.data(), kSamples, batch.data()), 0u);
    const auto t1 = clock::now();
    for (size_t i = 0; i < kSamples; ++i) {
      Interval q[4];
      port(&in[i * size_t(win)], q);
    }
    const auto t2 = clock::now();
    auto ns = [](auto d) { return std::chrono::duration<double, std::nano>(d).count() / double(kSamples); };
    for (size_t i = 0; i < kSamples; ++i) {
      const float* x = &in[i * size_t(win)];
      Interval d[4], q[4];
      const auto why = p.evaluate(x, d);
      ASSERT_FALSE(why) << *why << " at sample " << i;
      port(x, q);
      ValueScalar exact[4];
      f.kernel().values(x, exact);
      for (int c = 0; c < nout; ++c) {
        const AllowedFloats a = allowed_floats(d[c]), b = allowed_floats(q[c]);
        add_width(derived_width, a);
        add_width(port_width, b);
        same_as_port += a.any == b.any && a.first == b.first && a.last == b.last;
        unconstrained += a.any;
        port_unconstrained += b.any;
        const float g = gpu[i * size_t(nout) + size_t(c)];
        if (!holds(a, exact[c]) && ++unsound <= 5)
          ADD_FAILURE() << name << " sample " << i << " component " << c << " (" << x[0] << ", " << x[1]
                        << "...): the port's exact value " << exact[c] << " is outside the derived set ["
                        << a.first << ", " << a.last << "]";
        if (!(a.any || (!std::isnan(g) && a.first <= g && g <= a.last)) && ++gpu_outside <= 5)
          ADD_FAILURE() << name << " sample " << i << " component " << c << ": lavapipe's " << hex(g) << " (" << g
                        << ") is outside the derived set [" << a.first << ", " << a.last << "]";
      }
    }
    EXPECT_EQ(unsound, 0u);
    EXPECT_EQ(gpu_outside, 0u);
    // The figures for docs/derived-reference.md (issue 27, 5): width of the finite sets, in ULP.
    std::printf("[ derive ] %-10s %zu values: derived width median %llu p99 %llu ULP (%zu unconstrained); "
                "port median %llu p99 %llu ULP (%zu unconstrained); the same set as the port's on %zu; "
                "%zu instructions, %.0f ns a sample derived (%s), %.0f walked, %.0f ns the port (std::function, not "
                "inlined)\n",
                name.c_str(), kSamples * size_t(nout), (unsigned long long)derived_width.percentile(0.5),
                (unsigned long long)derived_width.percentile(0.99), unconstrained,
                (unsigned long long)port_width.percentile(0.5), (unsigned long long)port_width.percentile(0.99),
                port_unconstrained, same_as_port, p.instructions(), ns(t1 - t0),
                p.on_lanes() ? "lowered, on lanes" : p.lowered() ? "lowered" : "walked", ns(t0 - tw), ns(t2 - t1));
  }
}

// (c) The code and its port computing different maths: D_GGX with PI scaled by 1.001 in the
// library. The port's exact value must fall outside the sets derived from that code, wherever
// those are narrower than the 0.1 % change (most of the domain; near NdotH = 1 at small
// roughness the sets are wide or unconstrained by nature, brdf.cpp says why).
TEST_F(Derive, ALibraryWhoseMathsDifferFromThePortIsCaught) {
  ScratchLibrary lib;
  lib.replace("common/brdf.glsl", "return a2 / (PI * d * d);", "return a2 / (PI * 1.001 * d * d);");
  Compiler mutant(lib.root(), "off");
  const FunctionUnderTest& f = function("D_GGX");
  const derive::Program p = derived(f, mutant);
  ASSERT_TRUE(p.derivable()) << p.not_derivable();
  const std::vector<float> in = spread_samples(f, kSamples);
  size_t constrained = 0, outside = 0;
  for (size_t i = 0; i < kSamples; ++i) {
    Interval d;
    ValueScalar exact;
    ASSERT_FALSE(p.evaluate(&in[2 * i], &d));
    f.kernel().values(&in[2 * i], &exact);
    const AllowedFloats a = allowed_floats(d);
    if (a.any) continue;
    ++constrained;
    outside += !holds(a, exact);
  }
  std::printf("[ derive ] D_GGX with PI * 1.001: the port's value outside the derived set on %zu of %zu "
              "constrained samples\n", outside, constrained);
  EXPECT_GT(constrained, kSamples / 2);
  EXPECT_GT(outside, constrained * 3 / 4);
}

// A kernel of a library function given as text, over a scratch copy of the library.
derive::Program derived_from(ScratchLibrary& lib, const std::string& file, const std::string& body,
                             const std::string& call, int in_width) {
  lib.write(file, body);
  Compiler c(lib.root(), "off");
  std::string args;
  for (int k = 0; k < in_width; ++k) args += (k ? ", " : "") + std::string("sc_in[") + std::to_string(k) + "]";
  const std::string text =
      "#version 460\n#include \"" + file + "\"\nlayout(local_size_x = 256) in;\n"
      "layout(std430, set = 3, binding = 0) readonly buffer ScInputs { float sc_in[]; };\n"
      "layout(std430, set = 3, binding = 1) writeonly buffer ScOutputs { float sc_out[]; };\n"
      "void main() { sc_out[0] = " + call + "(" + args + "); }\n";
  return derive::Program(c.compile(ShaderSource{.name = "kernel " + call, .text = text}), HarnessBindings{}, in_width,
                         1, &c.library_index());
}

// (d) A texture lookup is not modelled: the program says so, naming the op, the library
// function it is in and where that is defined.
TEST_F(Derive, ATextureLookupIsNotDerivableAndSaysWhere) {
  ScratchLibrary lib;
  const derive::Program p = derived_from(lib, "common/derive_lookup.glsl",
                                         "layout(set = 0, binding = 0) uniform sampler2D lookup_tex;\n"
                                         "\n"
                                         "float lookup(float u, float v) {\n"
                                         "    return textureLod(lookup_tex, vec2(u, v), 0.0).x * 2.0;\n"
                                         "}\n",
                                         "lookup", 2);
  EXPECT_FALSE(p.derivable());
  EXPECT_NE(p.not_derivable().find("not derivable: OpImageSampleExplicitLod in lookup (common/derive_lookup.glsl:3)"),
            std::string::npos)
      << p.not_derivable();
  float in[2] = {0.5f, 0.5f};
  Interval out;
  EXPECT_EQ(p.evaluate(in, &out).value_or(""), p.not_derivable());
}

// A bounded loop is evaluated iteration by iteration: four additions of x, one open segment
// through the loop's phi (a driver may unroll and re-associate it), whose set holds the exact
// 4x and is a few ULP wide.
derive::Program repeat4(ScratchLibrary& lib) {
  return derived_from(lib, "common/derive_loop.glsl",
                      "float repeat4(float x) {\n"
                      "    float s = 0.0;\n"
                      "    for (int k = 0; k < 4; ++k) s += x;\n"
                      "    return s;\n"
                      "}\n",
                      "repeat4", 1);
}

TEST_F(Derive, ABoundedLoopIsDerivedIterationByIteration) {
  ScratchLibrary lib;
  const derive::Program p = repeat4(lib);
  ASSERT_TRUE(p.derivable()) << p.not_derivable();
  for (const float x : {0.1f, 1.0f, -3.5f, 1e-3f}) {
    Interval out;
    ASSERT_FALSE(p.evaluate(&x, &out));
    const AllowedFloats a = allowed_floats(out);
    EXPECT_TRUE(holds(a, 4.0 * double(x))) << x << ": " << a.first << " .. " << a.last;
    EXPECT_LE(ulp_distance(a.first, a.last), 8u) << x;  // three roundings of ~4x, not anything
  }
}

// A loop whose condition depends on a rounded value: divide by 3 while s * 3 > 1. From 0.2 or 2
// every comparison is decided (0 and 2 divisions); from 9, after three divisions s is a range
// around 1/3 whose triple may or may not exceed 1: the iteration count is not known, and the
// sample is not derivable, with the reason.
TEST_F(Derive, ALoopWhoseConditionIsUndecidedIsNotDerivable) {
  ScratchLibrary lib;
  const derive::Program p = derived_from(lib, "common/derive_loop.glsl",
                                         "float thirds(float x) {\n"
                                         "    float s = x;\n"
                                         "    float n = 0.0;\n"
                                         "    while (s * 3.0 > 1.0) {\n"
                                         "        s = s / 3.0;\n"
                                         "        n += 1.0;\n"
                                         "    }\n"
                                         "    return n;\n"
                                         "}\n",
                                         "thirds", 1);
  ASSERT_TRUE(p.derivable()) << p.not_derivable();
  for (const auto& [x, n] : {std::pair{0.2f, 0.0}, std::pair{2.0f, 2.0}}) {
    Interval out;
    ASSERT_FALSE(p.evaluate(&x, &out)) << x;
    const AllowedFloats a = allowed_floats(out);
    EXPECT_TRUE(a.first == float(n) && a.last == float(n)) << x << ": " << a.first << " .. " << a.last;
  }
  const float nine = 9.0f;
  Interval out;
  EXPECT_EQ(p.evaluate(&nine, &out).value_or(""), "not derivable: a loop whose condition is undecided (iteration 4)");
  // A break whose condition is undecided leaves the loop on one way only: the ways cannot be
  // joined at the selection's merge.
  ScratchLibrary lib2;
  const derive::Program q = derived_from(lib2, "common/derive_loop.glsl",
                                         "float breaks(float x) {\n"
                                         "    float s = x;\n"
                                         "    for (int k = 0; k < 8; ++k) {\n"
                                         "        if (s * 3.0 > 1.0) break;\n"
                                         "        s = s * 3.0;\n"
                                         "    }\n"
                                         "    return s;\n"
                                         "}\n",
                                         "breaks", 1);
  ASSERT_TRUE(q.derivable()) << q.not_derivable();
  const float third = 1.0f / 3.0f;  // times 3 is 1 + 2^-25 exactly: either 1 or the float above
  EXPECT_EQ(q.evaluate(&third, &out).value_or(""),
            "not derivable: an undecided branch whose one way leaves its loop (a break or continue)");
  const float small = 0.01f;  // 0.03, 0.09, 0.27, 0.81, then 2.43 > 1: decided each time
  ASSERT_FALSE(q.evaluate(&small, &out));
  EXPECT_TRUE(holds(allowed_floats(out), double(small) * 81));
}

// A loop longer than the cap is not derivable, never cut short.
TEST_F(Derive, ALoopPastTheIterationCapIsNotDerivable) {
  ScratchLibrary lib;
  const derive::Program p = derived_from(lib, "common/derive_loop.glsl",
                                         "float repeat2000(float x) {\n"
                                         "    float s = 0.0;\n"
                                         "    for (int k = 0; k < 2000; ++k) s += x;\n"
                                         "    return s;\n"
                                         "}\n",
                                         "repeat2000", 1);
  ASSERT_TRUE(p.derivable()) << p.not_derivable();
  const float x = 1.0f;
  Interval out;
  EXPECT_EQ(p.evaluate(&x, &out).value_or(""), "not derivable: a loop that runs more than 1024 iterations");
}

// A branch the intervals cannot decide is taken both ways and joined: x * x > t with t the
// float just below the exact square, which either float neighbour of the square may or may
// not exceed. The derived set holds both ways' results; a decided input gives one way only.
TEST_F(Derive, AnUndecidedBranchJoinsBothWays) {
  ScratchLibrary lib;
  const float x = 0.1f;
  const double square = double(x) * double(x);
  const float t = float_down(square);
  ASSERT_LT(double(t), square);  // 0.1f squared is not a float
  char def[64];
  std::snprintf(def, sizeof def, "%.9g", double(t));
  const derive::Program p = derived_from(lib, "common/derive_branch.glsl",
                                         std::string("float branchy(float x) {\n"
                                                     "    float r;\n"
                                                     "    if (x * x > ") + def + ") r = x * 2.0;\n"
                                                     "    else r = 1.0 - x;\n"
                                                     "    return r;\n"
                                                     "}\n",
                                         "branchy", 1);
  ASSERT_TRUE(p.derivable()) << p.not_derivable();
  Interval out;
  ASSERT_FALSE(p.evaluate(&x, &out));
  const AllowedFloats a = allowed_floats(out);
  EXPECT_TRUE(holds(a, double(x) * 2.0) && holds(a, 1.0 - double(x))) << a.first << " .. " << a.last;
  const float decided = 0.5f;  // 0.25 > 0.0100000007: one way only
  ASSERT_FALSE(p.evaluate(&decided, &out));
  const AllowedFloats b = allowed_floats(out);
  EXPECT_TRUE(holds(b, 1.0) && !holds(b, 0.5)) << b.first << " .. " << b.last;
}

// ---- Reads of the library's own buffers ----------------------------------------------------

// Holds every sample's derived sets against the exact values and the GPU's: the count of
// values checked, and a failure (at most five reported) for each one outside.
struct Checked {
  size_t values = 0, unsound = 0, gpu_outside = 0, underived = 0;
};
Checked check_sets(const std::string& name, const derive::Program& p, const FunctionUnderTest& f,
                   const std::vector<float>& in, const std::function<void(const float*, long double*)>& exact) {
  const int win = f.input_width(), nout = f.output_width();
  const size_t n = in.size() / size_t(win);
  const std::vector<float> gpu = evaluate(f, in);
  Checked c;
  std::vector<Interval> d(static_cast<size_t>(nout));
  std::vector<long double> e(static_cast<size_t>(nout));
  for (size_t i = 0; i < n; ++i) {
    const float* x = &in[i * size_t(win)];
    if (const auto why = p.evaluate(x, d.data())) {
      if (++c.underived <= 5) ADD_FAILURE() << name << " sample " << i << ": " << *why;
      continue;
    }
    exact(x, e.data());
    for (int k = 0; k < nout; ++k) {
      ++c.values;
      const AllowedFloats a = allowed_floats(d[size_t(k)]);
      const float g = gpu[i * size_t(nout) + size_t(k)];
      const long double v = e[size_t(k)];
      // The exact value against the float line: in the set when the floats either side of it are.
      const bool in_set = a.any || (!std::isnan(double(v)) && (long double)a.first <= v && v <= (long double)a.last);
      if (!in_set && ++c.unsound <= 5)
        ADD_FAILURE() << name << " sample " << i << " component " << k << " (" << x[0] << ", " << x[1] << ", ...): "
                      << "the exact value " << double(v) << " is outside the derived set [" << a.first << ", " << a.last
                      << "]";
      if (!(a.any || (!std::isnan(g) && a.first <= g && g <= a.last)) && ++c.gpu_outside <= 5)
        ADD_FAILURE() << name << " sample " << i << " component " << k << ": lavapipe's " << hex(g) << " (" << g
                      << ") is outside the derived set [" << a.first << ", " << a.last << "]";
    }
  }
  return c;
}


// A declaration of a shadow.glsl function that takes a cascade index: the index is passed as
// a float (the kernel's inputs are floats) and converted in a wrapper.
FunctionUnderTest shadow_function(const std::string& name, std::vector<Param> params, const std::string& args) {
  const GlobalUniformData g = shadow_global(4, LightFrame());
  std::vector<std::byte> bytes(sizeof g);
  std::memcpy(bytes.data(), &g, sizeof g);
  std::string decl, call;
  for (size_t k = 0; k < params.size(); ++k) {
    decl += (k ? ", " : "") + params[k].type + " " + params[k].name;
    call += (k ? ", " : "") + params[k].name;
  }
  params.push_back({"float", "cascade"});
  return FunctionUnderTest{
      .function = name,
      .params = params,
      .result = "vec3",
      .includes = {"common/bindings.glsl"},
      .id = "derive_" + name,
      .defines = {{"HIMALAYA_STAGE_FREE", ""}},
      .kind = GeneratedKernel{
          .call = "sc_" + name + "(" + call + ", cascade)",
          .preamble = "vec3 sc_" + name + "(" + decl + ", float c) { return " + name + "(" + args + ", int(c)); }",
          .bound = [bytes] { return std::vector<BoundData>{{0, 0, true, bytes}}; },
      },
  };
}

// World positions around the light frame's centre, each in one of the four cascades' boxes.
std::vector<float> shadow_samples(size_t n, int floats_per_sample, bool with_normal) {
  const LightFrame light;
  std::vector<float> in;
  uint32_t state = 12345;
  auto next = [&] {
    state = state * 1664525u + 1013904223u;
    return double(state >> 8) / double(1u << 24);
  };
  for (size_t i = 0; i < n; ++i) {
    const int cascade = int(i % 4);
    const glm::dvec3 w = light.world_of(cascade, next(), next(), next());
    for (int c = 0; c < 3; ++c) in.push_back(float(w[c]));
    if (with_normal) {
      glm::dvec3 nrm(next() - 0.5, next() - 0.5, next() - 0.5);
      nrm = glm::normalize(nrm);
      for (int c = 0; c < 3; ++c) in.push_back(float(nrm[c]));
    }
    in.push_back(float(cascade));
    EXPECT_EQ(in.size(), (i + 1) * size_t(floats_per_sample));
  }
  return in;
}

// shadow_offset_position: world_pos + world_normal * (shadow_normal_offset *
// cascade_texel_world_size[cascade]), a vec4 of GlobalUBO indexed by the sample's cascade.
TEST_F(Derive, AnIndexedReadOfGlobalUboHoldsTheExactValueAndTheGpuValues) {
  const FunctionUnderTest f = shadow_function("shadow_offset_position", {{"vec3", "world_pos"}, {"vec3", "world_normal"}},
                                              "world_pos, world_normal");
  const derive::Program p = derived(f);
  ASSERT_TRUE(p.derivable()) << p.not_derivable();
  const GlobalUniformData g = shadow_global(4, LightFrame());
  const std::vector<float> in = shadow_samples(kSamples, 7, true);
  const Checked c = check_sets("shadow_offset_position", p, f, in, [&](const float* x, long double* o) {
    const int cascade = int(x[6]);
    const long double k = (long double)g.shadow_normal_offset * (long double)g.cascade_texel_world_size[cascade];
    for (int i = 0; i < 3; ++i) o[i] = (long double)x[i] + (long double)x[3 + i] * k;
  });
  EXPECT_EQ(c.values, kSamples * 3);
  EXPECT_EQ(c.unsound + c.gpu_outside + c.underived, 0u);
  // A cascade past the four of the array: not derivable for that sample, with the index.
  const float outside[7] = {1, 2, 3, 0, 0, 1, 4};
  Interval out[3];
  EXPECT_EQ(p.evaluate(outside, out).value_or(""),
            "not derivable: an index 4 out of range (4 elements) in a read of global (set 0, binding 0)");
  // Without the uploaded bytes the same kernel is not derivable, and says which buffer it
  // reads and where.
  const derive::Program bare = derived(f, compiler(), false);
  EXPECT_EQ(bare.not_derivable(), "not derivable: a read of global (set 0, binding 0), for which no uploaded data "
                                  "was given in shadow_offset_position (common/shadow.glsl:196)");
}

// ---- Loops over the library's buffers ------------------------------------------------------

// shadow_distance_fade (early returns, merged into one exit) and select_cascade (a loop over
// the cascade splits with a break) read GlobalUBO: derived from the bytes the suite uploads,
// their sets hold the port's value and lavapipe's on the suite's own domains (with the runs of
// floats at every split and band edge), for every registered variant.
TEST_F(Derive, LoopsAndEarlyReturnsOverGlobalUboHoldThePortsValueAndTheGpuValues) {
  for (const char* id : {"shadow_distance_fade", "shadow_distance_fade_hard_cut", "shadow_distance_fade_negative_width",
                         "select_cascade_1_cascade", "select_cascade_2_cascades", "select_cascade_3_cascades",
                         "select_cascade_4_cascades", "select_cascade_count_0_as_1", "select_cascade_count_7_as_4"}) {
    SCOPED_TRACE(id);
    const FunctionUnderTest& f = function(id);
    const derive::Program p = derived(f);
    ASSERT_TRUE(p.derivable()) << p.not_derivable();
    const std::vector<float> in = spread_samples(f, kSamples);
    const Checked c = check_sets(id, p, f, in, [&](const float* x, long double* o) {
      ValueScalar v[2];
      f.kernel().values(x, v);
      for (int k = 0; k < f.output_width(); ++k) o[k] = v[k];
    });
    EXPECT_EQ(c.values, kSamples * size_t(f.output_width()));
    EXPECT_EQ(c.unsound + c.gpu_outside + c.underived, 0u);
  }
}

// ---- Matrices -------------------------------------------------------------------------------

// shadow_project and shadow_project_direction: GlobalUBO's cascade_view_proj[cascade] (a mat4
// of an array, column-major at MatrixStride 16) times vec4(p, 1) or vec4(d, 0), then the
// clip-to-UV scale. Matrix x vector is "as sum_j M_ij v_j" (precision.md): the derived sets
// hold the exact value of the same float matrix and lavapipe's.
TEST_F(Derive, MatrixProductsOfGlobalUboHoldTheExactValueAndTheGpuValues) {
  const GlobalUniformData g = shadow_global(4, LightFrame());
  for (const bool direction : {false, true}) {
    const std::string name = direction ? "shadow_project_direction" : "shadow_project";
    SCOPED_TRACE(name);
    const FunctionUnderTest f = shadow_function(name, {{"vec3", direction ? "world_dir" : "world_pos"}},
                                                direction ? "world_dir" : "world_pos");
    const derive::Program p = derived(f);
    ASSERT_TRUE(p.derivable()) << p.not_derivable();
    const std::vector<float> in = shadow_samples(kSamples, 4, false);
    const Checked c = check_sets(name, p, f, in, [&](const float* x, long double* o) {
      const glm::mat4& m = g.cascade_view_proj[int(x[3])];
      const long double w = direction ? 0 : 1;
      long double clip[3];
      for (int i = 0; i < 3; ++i)
        clip[i] = (long double)m[0][i] * x[0] + (long double)m[1][i] * x[1] + (long double)m[2][i] * x[2] +
                  (long double)m[3][i] * w;
      const long double offset = direction ? 0 : 0.5L;
      o[0] = clip[0] * 0.5L + offset;
      o[1] = clip[1] * 0.5L + offset;
      o[2] = clip[2];
    });
    EXPECT_EQ(c.values, kSamples * 3);
    EXPECT_EQ(c.unsound + c.gpu_outside + c.underived, 0u);
  }
}

// The matrix instructions on a scratch function: M * v, v * M, M * M, M * s, transpose and a
// column of a constructed matrix, against the same products in long double. Each output is
// one component of one of them.
TEST_F(Derive, EveryMatrixInstructionHoldsTheExactValue) {
  ScratchLibrary lib;
  const derive::Program p = derived_from(lib, "common/derive_matrix.glsl",
                                         "float matrices(float a, float b, float c, float d) {\n"
                                         "    mat2 m = mat2(a, b, c, d);\n"          // columns (a, b), (c, d)
                                         "    vec2 v = vec2(d, a);\n"
                                         "    vec2 mv = m * v;\n"
                                         "    vec2 vm = v * m;\n"
                                         "    mat2 mm = m * transpose(m);\n"
                                         "    mat2 ms = m * b;\n"
                                         "    return mv.x + 2.0 * vm.y + 4.0 * mm[1][0] + 8.0 * ms[1][1];\n"
                                         "}\n",
                                         "matrices", 4);
  ASSERT_TRUE(p.derivable()) << p.not_derivable();
  uint32_t state = 7;
  size_t outside = 0, unconstrained = 0;
  for (int i = 0; i < 2000; ++i) {
    float x[4];
    for (float& v : x) {
      state = state * 1664525u + 1013904223u;
      v = float(int32_t(state) >> 8) / float(1 << 20);
    }
    Interval out;
    ASSERT_FALSE(p.evaluate(x, &out));
    const long double a = x[0], b = x[1], c = x[2], d = x[3];
    const long double mv_x = a * d + c * a;       // row 0 of m times v
    const long double vm_y = d * c + a * d;       // v times column 1
    const long double mm_10 = a * b + c * d;      // (m * m^T)[1][0]: row 0 of m times column 1 of m^T, row 1 of m
    const long double ms_11 = d * b;
    const long double exact = mv_x + 2 * vm_y + 4 * mm_10 + 8 * ms_11;
    const AllowedFloats s = allowed_floats(out);
    unconstrained += s.any;
    outside += !(s.any || ((long double)s.first <= exact && exact <= (long double)s.last));
  }
  EXPECT_EQ(outside, 0u);
  EXPECT_EQ(unconstrained, 0u);
}

// ---- The lowering ---------------------------------------------------------------------------

bool same_bits(const Interval& a, const Interval& b) {
  auto bits = [](double x) { return std::bit_cast<uint64_t>(x); };
  return bits(a.v) == bits(b.v) && bits(a.lo) == bits(b.lo) && bits(a.hi) == bits(b.hi) &&
         bits(a.mag) == bits(b.mag) && bits(a.gmag) == bits(b.gmag) && bits(a.pk) == bits(b.pk) && a.ops == b.ops && a.terms == b.terms &&
         a.nan == b.nan && a.nonneg == b.nonneg;
}

// The BRDF kernels have no control flow that depends on a sample: they are lowered once to
// register operations, which run on IntervalLanes. Their sets (one sample at a time and in a
// batch, whose lanes that leave the mirrored path take the scalar operations) are the walk's,
// every field bit for bit, over 4096 samples of each domain plus its edges (0, 1, roughness 0,
// where lanes go slow).
TEST_F(Derive, TheLoweredProgramGivesTheWalksSetsBitForBit) {
  for (const char* id : {"D_GGX", "V_SmithGGX", "F_Schlick", "Fd_Lambert"}) {
    SCOPED_TRACE(id);
    const FunctionUnderTest& f = function(id);
    const derive::Program p = derived(f);
    ASSERT_TRUE(p.derivable()) << p.not_derivable();
    EXPECT_TRUE(p.lowered()) << p.not_lowered();
    EXPECT_TRUE(p.on_lanes());
    const int win = f.input_width(), nout = f.output_width();
    std::vector<float> in = spread_samples(f, kSamples);
    for (const float edge : {0.0f, 1.0f, 0x1p-126f, 0x1p-149f, 0.5f})
      for (int k = 0; k < win; ++k) in[size_t(k) + size_t(win) * size_t(edge == 0.0f ? 3 : edge == 1.0f ? 9 : 17)] = edge;
    const size_t n = in.size() / size_t(win);
    std::vector<Interval> batch(n * size_t(nout));
    std::vector<std::string> why(n);
    EXPECT_EQ(p.evaluate(in.data(), n, batch.data(), why.data()), 0u);
    size_t differ = 0;
    for (size_t i = 0; i < n; ++i) {
      Interval walked[4], one[4];
      ASSERT_FALSE(p.evaluate_walked(&in[i * size_t(win)], walked));
      ASSERT_FALSE(p.evaluate(&in[i * size_t(win)], one));
      EXPECT_TRUE(why[i].empty()) << why[i];
      for (int c = 0; c < nout; ++c) {
        const bool same = same_bits(walked[c], one[c]) && same_bits(walked[c], batch[i * size_t(nout) + size_t(c)]);
        if (!same && ++differ <= 5)
          ADD_FAILURE() << id << " sample " << i << " component " << c << ": walked [" << walked[c].lo << ", "
                        << walked[c].hi << "] ops " << walked[c].ops << ", lowered [" << one[c].lo << ", " << one[c].hi
                        << "] ops " << one[c].ops << ", batch [" << batch[i * size_t(nout) + size_t(c)].lo << ", "
                        << batch[i * size_t(nout) + size_t(c)].hi << "]";
      }
    }
    EXPECT_EQ(differ, 0u);
  }
}

// What the lowering leaves to the walk: a sample's value that decides a branch, or an index
// (the cascade of shadow_project is a float input converted to int). Those keep the walk and
// its reasons; a loop with a static count is unrolled into the registers.
TEST_F(Derive, TheLoweringLeavesSampleDependentControlFlowToTheWalk) {
  const FunctionUnderTest f = shadow_function("shadow_project", {{"vec3", "world_pos"}}, "world_pos");
  const derive::Program p = derived(f);
  ASSERT_TRUE(p.derivable()) << p.not_derivable();
  EXPECT_FALSE(p.lowered());
  EXPECT_NE(p.not_lowered().find("not a float"), std::string::npos) << p.not_lowered();
  ScratchLibrary lib;
  const derive::Program loop = repeat4(lib);
  ASSERT_TRUE(loop.lowered()) << loop.not_lowered();
  for (const float x : {0.1f, 3.0f, -7.25f}) {
    Interval a, b;
    ASSERT_FALSE(loop.evaluate(&x, &a));
    ASSERT_FALSE(loop.evaluate_walked(&x, &b));
    EXPECT_TRUE(same_bits(a, b)) << x;
  }
  ScratchLibrary lib2;
  const derive::Program branchy = derived_from(lib2, "common/derive_branch.glsl",
                                               "float branchy(float x) {\n"
                                               "    return x > 0.5 ? x * 2.0 : 1.0 - x;\n"
                                               "}\n",
                                               "branchy", 1);
  ASSERT_TRUE(branchy.derivable()) << branchy.not_derivable();
  EXPECT_FALSE(branchy.lowered());
}

}  // namespace
}  // namespace sc::testing
