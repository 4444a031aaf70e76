// The sample rule (Domain::thinned, docs/judging.md "How many samples"): what a run judges of a
// declared domain by default. Each property here is one the mutation score depends on: the
// special values of every argument, both ends, every value of an enumeration, every value of a
// 1-D function.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "harness/judge/domain.h"

namespace sc::testing {
namespace {

std::vector<float> column(const Domain& d, size_t factor) {
  const Factor& f = d.factors()[factor];
  std::vector<float> v;
  for (size_t r = 0; r < f.rows(); ++r) v.push_back(f.values[r * size_t(f.width)]);
  return v;
}

bool holds(const std::vector<float>& v, float x) { return std::find(v.begin(), v.end(), x) != v.end(); }

TEST(SampleRule, AOneDimensionalDomainIsJudgedWhole) {
  const Domain d({scalar_factor(unit_axis(1 << 20))});
  EXPECT_EQ(d.thinned(kRuleSamples).size(), d.size());
}

TEST(SampleRule, ADomainWithinTheTargetIsUnchanged) {
  const Domain d({scalar_factor(unit_axis(128)), scalar_factor(unit_axis(128))});
  EXPECT_EQ(d.thinned(kRuleSamples).size(), d.size());
}

// D_GGX's grid: 1024 x 1024 of [0, 1] thinned to about 2^16, each factor to about 256 rows,
// in order, with every special value of [0, 1] and both ends: NdotH = 1 meets roughness = 0.
TEST(SampleRule, EveryFactorKeepsItsSpecialValuesAndEnds) {
  const Domain d({scalar_factor(unit_axis(1024)), scalar_factor(unit_axis(1024))});
  const Domain t = d.thinned(kRuleSamples);
  EXPECT_GE(t.size(), kRuleSamples / 2);
  EXPECT_LE(t.size(), kRuleSamples * 2);
  for (size_t k = 0; k < 2; ++k) {
    const auto v = column(t, k);
    EXPECT_TRUE(std::is_sorted(v.begin(), v.end())) << "factor " << k << " lost its order";
    EXPECT_EQ(std::set<float>(v.begin(), v.end()).size(), v.size()) << "factor " << k << " repeats a row";
    for (float s : unit_special_values()) EXPECT_TRUE(holds(v, s)) << "factor " << k << " lost " << s;
    EXPECT_EQ(v.front(), column(d, k).front());
    EXPECT_EQ(v.back(), column(d, k).back());
  }
  // The spread between the special values is even: no gap wider than four strides of the
  // thinned factor (the unit axis is denser near its ends, so gaps are in rows, not values).
  const auto all = column(d, 0), kept = column(t, 0);
  size_t last = 0, widest = 0;
  for (size_t i = 0; i < all.size(); ++i)
    if (holds(kept, all[i])) {
      widest = std::max(widest, i - last);
      last = i;
    }
  EXPECT_LE(widest, 4 * all.size() / kept.size());
}

// A row of a vector factor is special when any component is: F0 = (x, 1, y) stays.
TEST(SampleRule, ARowWithOneSpecialComponentIsKept) {
  const Factor rows = unit_rows(3, 1024, 7);
  const Domain t = Domain({scalar_factor(unit_axis(1024)), rows}).thinned(kRuleSamples);
  const Factor& kept = t.factors()[1];
  size_t special_in = 0, special_kept = 0;
  const auto special = unit_special_values();
  auto is_special = [&](const float* row) {
    for (int c = 0; c < 3; ++c)
      if (std::find(special.begin(), special.end(), row[c]) != special.end()) return true;
    return false;
  };
  for (size_t r = 0; r < rows.rows(); ++r) special_in += is_special(&rows.values[r * 3]);
  for (size_t r = 0; r < kept.rows(); ++r) special_kept += is_special(&kept.values[r * 3]);
  EXPECT_GT(special_in, 7u);
  EXPECT_EQ(special_kept, special_in);
}

// Sobol dimensions 0..131: an enumeration, every value its own case (dimension 128 is where the
// table ends), kept whole while the sample indices beside it are thinned.
TEST(SampleRule, AnEnumerationIsKeptWhole) {
  std::vector<float> dims, indices;
  for (int i = 0; i < 132; ++i) dims.push_back(float(i));
  for (int i = 0; i < 8192; ++i) indices.push_back(float(i));
  const Domain t = Domain({scalar_factor(dims), scalar_factor(indices)}).thinned(kRuleSamples);
  EXPECT_EQ(t.factors()[0].rows(), 132u);
  EXPECT_LT(t.factors()[1].rows(), 8192u);
  EXPECT_GE(t.size(), kRuleSamples / 2);
  // Negative: a factor of 132 fractions is not an enumeration.
  std::vector<float> fractions;
  for (int i = 0; i < 132; ++i) fractions.push_back(float(i) + 0.25f);
  const Domain u = Domain({scalar_factor(fractions), scalar_factor(indices)}).thinned(kRuleSamples);
  EXPECT_LT(u.factors()[0].rows(), 132u);
}

}  // namespace
}  // namespace sc::testing
