// ULP distance, ulp(x), the display histogram and the percentile statistics, on cases worked
// out by hand.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "harness/core/parallel.h"
#include "harness/judge/judge.h"
#include "harness/judge/stats.h"
#include "reference/numerics/ulp.h"

namespace sc {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
float bits(uint32_t u) { return std::bit_cast<float>(u); }

TEST(UlpDistance, SignedZerosAreEqual) {
  EXPECT_EQ(ordered_int(0.0f), 0);
  EXPECT_EQ(ordered_int(-0.0f), 0);
  EXPECT_EQ(ulp_distance(0.0f, -0.0f), 0u);
}

TEST(UlpDistance, NeighboursAreOneApart) {
  EXPECT_EQ(ulp_distance(1.0f, std::nextafter(1.0f, 2.0f)), 1u);
  EXPECT_EQ(ulp_distance(1.0f, std::nextafter(1.0f, 0.0f)), 1u);
  EXPECT_EQ(ulp_distance(-1.0f, std::nextafter(-1.0f, 0.0f)), 1u);
}

TEST(UlpDistance, AcrossZeroAndDenormals) {
  const float tiny = std::numeric_limits<float>::denorm_min();  // 0x00000001
  EXPECT_EQ(ulp_distance(tiny, -tiny), 2u);
  EXPECT_EQ(ulp_distance(tiny, 0.0f), 1u);
  // The largest denormal and the smallest normal are neighbours on the ordered line.
  EXPECT_EQ(ulp_distance(bits(0x007fffff), bits(0x00800000)), 1u);
  EXPECT_EQ(ulp_distance(-1.0f, 1.0f), 2u * 0x3f800000u);
}

TEST(UlpDistance, BinadeEdges) {
  EXPECT_EQ(ulp_distance(1.0f, 2.0f), 1u << 23);  // one binade = 2^23 floats
  EXPECT_EQ(ulp_distance(0.5f, 1.0f), 1u << 23);
  EXPECT_EQ(ulp_distance(std::numeric_limits<float>::max(), kInf), 1u);
}

TEST(UlpOf, GapAtTheExactValue) {
  EXPECT_EQ(ulp_of(1.5), 0x1p-23);
  EXPECT_EQ(ulp_of(1.0), 0x1p-24);  // at a power of two: the smaller gap, the one below
  EXPECT_EQ(ulp_of(-3.0), 0x1p-22);
  EXPECT_EQ(ulp_of(0.0), 0x1p-149);
  EXPECT_EQ(ulp_of(0x1p-130), 0x1p-149);  // denormal spacing
  EXPECT_EQ(ulp_of(0x1p-126), 0x1p-149);  // the gap below the smallest normal
  EXPECT_EQ(ulp_of(1.0 + 0x1p-30), 0x1p-23);
}

TEST(FloatRounding, DirectedToTheFloatLine) {
  EXPECT_EQ(float_down(1.0), 1.0f);
  EXPECT_EQ(float_up(1.0), 1.0f);
  EXPECT_EQ(float_down(1.0 + 0x1p-30), 1.0f);
  EXPECT_EQ(float_up(1.0 + 0x1p-30), 1.0f + 0x1p-23f);
  EXPECT_EQ(float_down(-1.0 - 0x1p-30), -1.0f - 0x1p-23f);
  EXPECT_EQ(float_up(1e39), kInf);
  EXPECT_EQ(float_down(1e39), std::numeric_limits<float>::max());
}

TEST(UlpHistogram, BinsAreZeroOneTwoThenPowersOfTwo) {
  EXPECT_EQ(UlpHistogram::bin_of(0), 0);
  EXPECT_EQ(UlpHistogram::bin_of(1), 1);
  EXPECT_EQ(UlpHistogram::bin_of(2), 2);
  EXPECT_EQ(UlpHistogram::bin_of(3), 3);
  EXPECT_EQ(UlpHistogram::bin_of(4), 3);
  EXPECT_EQ(UlpHistogram::bin_of(5), 4);
  EXPECT_EQ(UlpHistogram::bin_of(8), 4);
  EXPECT_EQ(UlpHistogram::bin_of(9), 5);
  EXPECT_EQ(UlpHistogram::bin_of(1u << 31), UlpHistogram::kFiniteBins - 2);
  EXPECT_EQ(UlpHistogram::bin_of(UINT64_MAX), UlpHistogram::kFiniteBins - 1);
  EXPECT_EQ(UlpHistogram::label(0), "0");
  EXPECT_EQ(UlpHistogram::label(2), "2");
  EXPECT_EQ(UlpHistogram::label(3), "3-4");
  EXPECT_EQ(UlpHistogram::label(4), "5-8");
  EXPECT_EQ(UlpHistogram::label(5), "9-16");
}

TEST(ErrorStats, CountsMaxMeanAndNearestRankPercentiles) {
  ErrorStats s;
  for (uint64_t d : {0, 0, 1, 2, 3, 100, 5000}) s.add_finite(d);
  s.add_nonfinite_mismatch();
  EXPECT_EQ(s.count(), 8u);
  EXPECT_EQ(s.nonfinite(), 1u);
  EXPECT_EQ(s.max_ulp(), 5000u);
  EXPECT_DOUBLE_EQ(s.mean_ulp(), 5106.0 / 7.0);  // over the finite values only
  EXPECT_EQ(s.percentile(0.5), 2u);   // rank ceil(3.5) = 4 of [0 0 1 2 3 100 5000]
  EXPECT_EQ(s.percentile(0.0), 0u);
  EXPECT_EQ(s.percentile(0.99), 5000u);
  EXPECT_EQ(s.histogram().finite[0], 2u);
  EXPECT_EQ(s.histogram().finite[3], 1u);  // 3 in "3-4"
  EXPECT_EQ(s.histogram().nonfinite, 1u);
}

TEST(ErrorStats, PercentilesAboveTheExactRangeAreWithinTheirBucket) {
  ErrorStats s;
  for (int i = 0; i < 1000; ++i) s.add_finite(100000);
  s.add_finite(1);
  const uint64_t p50 = s.percentile(0.5);
  EXPECT_GE(p50, 100000u);
  EXPECT_LE(double(p50), 100000 * (1 + 1.0 / 64));
}

// The usage percentage in double (Judgement::used_percent) is the integer ceiling it
// replaced, ceil(100 d / edge) capped at 1000: every pair below 2^11, and random pairs up to
// 2^32 (the largest ULP distance between floats), near multiples of the edge included.
TEST(Judgement, UsedPercentIsTheIntegerCeiling) {
  const auto exact = [](uint64_t d, uint64_t edge) -> uint64_t {
    if (d == 0) return 0;
    if (edge == 0) return 1000;
    return std::min<uint64_t>(1000, (100 * d + edge - 1) / edge);
  };
  int bad = 0;
  for (uint64_t d = 0; d < 2048; ++d)
    for (uint64_t edge = 0; edge < 2048; ++edge) bad += Judgement::used_percent(d, edge) != exact(d, edge);
  uint64_t state = 20261220;
  const auto next = [&] {  // splitmix64
    uint64_t z = (state += 0x9e3779b97f4a7c15);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9;
    z = (z ^ (z >> 27)) * 0x94d049bb133111eb;
    return z ^ (z >> 31);
  };
  for (int i = 0; i < 1000000; ++i) {
    const uint64_t edge = next() % ((uint64_t(1) << 32) + 1);
    const uint64_t k = next() % 1001;  // d near k percent of the edge, either side
    const uint64_t d = std::min<uint64_t>(uint64_t(1) << 32, edge * k / 100 + next() % 3);
    bad += Judgement::used_percent(d, edge) != exact(d, edge);
  }
  EXPECT_EQ(bad, 0);
}

TEST(Judgement, NonFiniteAndOutsideValuesFailWithTheirDistance) {
  Judgement j;
  const float in[2] = {0.5f, 0.25f};
  const AllowedFloats allowed{1.0f, std::nextafter(1.0f, 2.0f), false};
  j.record(0, 0, in, 2, 1.0f, 1.0, allowed);                                   // inside
  j.record(1, 0, in, 2, std::nanf(""), 1.0, allowed);                          // NaN
  j.record(2, 0, in, 2, bits(0x3f800005), 1.0, allowed);                       // 4 outside
  j.record(3, 0, in, 2, kInf, 1.0, AllowedFloats{-kInf, kInf, true});          // anything goes
  EXPECT_EQ(j.values, 4u);
  EXPECT_EQ(j.failed, 2u);
  EXPECT_EQ(j.failed_nonfinite, 1u);
  EXPECT_EQ(j.unconstrained, 1u);
  ASSERT_EQ(j.worst.size(), 2u);
  EXPECT_EQ(j.worst[0].sample, 1u);  // non-finite ranks first
  EXPECT_EQ(j.worst[1].ulps_outside, 4u);
  EXPECT_EQ(j.worst[1].ulps_from_reference, 5u);
  EXPECT_EQ(j.stats.nonfinite(), 1u);
  const std::string d = describe_failure("f", {"a", "b"}, j.worst[1]);
  EXPECT_NE(d.find("f(a=0x3f000000 (0.5), b=0x3e800000 (0.25))"), std::string::npos) << d;
  EXPECT_NE(d.find("GPU 0x3f800005"), std::string::npos) << d;
  EXPECT_NE(d.find("5 ULP from the reference, 4 ULP outside the allowed set"), std::string::npos) << d;
}

// The mean is of an exact sum: a double sum drops the 1s added to 2^53 (each rounds back to
// 2^53), and a sum of parts would then depend on the order the parts were merged in.
TEST(ErrorStats, MeanIsOfTheExactSumWhateverTheOrder) {
  ErrorStats big, ones, all;
  big.add_finite(uint64_t(1) << 53);
  ones.add_finite(1);
  ones.add_finite(1);
  for (uint64_t u : {uint64_t(1) << 53, uint64_t(1), uint64_t(1)}) all.add_finite(u);
  ErrorStats ab = big, ba = ones;
  ab.merge(ones);
  ba.merge(big);
  const double exact = (0x1p53 + 2.0) / 3.0;  // 3002399751580331.33..., 2^53 / 3 is ...330.67
  EXPECT_EQ(all.mean_ulp(), exact);
  EXPECT_EQ(ab.mean_ulp(), exact);
  EXPECT_EQ(ba.mean_ulp(), exact);
}

// judge_parallel hands blocks to whichever thread is free (issue 17): what it keeps must be
// what one call over the whole range keeps, lists and findings in their order included. The
// judge here is uneven on purpose (every 7th block fails, some blocks cost far more), so the
// threads take blocks in an order that changes from run to run.
TEST(Judgement, JudgedOnEveryCoreEqualsJudgedInOneCall) {
  const size_t n = 200000;
  std::vector<float> in(n), gpu(n);
  for (size_t i = 0; i < n; ++i) {
    in[i] = float(i);
    const uint32_t off = (i / 8192) % 7 == 3 ? uint32_t(i % 13) : uint32_t(i % 3);  // ULP from 1
    gpu[i] = bits(0x3f800000u + off);
  }
  const JudgeFn judge = [](const float* x, const float* g, uint64_t first, size_t count, Judgement& j) {
    volatile double burn = 0;
    for (size_t i = 0; i < count; ++i) {
      const uint64_t s = first + i;
      if ((s / 8192) % 5 == 1)
        for (int k = 0; k < 200; ++k) burn = burn + double(k);  // an expensive block
      const AllowedFloats allowed{1.0f, bits(0x3f800008u), false};
      j.record(s, 0, x + i, 1, g[i], 1.0, allowed);
      if (s % 9973 == 0) j.findings.push_back("finding at " + std::to_string(s));
    }
  };
  Judgement one;
  judge(in.data(), gpu.data(), 0, n, one);
  for (int round = 0; round < 3; ++round) {
    Judgement all;
    judge_parallel(judge, in.data(), gpu.data(), 1, 1, 0, n, all);
    EXPECT_EQ(all.values, one.values);
    EXPECT_EQ(all.failed, one.failed);
    EXPECT_EQ(all.stats.max_ulp(), one.stats.max_ulp());
    EXPECT_EQ(all.stats.mean_ulp(), one.stats.mean_ulp());
    EXPECT_EQ(all.stats.percentile(0.999), one.stats.percentile(0.999));
    EXPECT_EQ(all.usage.mean_ulp(), one.usage.mean_ulp());
    EXPECT_EQ(all.findings, one.findings);
    const auto samples = [](const std::vector<SampleFailure>& l) {
      std::vector<uint64_t> s;
      for (const auto& f : l) s.push_back(f.sample);
      return s;
    };
    EXPECT_EQ(samples(all.worst), samples(one.worst));
    EXPECT_EQ(samples(all.largest), samples(one.largest));
    EXPECT_EQ(samples(all.closest), samples(one.closest));
  }
  EXPECT_GT(one.failed, 0u);
  EXPECT_EQ(one.findings.size(), (n + 9972) / 9973);
  if (judge_threads() == 1) GTEST_SKIP() << "one core: judge_parallel judged in one call";
}

}  // namespace
}  // namespace sc
