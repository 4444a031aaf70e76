#include "harness/judge/domain.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>
#include <stdexcept>

namespace sc {

Domain::Domain(std::vector<Factor> factors) : factors_(std::move(factors)) {
  size_ = factors_.empty() ? 0 : 1;
  for (const auto& f : factors_) {
    size_ *= f.rows();
    width_ += f.width;
  }
}

void Domain::fill(size_t first, size_t count, std::span<float> out) const {
  if (out.size() < count * size_t(width_)) throw std::out_of_range("Domain::fill: span too small");
  const size_t nf = factors_.size();
  if (nf == 0 || count == 0) return;
  std::vector<size_t> digit(nf);
  // Mixed-radix digits of `first`, last factor fastest.
  size_t rest = first;
  for (size_t k = nf; k-- > 0;) {
    digit[k] = rest % factors_[k].rows();
    rest /= factors_[k].rows();
  }
  const Factor& last = factors_[nf - 1];
  const size_t lw = size_t(last.width), prefix = size_t(width_) - lw;
  std::vector<float> head(prefix);
  float* o = out.data();
  size_t done = 0;
  while (done < count) {
    // The row of every factor but the last, then a run of the last factor's rows.
    float* h = head.data();
    for (size_t k = 0; k + 1 < nf; ++k) {
      const auto& f = factors_[k];
      const float* row = f.values.data() + digit[k] * size_t(f.width);
      for (int c = 0; c < f.width; ++c) *h++ = row[c];
    }
    const size_t run = std::min(last.rows() - digit[nf - 1], count - done);
    const float* lrow = last.values.data() + digit[nf - 1] * lw;
    for (size_t i = 0; i < run; ++i) {
      for (size_t c = 0; c < prefix; ++c) *o++ = head[c];
      for (size_t c = 0; c < lw; ++c) *o++ = lrow[i * lw + c];
    }
    done += run;
    digit[nf - 1] = 0;
    for (size_t k = nf - 1; k-- > 0;) {
      if (++digit[k] < factors_[k].rows()) break;
      digit[k] = 0;
    }
  }
}

namespace {

// One of unit_special_values(), or its negation.
bool special_value(float x) {
  static const std::vector<float> special = unit_special_values();
  return std::find(special.begin(), special.end(), std::fabs(x)) != special.end();
}

bool special_row(const Factor& f, size_t row) {
  for (int c = 0; c < f.width; ++c) {
    const float x = f.values[row * size_t(f.width) + size_t(c)];
    if (!std::isfinite(x) || special_value(x)) return true;
  }
  return false;
}

// `f` with about `keep` rows, in order: its special rows, both ends, and the rest of `keep` at
// an even stride (at least 2, so a factor of many special rows still gets a spread between).
Factor thin(const Factor& f, size_t keep) {
  const size_t rows = f.rows();
  if (keep >= rows) return f;
  std::vector<bool> special(rows);
  for (size_t i = 0; i < rows; ++i) special[i] = special_row(f, i);
  const size_t specials = size_t(std::count(special.begin(), special.end(), true));
  keep = std::max<size_t>(keep > specials ? keep - specials : 0, 2);
  Factor out{f.width, {}};
  size_t next = 0;  // the k-th stride point is floor(k * rows / keep)
  for (size_t i = 0, k = 0; i < rows; ++i) {
    bool take = i == 0 || i + 1 == rows || special[i];
    if (i == next) {
      take = true;
      next = size_t((unsigned __int128)(++k) * rows / keep);
    }
    if (take) out.values.insert(out.values.end(), f.values.begin() + long(i * size_t(f.width)),
                                f.values.begin() + long((i + 1) * size_t(f.width)));
  }
  return out;
}

// A factor of at most 256 rows of whole numbers: an enumeration (Sobol dimensions, counts,
// modes), where each value may take a branch of its own: sobol_bits' `dim >= SOBOL_DIMS`
// against `dim > SOBOL_DIMS` differs at dimension 128 alone.
bool enumeration(const Factor& f) {
  if (f.rows() > 256) return false;
  for (float x : f.values)
    if (x != std::floor(x)) return false;
  return true;
}

}  // namespace

Domain Domain::thinned(size_t target) const {
  if (size_ <= target || (factors_.size() == 1 && factors_[0].width == 1)) return *this;
  // Enumerations stay whole and take their share of the target first; every other factor keeps
  // the same share of the rest, rows * (rest / their size)^(1/k), and at least 16 rows (or all
  // it has): a factor of 64 roughness values is not cut to a handful.
  std::vector<bool> whole_kept;
  double whole = 1, thinned_size = 1;
  for (const Factor& f : factors_) {
    whole_kept.push_back(enumeration(f));
    if (whole_kept.back()) whole *= double(f.rows());
    else thinned_size *= double(f.rows());
  }
  const auto k = std::count(whole_kept.begin(), whole_kept.end(), false);
  if (k == 0) return *this;
  const double share = std::pow(std::max(double(target) / whole, 1.0) / thinned_size, 1.0 / double(k));
  std::vector<Factor> kept;
  for (size_t i = 0; i < factors_.size(); ++i) {
    const Factor& f = factors_[i];
    kept.push_back(whole_kept[i] ? f
                                 : thin(f, std::max(size_t(std::ceil(double(f.rows()) * share)),
                                                    std::min<size_t>(f.rows(), 16))));
  }
  return Domain(std::move(kept));
}

std::vector<float> unit_special_values() {
  return {0.0f, 0x1p-149f, 0x1p-126f, 0x1p-24f, 0.5f, 0x1.fffffep-1f, 1.0f};
}

std::vector<float> uniform_axis(float lo, float hi, size_t n) {
  std::vector<float> v(n);
  for (size_t i = 0; i < n; ++i)
    v[i] = n == 1 ? lo : float(double(lo) + (double(hi) - double(lo)) * double(i) / double(n - 1));
  return v;
}

std::vector<float> unit_axis(size_t n) {
  std::set<float> s;
  for (float x : unit_special_values()) s.insert(x);
  // Geometric ramps: a quarter of the points on each side, exponents spread over 2^-1..2^-24
  // (below 2^-24 the complement 1 - x is 1 in float anyway).
  const size_t ramp = n / 4;
  for (size_t i = 0; i < ramp; ++i) {
    const double t = 1.0 + 23.0 * double(i) / double(ramp ? ramp - 1 : 1);
    s.insert(float(std::exp2(-t)));
    s.insert(float(1.0 - std::exp2(-t)));
  }
  // Uniform fill. Near 1 the ramp's points collide (floats there are 2^-24 apart), so the
  // set may come out short: top up with ever finer uniform grids (O(n log n), where filling
  // the widest gap one point at a time was quadratic: 5 s for 2^20 points).
  const size_t want_uniform = n > s.size() ? n - s.size() : 0;
  for (size_t i = 1; i <= want_uniform; ++i) s.insert(float(double(i) / double(want_uniform + 1)));
  for (size_t k = 2 * n + 1; s.size() < n; k = 2 * k + 1)  // midpoints of finer and finer grids
    for (size_t i = 0; i < k && s.size() < n; ++i) s.insert(float((double(i) + 0.5) / double(k)));
  std::vector<float> v(s.begin(), s.end());
  // Drop the surplus evenly from the interior, keeping both ends and the special values.
  if (v.size() > n) {
    std::vector<float> kept;
    const size_t surplus = v.size() - n;
    const double every = double(v.size()) / double(surplus);
    size_t dropped = 0;
    for (size_t i = 0; i < v.size(); ++i) {
      if (!special_value(v[i]) && dropped < surplus && double(i) + 0.5 >= double(dropped) * every + every / 2) {
        ++dropped;
        continue;
      }
      kept.push_back(v[i]);
    }
    v.swap(kept);
    while (v.size() > n) v.erase(v.begin() + long(v.size() / 2));
  }
  return v;
}

Factor unit_rows(int width, size_t n, uint32_t seed) {
  const std::vector<float> axis = unit_axis(n);
  Factor f;
  f.width = width;
  f.values.resize(n * size_t(width));
  for (int c = 0; c < width; ++c) {
    std::vector<size_t> perm(n);
    std::iota(perm.begin(), perm.end(), 0);
    if (c > 0) {  // component 0 stays sorted; the others get a fixed LCG shuffle
      uint64_t state = seed * 0x9E3779B97F4A7C15ull + uint64_t(c);
      for (size_t i = n; i > 1; --i) {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        std::swap(perm[i - 1], perm[size_t((state >> 33) % i)]);
      }
    }
    for (size_t i = 0; i < n; ++i) f.values[i * size_t(width) + size_t(c)] = axis[perm[i]];
  }
  return f;
}

Factor scalar_factor(std::vector<float> values) { return Factor{1, std::move(values)}; }

uint64_t spread_index(uint64_t k, uint64_t count, uint64_t size) {
  if (count >= size) return k;
  const uint64_t begin = uint64_t((unsigned __int128)k * size / count);
  const uint64_t end = uint64_t((unsigned __int128)(k + 1) * size / count);
  const uint64_t phase = (k * 0x9E3779B97F4A7C15ull) >> 32;  // frac(k * golden ratio), 32 bits
  return begin + uint64_t(((unsigned __int128)(end - begin) * phase) >> 32);
}

}  // namespace sc
