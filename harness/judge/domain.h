// Input domains of functions under test: cross products of factors.
//
// A factor is a list of rows of `width` floats (one row per sample of that factor: a scalar
// argument has width 1, a vec3 argument width 3). A domain is the cross product of its
// factors, enumerated in mixed radix with the first factor varying slowest. The grids are
// deterministic, so a failing input is the same on every run and every machine.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace sc {

struct Factor {
  int width = 1;
  std::vector<float> values;  // rows.size() * width
  size_t rows() const { return values.size() / size_t(width); }
};

// How many samples the sample rule (Domain::thinned) aims at for a function of several
// inputs. 2^16: with every special row kept, the mutation score of the whole library is the
// one that all 2^20 points of each domain gave (docs/mutation-testing.md records both).
inline constexpr size_t kRuleSamples = size_t(1) << 16;

class Domain {
 public:
  Domain() = default;
  Domain(std::vector<Factor> factors);  // NOLINT
  size_t size() const { return size_; }
  int width() const { return width_; }  // floats per sample
  // Writes samples [first, first + count) into out (count * width floats).
  void fill(size_t first, size_t count, std::span<float> out) const;
  const std::vector<Factor>& factors() const { return factors_; }
  // The domain a run judges by default (the sample rule, docs/judging.md): a domain of one
  // scalar factor whole, every point of a 1-D function's declared axis; any other domain as
  // the cross product of its factors each thinned to about target^(1/k) rows of its own (k
  // factors), at an even stride, keeping every row that holds a special value (a component of
  // magnitude 0, 2^-149, 2^-126, 2^-24, 0.5, 1 - 2^-24 or 1, or not finite) and the first and
  // last. Thinning factors, not the flat index, keeps every special value of one argument
  // crossed with a spread of every other: the corners (NdotH = 1 at roughness 0) stay.
  Domain thinned(size_t target) const;

 private:
  std::vector<Factor> factors_;
  size_t size_ = 0;
  int width_ = 0;
};

// Special values of [0, 1]: both edges, the smallest denormal and normal, one ulp inside
// each edge, the midpoint.
std::vector<float> unit_special_values();

// n distinct floats covering [0, 1]: the special values, a geometric ramp towards 0 (small
// roughness) and towards 1 (NdotH -> 1, grazing complements), and a uniform grid for the
// rest. Sorted ascending.
std::vector<float> unit_axis(size_t n);

// n distinct floats covering [lo, hi] uniformly, both ends included.
std::vector<float> uniform_axis(float lo, float hi, size_t n);

// A factor of n rows of `width` components, each component an independent deterministic
// shuffle of unit_axis(n) (so every component meets every edge value, in different company).
Factor unit_rows(int width, size_t n, uint32_t seed);

Factor scalar_factor(std::vector<float> values);

// The k-th of `count` samples spread over `size` (count < size): one in each of `count` equal
// buckets, at a point that moves by the golden ratio from one bucket to the next. A bucket's
// start alone is a stride, and a stride that is a multiple of a factor's radix holds that factor
// still: 4096 of V_SmithGGX's 2^20 at stride 256 all had roughness 0, where half its mutants
// change nothing; 4096 of pdf_ggx_vndf's 65536 at stride 16 the same.
uint64_t spread_index(uint64_t k, uint64_t count, uint64_t size);

}  // namespace sc
