// IntervalLanes (reference/numerics/interval_lanes.h) against the scalar Interval it mirrors. Every lane
// it does not hand back as slow must hold the scalar Interval's fields bit for bit, on every
// sample of the BRDF domains and on inputs chosen to leave the fast path (zeros, denormals,
// infinities, NaN, negatives, huge values); and the judge on lanes (judge_lanes) must reach
// the same judgement as the judge on the scalar (judge_with) for the same GPU values. At
// every lanes level this CPU runs (reference/numerics/lanes_level.h: 2, 4 and 8 lanes), so
// that a judgement does not depend on the machine that made it.
#include <gtest/gtest.h>

#include <bit>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "harness/judge/judge.h"
#include "harness/judge/judge_lanes.h"
#include "harness/registry/registry.h"
#include "harness/run/result_wire.h"
#include "reference/common/brdf.h"
#include "reference/common/normal.h"
#include "reference/rt/pt_sampling.h"
#include "reference/numerics/interval_lanes.h"

namespace sc {
namespace {

// fn(level tag) at each lanes level this CPU runs, lowest first, with the judges set to it.
template <class Fn>
void at_each_level(Fn fn) {
  ASSERT_GE(lanes::cpu_level(), lanes::kBaseLevel);
  for (int level = lanes::kBaseLevel; level <= lanes::cpu_level(); ++level) {
    SCOPED_TRACE(std::string("lanes ") + lanes::level_name(level));
    const int was = lanes::set_level(level);
    EXPECT_EQ(lanes::level(), level);
    lanes::with_level(level, fn);
    lanes::set_level(was);
  }
}

uint64_t dbits(double x) { return std::bit_cast<uint64_t>(x); }
bool same_double(double a, double b) { return dbits(a) == dbits(b) || (std::isnan(a) && std::isnan(b)); }

// Every field bit for bit (a NaN as any NaN).
std::string mismatch(const Interval& s, const Interval& l) {
  std::string out;
  auto field = [&](const char* name, double a, double b) {
    if (same_double(a, b)) return;
    char line[160];
    std::snprintf(line, sizeof line, " %s: scalar %a, lanes %a;", name, a, b);
    out += line;
  };
  field("v", s.v, l.v);
  field("lo", s.lo, l.lo);
  field("hi", s.hi, l.hi);
  field("mag", s.mag, l.mag);
  field("gmag", s.gmag, l.gmag);
  field("pk", s.pk, l.pk);
  if (s.ops != l.ops || s.terms != l.terms) out += " ops/terms differ;";
  if (s.nan != l.nan) out += " nan differs;";
  if (s.nonneg != l.nonneg) out += " nonneg differs;";
  return out;
}

std::string hex_inputs(const float* x, int n) {
  std::string s;
  for (int i = 0; i < n; ++i) s += (i ? ", " : "") + hex(x[i]);
  return s;
}

struct Coverage {
  size_t compared = 0, slow = 0, failures = 0;
};

// Evaluates `n` samples of `in` (width floats each) L at a time on the lanes of `Level` and one
// at a time on the scalar Interval, and compares every lane that is not slow.
template <int Level, int... W, class F>
Coverage compare(const char* name, F f, const std::vector<float>& in) {
  constexpr int L = lanes::lane_count(Level);
  using IntervalLanes = typename lanes::At<Level>::type::IntervalLanes;
  static_assert(IntervalLanes::kLanes == L);
  constexpr int width = (W + ...);
  using Seq = std::make_index_sequence<sizeof...(W)>;
  using R = decltype(detail::call<Interval, W...>(f, in.data(), Seq{}));
  constexpr int nout = detail::result_width_of<Interval, R>();
  const size_t n = in.size() / width;
  Coverage c;
  for (size_t i = 0; i < n; i += L) {
    const float* x[L];
    for (int l = 0; l < L; ++l) x[l] = &in[std::min(i + l, n - 1) * width];
    IntervalLanes out[nout];
    detail::store(detail::LanesJudge<Level>::Calls::template call_lanes<W...>(f, x, Seq{}), out);
    for (int l = 0; l < L && i + l < n; ++l) {
      bool slow = false;
      for (int k = 0; k < nout; ++k) slow |= out[k].is_slow(l);
      if (slow) {
        ++c.slow;
        continue;
      }
      ++c.compared;
      Interval s[nout];
      detail::store(detail::call<Interval, W...>(f, x[l], Seq{}), s);
      for (int k = 0; k < nout; ++k) {
        // The open result, and the allowed floats of it closed.
        std::string m = mismatch(s[k], out[k].lane(l)) + mismatch(s[k].closed(), out[k].lane(l).closed());
        if (m.empty()) continue;
        if (++c.failures <= 8)
          ADD_FAILURE() << name << "(" << hex_inputs(x[l], width) << ") component " << k << ":" << m;
      }
    }
  }
  if (c.failures > 8) ADD_FAILURE() << name << ": " << c.failures - 8 << " more samples differ";
  return c;
}

std::vector<float> domain_inputs(const char* id) {
  const Domain d = Registry::global().find(id)->kernel().domain();
  std::vector<float> in(d.size() * size_t(d.width()));
  d.fill(0, d.size(), in);
  return in;
}

// Every combination of `width` values from a list that takes the slow paths of interval.h.
std::vector<float> edge_inputs(int width) {
  const float inf = std::numeric_limits<float>::infinity();
  const std::vector<float> v = {0.0f, -0.0f, 0x1p-149f, -0x1p-140f, 0x1p-126f, 0x1p-64f, 0.5f, 0.99999994f,
                                1.0f, 1.00000012f, 2.0f, 1e30f, inf, -1.0f, std::nanf("")};
  std::vector<float> out;
  size_t count = 1;
  for (int i = 0; i < width; ++i) count *= v.size();
  for (size_t k = 0; k < count; ++k)
    for (size_t j = k, i = 0; i < size_t(width); ++i, j /= v.size()) out.push_back(v[j % v.size()]);
  return out;
}

constexpr auto d_ggx = [](auto NdotH, auto r) { return ref::D_GGX(NdotH, r); };
constexpr auto v_smith = [](auto v, auto l, auto r) { return ref::V_SmithGGX(v, l, r); };
constexpr auto f_schlick = [](auto v, auto F0) { return ref::F_Schlick(v, F0); };
constexpr auto fd_lambert = [](auto c) { return ref::Fd_Lambert(c); };
constexpr auto decode = [](auto e) { return ref::decode_normal_r10g10b10a2(e); };
constexpr auto shading = [](auto N, auto t, auto rg, auto s) { return ref::get_shading_normal(N, t, rg, s); };
constexpr auto cosine = [](auto xi) { return ref::sample_cosine_hemisphere(xi); };
constexpr auto vndf = [](auto Ve, auto r, auto xi) { return ref::sample_ggx_vndf(Ve, r, xi); };
constexpr auto vndf_pdf = [](auto h, auto v, auto vh, auto r) { return ref::pdf_ggx_vndf(h, v, vh, r); };
constexpr auto mis = [](auto a, auto b) { return ref::mis_power_heuristic(a, b); };
// sin and cos of a float input, and of computed arguments: a product (one rounding, a set of
// two floats) and a sum and a difference (sets across the extrema and the domain's ends).
constexpr auto trig_point = [](auto x) {
  using T = decltype(x);
  return glm::vec<2, T, glm::defaultp>(math::sin(x), math::cos(x));
};
constexpr auto trig_computed = [](auto x, auto y) {
  using T = decltype(x);
  return glm::vec<4, T, glm::defaultp>(math::sin(x * y), math::cos(x * y), math::sin(x + y), math::cos(x - y));
};

// On a domain nearly every sample must take the lanes: a lanes type that marked everything
// slow would pass the comparison without comparing anything.
void expect_mostly_lanes(const char* name, const Coverage& c, double at_least = 0.95) {
  const double share = double(c.compared) / double(c.compared + c.slow);
  std::printf("%s: %zu samples compared, %zu slow (%.2f%% on lanes)\n", name, c.compared, c.slow, 100 * share);
  EXPECT_GT(share, at_least) << name;
}

// Runs of `run` consecutive samples of a domain, one run starting in every `every` (a prime:
// a multiple of a factor's radix would hold that factor still, on its edge values): the lanes
// see neighbours as the judge does (the last factor varies fastest), at a fraction of the cost
// of the scalar evaluation of every sample.
std::vector<float> domain_runs(const char* id, size_t run, size_t every) {
  const Domain d = Registry::global().find(id)->kernel().domain();
  const size_t w = size_t(d.width());
  std::vector<float> in, chunk(run * w);
  for (size_t first = 0; first + run <= d.size(); first += every) {
    d.fill(first, run, chunk);
    in.insert(in.end(), chunk.begin(), chunk.end());
  }
  return in;
}

// Inputs that leave the fast path in the ports with guards: `runs` random choices of the edge
// values of edge_inputs for every component but the last, which takes each edge value in turn
// (as a domain's last factor does: lanes that disagree on a guard), then the same with each
// last value 8 times over (lanes that agree, at every level, so that some compare).
std::vector<float> edge_runs(int width, size_t runs, uint32_t seed) {
  const std::vector<float> v = edge_inputs(1);
  std::mt19937 rng(seed);
  std::vector<float> out;
  for (const int repeat : {1, 8})
    for (size_t r = 0; r < runs; ++r) {
      std::vector<float> prefix(size_t(width - 1));
      for (float& x : prefix) x = v[rng() % v.size()];
      for (float last : v)
        for (int k = 0; k < repeat; ++k) {
          out.insert(out.end(), prefix.begin(), prefix.end());
          out.push_back(last);
        }
    }
  return out;
}

// Arguments of sin and cos at the rule's edges: zeros, denormals (flushed or not), the floats
// either side of pi/4 and 3 pi/4 (where libm's reduction changes), of pi/2 (the extrema) and of
// pi (the domain's end: the float below is inside, the float nearest pi above), large
// arguments, infinities and NaN, with both signs.
std::vector<float> trig_arguments() {
  std::vector<float> v;
  for (float x : {0.0f, 0x1p-149f, 0x1p-140f, 0x1p-127f, 0x1p-126f, 0x1p-30f, 0.25f, 0.5f, 0.78539813f, 0.78539819f,
                  1.0f, 1.5707963f, 1.57079637f, 2.0f, 2.3561945f, 2.35619473f, 3.0f, 3.14159250f, 3.14159274f,
                  4.0f, 10.0f, 1e4f, 0x1p24f, 1e30f, std::numeric_limits<float>::infinity(), std::nanf("")}) {
    v.push_back(x);
    v.push_back(-x);
  }
  return v;
}
std::vector<float> trig_pairs() {
  const std::vector<float> v = trig_arguments();
  std::vector<float> out;
  for (float x : v)
    for (float y : v) out.insert(out.end(), {x, y});
  // Sums and products across the extrema and the domain's ends from ordinary inputs too.
  for (int i = -512; i <= 512; ++i) out.insert(out.end(), {float(i) / 163.0f, 0.5f + float(i & 7) / 1024.0f});
  return out;
}

TEST(IntervalLanes, EqualsTheScalarIntervalOnTheDomainsJudgedOnLanes) {
  at_each_level([](auto level) {
    constexpr int V = decltype(level)::value;
    expect_mostly_lanes("D_GGX", compare<V, 1, 1>("D_GGX", d_ggx, domain_inputs("D_GGX")));
    expect_mostly_lanes("V_SmithGGX", compare<V, 1, 1, 1>("V_SmithGGX", v_smith, domain_inputs("V_SmithGGX")));
    expect_mostly_lanes("F_Schlick", compare<V, 1, 3>("F_Schlick", f_schlick, domain_inputs("F_Schlick")));
    expect_mostly_lanes("Fd_Lambert", compare<V, 3>("Fd_Lambert", fd_lambert, domain_inputs("Fd_Lambert")));
    expect_mostly_lanes("decode_normal_r10g10b10a2", compare<V, 4>("decode_normal_r10g10b10a2", decode,
                                                                     domain_inputs("decode_normal_r10g10b10a2")));
    expect_mostly_lanes("sample_cosine_hemisphere", compare<V, 2>("sample_cosine_hemisphere", cosine,
                                                                   domain_runs("sample_cosine_hemisphere", 64, 509)));
    expect_mostly_lanes("mis_power_heuristic",
                        compare<V, 1, 1>("mis_power_heuristic", mis, domain_runs("mis_power_heuristic", 64, 257)));
    // Shares below 95%, each for a reason of its domain, which keeps every row holding a special
    // value (measured on this CPU: pdf_ggx_vndf 85% at every level, sample_ggx_vndf 53%, 49%,
    // 41% at v2, v3, v4, get_shading_normal 49%): roughness 2^-149 and 2^-126 (alpha
    // underflows); sample_ggx_vndf's xi.y at 2^-149, 2^-126, 2^-24 and near 1 puts phi
    // around the float beyond pi, outside sin's domain (anything, which the scalar reaches by
    // its slow paths: infinite bounds), xi.x at 0 and 2^-149 takes sqrt of 0, and the sqrt of
    // 1 - t1^2 - t2^2 reaches 0 near the rim; get_shading_normal's normal_scale, the last
    // factor, is 0 in a lane of four, where xy * normal_scale is a closed zero there and not in
    // its neighbours (`ops` is shared).
    expect_mostly_lanes("pdf_ggx_vndf", compare<V, 1, 1, 1, 1>("pdf_ggx_vndf", vndf_pdf, domain_inputs("pdf_ggx_vndf")),
                        0.80);
    expect_mostly_lanes("sample_ggx_vndf",
                        compare<V, 3, 1, 2>("sample_ggx_vndf", vndf, domain_runs("sample_ggx_vndf", 64, 509)), 0.35);
    expect_mostly_lanes("get_shading_normal",
                        compare<V, 3, 4, 2, 1>("get_shading_normal", shading, domain_runs("get_shading_normal", 64, 509)),
                        0.40);
  });
}

TEST(IntervalLanes, SinAndCosEqualTheScalarIntervalAtTheRulesEdges) {
  at_each_level([](auto level) {
    constexpr int V = decltype(level)::value;
    const Coverage p = compare<V, 1>("sin, cos", trig_point, trig_arguments());
    const Coverage c = compare<V, 1, 1>("sin, cos of x * y, x + y, x - y", trig_computed, trig_pairs());
    // A float input stays on the lanes, outside the domain (anything) too; computed arguments
    // also hand lanes back (denormal or overflowing products, results within a float of 0).
    EXPECT_EQ(p.compared, trig_arguments().size());
    EXPECT_GT(c.compared, 0u);
    EXPECT_GT(c.slow, 0u);
  });
}

// The allowed sets of sin and cos on lanes hold every float within 2^-11 of the exact value
// (precision.md) for float arguments inside [-pi, pi], and anything outside: the scalar rule,
// which the lanes equal (above), is held to it in test_interval_builtins.cpp; here the lanes'
// own results, over a dense sweep of the domain and its edges.
TEST(IntervalLanes, SinAndCosHoldWhatTheRuleAllows) {
  at_each_level([](auto level) {
    constexpr int V = decltype(level)::value;
    using IntervalLanes = typename decltype(level)::IntervalLanes;
    constexpr int L = IntervalLanes::kLanes;
    std::vector<float> xs;
    for (int i = -40000; i <= 40000; ++i) xs.push_back(float(i) * (3.1415925f / 40000));
    for (float x : trig_arguments()) xs.push_back(x);
    while (xs.size() % L) xs.push_back(0.0f);
    size_t checked = 0, anything = 0;
    for (size_t i = 0; i < xs.size(); i += L) {
      const float* x[L];
      for (int l = 0; l < L; ++l) x[l] = &xs[i + size_t(l)];
      IntervalLanes out[2];  // sin, cos
      detail::store(detail::LanesJudge<V>::Calls::template call_lanes<1>(trig_point, x, std::make_index_sequence<1>{}),
                    out);
      for (int l = 0; l < L; ++l) {
        const float a = xs[i + size_t(l)];
        if (out[0].is_slow(l) || out[1].is_slow(l)) continue;
        const bool inside = std::fabs((long double)a) <= 3.14159265358979323846L;
        for (const auto& [set, exact] : {std::pair{out[0].lane(l), std::sin((long double)a)},
                                         std::pair{out[1].lane(l), std::cos((long double)a)}}) {
          const AllowedFloats allowed = allowed_floats(set);
          if (!inside) {
            EXPECT_TRUE(allowed.any) << hex(a);
            ++anything;
            continue;
          }
          ++checked;
          // The floats just inside 2^-11 either side of the exact value are allowed.
          const float lo = float_up(double(exact - 0x1p-11L)), hi = float_down(double(exact + 0x1p-11L));
          EXPECT_LE(allowed.first, lo) << hex(a);
          EXPECT_GE(allowed.last, hi) << hex(a);
        }
      }
    }
    EXPECT_GT(checked, xs.size());
    EXPECT_GT(anything, 0u);
  });
}

TEST(IntervalLanes, EqualsTheScalarIntervalWhereInputsLeaveTheFastPath) {
  at_each_level([](auto level) {
    constexpr int V = decltype(level)::value;
    const Coverage d = compare<V, 1, 1>("D_GGX", d_ggx, edge_inputs(2));
    const Coverage v = compare<V, 1, 1, 1>("V_SmithGGX", v_smith, edge_inputs(3));
    const Coverage f = compare<V, 1, 3>("F_Schlick", f_schlick, edge_inputs(4));
    const Coverage c = compare<V, 3>("Fd_Lambert", fd_lambert, edge_inputs(3));
    const Coverage e = compare<V, 4>("decode_normal_r10g10b10a2", decode, edge_inputs(4));
    // Both kinds occur: lanes that stay (compared) and lanes handed back (slow).
    const Coverage h = compare<V, 2>("sample_cosine_hemisphere", cosine, edge_inputs(2));
    const Coverage g = compare<V, 3, 1, 2>("sample_ggx_vndf", vndf, edge_runs(6, 3000, 11));
    const Coverage p = compare<V, 1, 1, 1, 1>("pdf_ggx_vndf", vndf_pdf, edge_inputs(4));
    const Coverage m = compare<V, 1, 1>("mis_power_heuristic", mis, edge_inputs(2));
    const Coverage n = compare<V, 3, 4, 2, 1>("get_shading_normal", shading, edge_runs(10, 3000, 12));
    for (const Coverage& k : {d, v, f, c, e, h, g, p, m, n}) {
      EXPECT_GT(k.compared, 0u);
      EXPECT_GT(k.slow, 0u);
    }
  });
}

// GPU values a few ULP around the reference for every sample of `f`'s first n, some far off
// and some NaN: judges see exact, inexact, failing and non-finite values.
std::vector<float> gpu_values_around(const FunctionUnderTest& f, const std::vector<float>& in, size_t n) {
  const int width = f.input_width(), nout = f.output_width();
  std::mt19937 rng(7);
  std::vector<float> gpu(n * size_t(nout));
  std::vector<Real> value(static_cast<size_t>(nout));
  for (size_t i = 0; i < n; ++i) {
    f.kernel().values(&in[i * size_t(width)], value.data());
    for (int c = 0; c < nout; ++c) {
      const uint32_t r = rng();
      float g = nearest_float(double(value[size_t(c)]));
      if (r % 1000 == 0) g = std::nanf("");
      else if (r % 1000 == 1) g = g * 1.5f + 1.0f;
      else if (std::isfinite(g)) g = std::bit_cast<float>(std::bit_cast<uint32_t>(g) + (r >> 8) % 9 - 4);
      gpu[i * size_t(nout) + size_t(c)] = g;
    }
  }
  return gpu;
}

// The counters of two judgements of the same values.
void expect_equal_counts(const Judgement& a, const Judgement& b) {
  EXPECT_EQ(a.values, b.values);
  EXPECT_EQ(a.failed, b.failed);
  EXPECT_EQ(a.failed_nonfinite, b.failed_nonfinite);
  EXPECT_EQ(a.unconstrained, b.unconstrained);
  EXPECT_EQ(a.width_values, b.width_values);
}

// Two judgements of the same values, field by field.
void expect_equal_judgements(const Judgement& a, const Judgement& b) {
  expect_equal_counts(a, b);
  for (const auto& [x, y] : {std::pair{&a.stats, &b.stats}, {&a.width, &b.width}, {&a.usage, &b.usage}}) {
    EXPECT_EQ(x->count(), y->count());
    EXPECT_EQ(x->max_ulp(), y->max_ulp());
    EXPECT_EQ(x->percentile(0.5), y->percentile(0.5));
    EXPECT_EQ(x->percentile(0.99), y->percentile(0.99));
    EXPECT_EQ(x->mean_ulp(), y->mean_ulp());
  }
  for (const auto& [x, y] : {std::pair{&a.worst, &b.worst}, {&a.closest, &b.closest}, {&a.largest, &b.largest}}) {
    ASSERT_EQ(x->size(), y->size());
    for (size_t k = 0; k < x->size(); ++k) {
      EXPECT_EQ((*x)[k].sample, (*y)[k].sample);
      EXPECT_EQ((*x)[k].component, (*y)[k].component);
      EXPECT_EQ((*x)[k].allowed.first, (*y)[k].allowed.first);
      EXPECT_EQ((*x)[k].allowed.last, (*y)[k].allowed.last);
    }
  }
}

// The same judgement, field by field, from judge_lanes (the registered judge of the BRDF
// functions) and judge_with (the scalar) for GPU values a few ULP around the reference, some
// far off and some NaN.
void expect_same_judgement(const char* id, const JudgeFn& scalar) {
  const FunctionUnderTest& f = *Registry::global().find(id);
  const GeneratedKernel& k = f.kernel();
  const Domain d = k.domain();
  const int width = d.width();
  for (const size_t first : {size_t(0), d.size() / 3, d.size() - (1 << 15)}) {
    const size_t n = 1 << 15;
    std::vector<float> in(n * size_t(width));
    d.fill(first, n, in);
    const std::vector<float> gpu = gpu_values_around(f, in, n);
    Judgement a, b;
    k.judge(in.data(), gpu.data(), first, n, a);
    scalar(in.data(), gpu.data(), first, n, b);
    SCOPED_TRACE(std::string(id) + " from sample " + std::to_string(first));
    expect_equal_judgements(a, b);
    EXPECT_GT(a.failed, 0u);  // the far-off and NaN values fail: the verdicts were exercised
  }
}

TEST(IntervalLanes, JudgeOnLanesReachesTheScalarJudgement) {
  at_each_level([](auto) {
    expect_same_judgement("D_GGX", judge_with<1, 1>(d_ggx));
    expect_same_judgement("V_SmithGGX", judge_with<1, 1, 1>(v_smith));
    expect_same_judgement("F_Schlick", judge_with<1, 3>(f_schlick));
    expect_same_judgement("Fd_Lambert", judge_with<3>(fd_lambert));
    expect_same_judgement("sample_cosine_hemisphere", judge_with<2>(cosine));
    expect_same_judgement("pdf_ggx_vndf", judge_with<1, 1, 1, 1>(vndf_pdf));
    expect_same_judgement("mis_power_heuristic", judge_with<1, 1>(mis));
    expect_same_judgement("get_shading_normal", judge_with<3, 4, 2, 1>(shading));
  });
}

// Two judgements identical in every statistic's buckets (as the worker process hands them to
// its parent, harness/run/result_wire.h) and in every field of every kept sample.
void expect_identical_judgements(const Judgement& a, const Judgement& b) {
  expect_equal_counts(a, b);
  EXPECT_TRUE(ErrorStatsWire::identical(a.stats, b.stats));
  EXPECT_TRUE(ErrorStatsWire::identical(a.width, b.width));
  EXPECT_TRUE(ErrorStatsWire::identical(a.usage, b.usage));
  for (const auto& [x, y] : {std::pair{&a.worst, &b.worst}, {&a.closest, &b.closest}, {&a.largest, &b.largest}}) {
    ASSERT_EQ(x->size(), y->size());
    for (size_t k = 0; k < x->size(); ++k) {
      const SampleFailure &p = (*x)[k], &q = (*y)[k];
      EXPECT_EQ(p.sample, q.sample);
      EXPECT_EQ(p.component, q.component);
      EXPECT_EQ(dbits(p.gpu), dbits(q.gpu));
      EXPECT_EQ(dbits(p.reference), dbits(q.reference));
      EXPECT_EQ(dbits(p.allowed.first), dbits(q.allowed.first));
      EXPECT_EQ(dbits(p.allowed.last), dbits(q.allowed.last));
      EXPECT_EQ(p.allowed.any, q.allowed.any);
      EXPECT_EQ(p.ulps_from_reference, q.ulps_from_reference);
      EXPECT_EQ(p.ulps_outside, q.ulps_outside);
      EXPECT_EQ(p.used_pct, q.used_pct);
    }
  }
}

// The registered judges of every function judged on lanes, at each level this CPU runs, on
// the same GPU values: identical judgements, and the same allowed set for every sample of
// the width subsample. A CPU with one level compares nothing, and says so.
TEST(LanesLevels, EveryLevelReachesTheSameJudgementBitForBit) {
  if (lanes::cpu_level() == lanes::kBaseLevel) GTEST_SKIP() << "this CPU runs one lanes level only";
  for (const char* id : {"D_GGX", "V_SmithGGX", "F_Schlick", "Fd_Lambert", "decode_normal_r10g10b10a2",
                         "sample_cosine_hemisphere", "pdf_ggx_vndf", "mis_power_heuristic", "get_shading_normal"}) {
    const FunctionUnderTest& f = *Registry::global().find(id);
    const GeneratedKernel& k = f.kernel();
    const Domain d = k.domain();
    const size_t first = d.size() / 5, n = 1 << 16;
    std::vector<float> in(n * size_t(d.width()));
    d.fill(first, n, in);
    const std::vector<float> gpu = gpu_values_around(f, in, n);
    Judgement base;
    std::vector<AllowedFloats> base_sets;
    at_each_level([&](auto level) {
      std::vector<AllowedFloats> sets;
      Judgement j;
      j.allowed_log = &sets;
      k.judge(in.data(), gpu.data(), first, n, j);
      j.allowed_log = nullptr;
      EXPECT_GT(j.failed, 0u) << id;
      EXPECT_EQ(sets.size(), n / Judgement::kWidthStride * size_t(f.output_width())) << id;
      if (decltype(level)::value == lanes::kBaseLevel) {
        base = std::move(j);
        base_sets = std::move(sets);
        return;
      }
      SCOPED_TRACE(std::string(id) + " against the baseline level's judgement");
      expect_identical_judgements(j, base);
      ASSERT_EQ(sets.size(), base_sets.size()) << id;
      size_t differ = 0;
      for (size_t k = 0; k < sets.size(); ++k)
        differ += sets[k].first != base_sets[k].first || sets[k].last != base_sets[k].last;
      EXPECT_EQ(differ, 0u) << id << ": allowed sets that differ from the baseline level's";
    });
  }
}

// SHADERCONF_LANES names a level, or nothing the judges then follow.
TEST(LanesLevels, TheEnvironmentVariableNamesALevel) {
  const char* was = std::getenv("SHADERCONF_LANES");
  const std::string saved = was ? was : "";
  for (const auto& [value, level] : std::vector<std::pair<const char*, int>>{
           {"v2", 2}, {"v3", 3}, {"v4", 4}, {"3", 3}, {"V4", 4}, {"", 0}, {"v5", 0}, {"avx512", 0}, {"v", 0}}) {
    setenv("SHADERCONF_LANES", value, 1);
    EXPECT_EQ(lanes::requested_level(), level) << value;
  }
  if (was) setenv("SHADERCONF_LANES", saved.c_str(), 1);
  else unsetenv("SHADERCONF_LANES");
  // A level above the CPU's is the CPU's: it would die of an illegal instruction.
  const int old = lanes::set_level(4);
  EXPECT_EQ(lanes::level(), lanes::cpu_level());
  lanes::set_level(old);
}

// The judges made ahead (FunctionUnderTest::prepare, prepare_strict: their tables built from
// the domain's inputs, as `shaderconf run` builds them for its first function) against the
// judges they were made from, on chunks at the start, middle and end of the domain: the same
// verdicts and statistics, bit for bit. Lanes (the BRDF functions, decode_normal), the scalar
// Interval (a depth camera) and the strict judges; with tables of the whole domain, and
// with tables stopped after three blocks (the device ready), so that the first chunk is
// judged across the tables' end and the others past it.
TEST(PreparedJudge, EqualsTheJudgeItWasMadeFrom) {
  for (const char* id : {"D_GGX", "V_SmithGGX", "F_Schlick", "linearize_depth_near_0_1_infinite",
                         "decode_normal_r10g10b10a2"}) {
    const FunctionUnderTest& f = *Registry::global().find(id);
    const GeneratedKernel& k = f.kernel();
    ASSERT_TRUE(k.prepare) << id;
    const Domain d = k.domain();
    const size_t all = d.size();
    std::vector<float> in(all * size_t(d.width()));
    d.fill(0, all, in);
    const std::vector<float> gpu = gpu_values_around(f, in, all);
    for (const int blocks : {-1, 3}) {
      int asked = 0;
      const std::function<bool()> more = [&] { return blocks < 0 || asked++ < blocks; };
      const JudgeFn prepared = k.prepare(in.data(), all, more);
      asked = 0;
      const JudgeFn prepared_strict = k.prepare_strict ? k.prepare_strict(in.data(), all, more) : JudgeFn{};
      ASSERT_TRUE(prepared) << id;
      ASSERT_EQ(bool(k.strict), bool(prepared_strict)) << id;
      for (const size_t first : {size_t(0), all / 3, all - (1 << 15)}) {
        const size_t n = 1 << 15;
        ASSERT_GT(n, 3 * kPrepareBlock);
        const float* x = &in[first * size_t(d.width())];
        const float* g = &gpu[first * size_t(f.output_width())];
        SCOPED_TRACE(std::string(id) + " from sample " + std::to_string(first) +
                     (blocks < 0 ? ", whole tables" : ", tables of 3 blocks"));
        Judgement a, b;
        k.judge(x, g, first, n, a);
        prepared(x, g, first, n, b);
        expect_equal_judgements(a, b);
        EXPECT_GT(a.failed, 0u);
        if (k.strict) {
          Judgement sa, sb;
          k.strict(x, g, first, n, sa);
          prepared_strict(x, g, first, n, sb);
          expect_equal_judgements(sa, sb);
          EXPECT_GT(sa.failed, 0u);
        }
      }
    }
  }
}

// Nothing is prepared when more() says no from the start (the device came first); tables stop
// at kMaxPreparedValues values, whatever more() says.
TEST(PreparedJudge, StopsWhenToldAndAtItsCap) {
  const GeneratedKernel& k = Registry::global().find("D_GGX")->kernel();
  const size_t n = kMaxPreparedValues + 3 * kPrepareBlock;
  std::vector<float> in(2 * n, 0.5f);
  EXPECT_FALSE(k.prepare(in.data(), n, [] { return false; }));
  int asked = 0;
  EXPECT_TRUE(k.prepare(in.data(), n, [&] {
    ++asked;
    return true;
  }));
  EXPECT_EQ(size_t(asked), kMaxPreparedValues / kPrepareBlock);
}

}  // namespace
}  // namespace sc
