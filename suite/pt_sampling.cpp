// glsl/rt/pt_sampling.glsl (the sampling maths of rt/pt_common.glsl) under test.
//
// pcg_hash and sobol_sample are integer maths (sobol_sample's float is float(bits >> 8) *
// 2^-24, exact by construction): they are judged bit for bit against the C++ port with an
// exact judge, every value's allowed set being the single expected float. pcg_hash's 32-bit
// input is assembled from two exact 16-bit halves and its output returned as two 16-bit
// halves, so that no bit pattern passes through a float (a NaN pattern could be quieted).
// The float functions go through the interval judge; where one of their guards may go either
// way (lensq > 0 in sample_ggx_vndf, VdotH <= 0, d > 0 in mis_power_heuristic, rand_val < p
// in russian_roulette) the value is unconstrained (reference/numerics/branch.h). The sin and cos of
// the azimuths keep their arguments inside [-pi, pi], where precision.md bounds them
// (absolute 2^-11): that is why pt_sampling.glsl draws azimuths with the float below pi.
#include <cmath>
#include <cstring>
#include <memory>

#include "generated/blue_noise.h"
#include "generated/sobol_directions.h"
#include "harness/compile/compiler.h"
#include "harness/compile/glsl_source.h"
#include "harness/vulkan/host_image.h"
#include "harness/registry/declare.h"
#include "reference/rt/pt_sampling.h"
#include "suite/domains.h"

namespace sc {
namespace {

std::span<const uint32_t> sobol_table() { return generated::kSobolDirections; }

BoundData sobol_buffer() {
  BoundData b;
  b.set = 3;
  b.binding = 3;
  b.uniform = false;
  b.bytes.resize(sizeof generated::kSobolDirections);
  std::memcpy(b.bytes.data(), generated::kSobolDirections, b.bytes.size());
  return b;
}

Factor halves() {  // 1024 16-bit values: the edges, powers of two and neighbours, a spread
  std::vector<float> v = {0, 1, 2, 0x7fff, 0x8000, 0xfffe, 0xffff};
  for (int b = 1; b < 16; ++b) v.insert(v.end(), {float(1 << b) - 1, float(1 << b) + 1});
  for (uint32_t i = 0; v.size() < 1024; ++i) v.push_back(float((i * 40503u + 7u) & 0xffffu));
  return scalar_factor(v);
}

Factor sobol_indices() {  // 0 .. 8179 and large indices up to 2^24 - 1 (floats carry them exactly)
  std::vector<float> v;
  for (int i = 0; i < 8180; ++i) v.push_back(float(i));
  for (uint32_t big : {65535u, 65536u, 1u << 20, (1u << 20) + 1, 0x555555u, 0xaaaaaau, (1u << 23) - 1,
                       1u << 23, (1u << 24) - 2, (1u << 24) - 1, 12345678u, 9999999u})
    v.push_back(float(big));
  return scalar_factor(v);
}

Factor hemisphere_views() {  // 64 unit directions with z >= 0: the normal, grazing, in between
  Factor f{3, {0, 0, 1, 1, 0, 0, 0, 1, 0, 0.70710677f, 0, 0.70710677f}};
  for (const auto& p : domains::fibonacci_sphere(120))
    if (p.z > 0 && f.rows() < 64) f.values.insert(f.values.end(), {float(p.x), float(p.y), float(p.z)});
  return f;
}

Factor xi_grid() {  // 32 x 32 points of [0, 1]^2, edges included
  const auto a = unit_axis(32);
  Factor f{2, {}};
  for (float x : a)
    for (float y : a) f.values.insert(f.values.end(), {x, y});
  return f;
}

Factor pdf_values() {  // [0, 1e6]: the unit axis and reciprocals down to 1e-6
  std::vector<float> v;
  for (float x : unit_axis(512)) {
    v.push_back(x);
    v.push_back(x >= 1e-6f ? 1.0f / x : 1e6f * (1.0f + x));
  }
  return scalar_factor(v);
}

uint32_t to_uint(long double x) { return uint32_t(x); }
uint32_t to_uint(const Interval& x) { return uint32_t(x.v); }

auto cosine = [](auto xi) { return ref::sample_cosine_hemisphere(xi); };
auto cosine_pdf = [](auto c) { return ref::pdf_cosine_hemisphere(c); };
auto vndf = [](auto Ve, auto r, auto xi) { return ref::sample_ggx_vndf(Ve, r, xi); };
auto vndf_pdf = [](auto h, auto v, auto vh, auto r) { return ref::pdf_ggx_vndf(h, v, vh, r); };
auto roulette = [](auto t, auto b, auto r) { return ref::russian_roulette(t, to_uint(b), r); };
auto mis = [](auto a, auto b) { return ref::mis_power_heuristic(a, b); };

// dim 0..131 (128.. take the PCG fallback) x the sample indices of sobol_indices().
Domain sobol_domain() {
  std::vector<float> dims;
  for (int d = 0; d < 132; ++d) dims.push_back(float(d));
  return Domain({scalar_factor(dims), sobol_indices()});
}


SC_REGISTER_FUNCTION(declare<glm::vec2(float, float)>(
    {"v_hi", "v_lo"}, exactly([](const float* x, float* e) {
      const uint32_t h = ref::pcg_hash((uint32_t(x[0]) << 16) | uint32_t(x[1]));
      e[0] = float(h >> 16);
      e[1] = float(h & 0xffffu);
    }), {
    .function = "pcg_hash",
    .call = "sc_pcg_hash(v_hi, v_lo)",
    .preamble = "vec2 sc_pcg_hash(float hi, float lo) {\n"
                "    uint h = pcg_hash((uint(hi) << 16u) | uint(lo));\n"
                "    return vec2(float(h >> 16u), float(h & 0xffffu));\n}",
    .domain_note = "v = v_hi * 65536 + v_lo, 1024 x 1024 16-bit halves (edges, powers of two, a spread); "
                   "result as (high, low) 16-bit halves, compared bit for bit",
    .domain = [] { return Domain({halves(), halves()}); },
    .bound = [] { return std::vector<BoundData>{sobol_buffer()}; },
}));

SC_REGISTER_FUNCTION(declare<float(float, float)>(
    {"dim", "sample_index"}, exactly([](const float* x, float* e) {
      e[0] = ref::sobol_sample(sobol_table(), uint32_t(x[0]), uint32_t(x[1]));
    }), {
    .function = "sobol_sample",
    .call = "sobol_sample(uint(dim), uint(sample_index))",
    .domain_note = "dim 0..131 (128.. take the PCG fallback) x sample_index 0..8179 and 12 large indices; "
                   "compared bit for bit",
    .domain = sobol_domain,
    .bound = [] { return std::vector<BoundData>{sobol_buffer()}; },
}));

// sobol_bits on its own: all 32 bits, which sobol_sample keeps only the top 24 of (a change
// of the low 8, e.g. the XOR's starting value, is invisible through it and through rand_pt).
SC_REGISTER_FUNCTION(declare<glm::vec2(float, float)>(
    {"dim", "sample_index"}, exactly([](const float* x, float* e) {
      const uint32_t b = ref::sobol_bits(sobol_table(), uint32_t(x[0]), uint32_t(x[1]));
      e[0] = float(b >> 16);
      e[1] = float(b & 0xffffu);
    }), {
    .function = "sobol_bits",
    .call = "sc_sobol_bits(dim, sample_index)",
    .preamble = "vec2 sc_sobol_bits(float dim, float sample_index) {\n"
                "    uint b = sobol_bits(uint(dim), uint(sample_index));\n"
                "    return vec2(float(b >> 16u), float(b & 0xffffu));\n}",
    .domain_note = "dim 0..131 (128.. take the PCG fallback) x sample_index 0..8179 and 12 large indices; "
                   "result as (high, low) 16-bit halves, compared bit for bit",
    .domain = sobol_domain,
    .bound = [] { return std::vector<BoundData>{sobol_buffer()}; },
}));

SC_REGISTER_FUNCTION(declare<glm::vec3(glm::vec2)>(
    {"xi"}, cosine, {
    .function = "sample_cosine_hemisphere",
    .abs_floor = 1.0,  // unit-vector components / [0, 1] values: absolute error near 0
    .domain_note = "xi: 1024 x 1024 points of [0, 1]^2 (unit axes: edges, ramps to 0 and 1)",
    .domain = [] { return Domain({scalar_factor(unit_axis(1024)), scalar_factor(unit_axis(1024))}); },
    .bound = [] { return std::vector<BoundData>{sobol_buffer()}; },
}));

SC_REGISTER_FUNCTION(declare<float(float), by_intervals>(
    {"NdotL"}, cosine_pdf, {
    .function = "pdf_cosine_hemisphere",
    .domain_note = "NdotL: 2^20 uniform points of [0, 1] and the 4096 of unit_axis (edges, ramps)",
    .domain = [] {
      std::vector<float> v = uniform_axis(0.0f, 1.0f, 1 << 20);
      for (float x : unit_axis(4096)) v.push_back(x);
      return Domain({scalar_factor(v)});
    },
    .bound = [] { return std::vector<BoundData>{sobol_buffer()}; },
}));

SC_REGISTER_FUNCTION(declare<glm::vec3(glm::vec3, float, glm::vec2), by_intervals>(
    {"Ve", "roughness", "xi"}, vndf, {
    .function = "sample_ggx_vndf",
    .abs_floor = 1.0,  // unit-vector components / [0, 1] values: absolute error near 0
    .domain_note = "Ve: 64 upper-hemisphere directions (normal, grazing, spiral) x roughness: 16 of [0, 1] x "
                   "xi: 32 x 32 of [0, 1]^2",
    .domain = [] { return Domain({hemisphere_views(), scalar_factor(unit_axis(16)), xi_grid()}); },
    .bound = [] { return std::vector<BoundData>{sobol_buffer()}; },
}));

SC_REGISTER_FUNCTION(declare<float(float, float, float, float)>(
    {"NdotH", "NdotV", "VdotH", "roughness"}, vndf_pdf, {
    .function = "pdf_ggx_vndf",
    .domain_note = "NdotH x NdotV x VdotH x roughness, 32 points of [0, 1] each",
    .domain = [] {
      return Domain({scalar_factor(unit_axis(32)), scalar_factor(unit_axis(32)), scalar_factor(unit_axis(32)),
                     scalar_factor(unit_axis(32))});
    },
    .bound = [] { return std::vector<BoundData>{sobol_buffer()}; },
}));

SC_REGISTER_FUNCTION(declare<glm::vec2(glm::vec3, float, float), by_intervals>(
    {"throughput", "bounce", "rand_val"}, roulette, {
    .function = "russian_roulette",
    .call = "sc_russian_roulette(throughput, bounce, rand_val)",
    .preamble = "vec2 sc_russian_roulette(vec3 t, float bounce, float r) {\n"
                "    bool survive;\n"
                "    float p = russian_roulette(t, uint(bounce), r, survive);\n"
                "    return vec2(p, survive ? 1.0 : 0.0);\n}",
    .domain_note = "throughput: 256 rows of [0, 1]^3 x bounce {0, 1, 2, 7} x rand_val: 1024 of [0, 1] and the "
                   "clamp's bounds 0.05 and 0.95 (rand_val == p exactly: survive is false); "
                   "result (survival probability, survive)",
    .domain = [] {
      // rand_val equal to a clamped p decides `rand_val < p` exactly (false): a `<=` there
      // is a different estimator, which the 1024 values of [0, 1] alone never met.
      std::vector<float> rand_vals = unit_axis(1024);
      rand_vals.push_back(0.05f);
      rand_vals.push_back(0.95f);
      return Domain({domains::rows_of(scalar_factor(unit_axis(256)), 3, 31), scalar_factor({0, 1, 2, 7}),
                     scalar_factor(rand_vals)});
    },
    .bound = [] { return std::vector<BoundData>{sobol_buffer()}; },
}));

SC_REGISTER_FUNCTION(declare<float(float, float)>(
    {"pdf_a", "pdf_b"}, mis, {
    .function = "mis_power_heuristic",
    .domain_note = "pdf_a x pdf_b: 1024 x 1024 values of [0, 1e6] (unit axis and reciprocals)",
    .domain = [] { return Domain({pdf_values(), pdf_values()}); },
    .bound = [] { return std::vector<BoundData>{sobol_buffer()}; },
}));

// rand_pt in its renderer form (textures[] of bindings.glsl, texelFetch), with the bindless
// array sized kBindlessElements (by HIMALAYA_BINDLESS_CAPACITY, or fixed_descriptor_arrays for
// an unsized one) as on every device without descriptor indexing, and the generated texture
// in a real R32_SFLOAT image: 8 dimensions at each pixel of a 256 x 256 screen, frame seeds 0
// and 77. u + offset is one correctly rounded addition (either float neighbour of the exact
// sum), fract of a value in [0, 2) is exact: the result must be fract of one of the two, and
// so in [0, 1).
//
// The blue noise is element kBlueNoiseElement, not 0, and blue_noise_index comes from push
// constants (dynamically uniform, as the renderer's UBO index): every other element holds the
// same ranks shifted by a multiple of 16384 / kBindlessElements (mod 16384), a value different
// at every texel, so that a
// wrong index (-index, index * 2, a constant 0) reads another texel value and fails. With one
// element and index 0 every such slip read the right image.
constexpr uint32_t kBlueNoiseElement = 1;
static_assert(kBlueNoiseElement != 0 && kBlueNoiseElement * 2 < kBindlessElements,
              "index 0 hides -index; index * 2 must land on another bound image");

void rand_pt_scene(const SceneRun& run) {
  const auto spirv = run.compiler.compile(run.kernel(
      "rand_pt kernel",
       "layout(local_size_x = 256) in;\n"
       "layout(std430, set = 3, binding = 1) writeonly buffer Out { float r[]; };\n"
       "layout(push_constant) uniform P { uint count; uint frame_seed; uint blue_noise_index; } p;\n"
       "void main() {\n"
       "  uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * 256u;\n"
       "  if (i >= p.count) return;\n"
       "  uint dim = i % 8u, px = i / 8u;\n"
       "  r[i] = rand_pt(dim, 5u + dim, ivec2(int(px % 256u), int(px / 256u)), p.frame_seed, p.blue_noise_index);\n"
       "}\n"));
  std::vector<std::unique_ptr<HostImage>> images;
  std::vector<HostImageBinding> bound;
  for (uint32_t e = 0; e < kBindlessElements; ++e) {
    images.push_back(std::make_unique<HostImage>(run.ctx, VK_FORMAT_R32_SFLOAT, 128, 128, 4));
    const uint32_t shift = (e + kBindlessElements - kBlueNoiseElement) % kBindlessElements * (16384 / kBindlessElements);
    for (int i = 0; i < 128 * 128; ++i)
      images.back()->texels<float>()[size_t(i)] = (float((generated::kBlueNoiseRank[i] + shift) % 16384u) + 0.5f) / 16384.0f;
    bound.push_back({1, 0, images.back().get(), true, e});
  }
  const HostImage& noise = *images[kBlueNoiseElement];
  Buffer table = storage_buffer<uint32_t>(run.ctx, 128 * 32);
  std::copy(std::begin(generated::kSobolDirections), std::end(generated::kSobolDirections), table.as<uint32_t>().begin());
  const uint32_t count = 8 * 256 * 256;
  Buffer out = storage_buffer<float>(run.ctx, count);
  const auto fr = [](float x) { return x >= 1.0f ? x - 1.0f : x; };
  for (uint32_t frame_seed : {0u, 77u}) {
    const uint32_t push[3] = {count, frame_seed, kBlueNoiseElement};
    run_image_kernel(run.ctx, "rand_pt", spirv, {{3, &table, false, 3}, {1, &out, false, 3}}, bound, count,
                     push_bytes(push));
    for (uint32_t i = 0; i < count; ++i) {
      const uint32_t dim = i % 8, px = i / 8;
      const glm::ivec2 pixel{int(px % 256), int(px / 256)};
      const float u = ref::sobol_sample(sobol_table(), dim, 5 + dim);
      const glm::ivec2 t = ref::blue_noise_texel(dim, pixel, frame_seed);
      const double sum = double(u) + double(noise.texels<float>()[size_t(t.y * 128 + t.x)]);
      const float a = fr(float_down(sum)), b = fr(float_up(sum)), g = out.as<float>()[i];
      // The allowed set is {a, b}: two neighbours, or 0 and the float below 1 where the sum
      // rounds to either side of 1; as a range, the one the GPU matched (else the nearer to
      // the sum's fract).
      const float match = g == b ? b : a;
      const AllowedFloats allowed{match, match, false};
      const float in[4] = {float(dim), float(pixel.x), float(pixel.y), float(frame_seed)};
      run.into.record_sampling_width(uint64_t(frame_seed) * count + i, 0, in, 4, g, fr(float(sum)), allowed);
    }
  }
}

// A scene function: its own kernels; the signature names what each recorded value carries.
SC_REGISTER_FUNCTION(declare<float(float, float, float, float)>(
    {"dim", "pixel_x", "pixel_y", "frame_seed"}, scene_function(rand_pt_scene), {
    .function = "rand_pt",
    .includes = {"common/bindings.glsl"},
    .domain_note = "dimensions 0-7 (sample index 5 + dim) at every pixel of a 256 x 256 screen, frame seeds 0 and 77, "
                   "the blue-noise texture in a real R32_SFLOAT image read with texelFetch: exactly fract of either "
                   "float neighbour of sobol + noise",
    .defines = {{"HIMALAYA_BINDLESS_CAPACITY", std::to_string(kBindlessElements)}},
}));

}  // namespace
}  // namespace sc
