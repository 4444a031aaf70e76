// Error statistics of one function under test, independent of Vulkan.
//
// Every judged value contributes its ULP distance from the reference (the exact value rounded
// to the nearest float): exact counts below 4096 ULP, log-linear buckets above (64 per octave,
// so a reported percentile above 4096 is at most 1.6 % high). A value that is NaN or infinite
// where the reference is finite, or the other way round, is a non-finite mismatch, counted on
// its own and never folded into the ULP numbers.
#pragma once

#include <array>
#include <bit>
#include <cstdint>
#include <string>
#include <vector>

namespace sc {

// Display histogram: bins 0, 1, 2, 3-4, 5-8, 9-16, ... up to 2^32, then "non-finite".
struct UlpHistogram {
  static constexpr int kFiniteBins = 34;  // 0, 1, then (2^(k-1), 2^k] for k = 1..32
  std::array<uint64_t, kFiniteBins> finite{};
  uint64_t nonfinite = 0;

  static int bin_of(uint64_t ulps) {
    if (ulps <= 1) return int(ulps);
    // (2^(k-1), 2^k] -> bin k + 1: 2 -> 2, 3..4 -> 3, 5..8 -> 4.
    const int k = 64 - std::countl_zero(ulps - 1);
    return k + 1 < kFiniteBins ? k + 1 : kFiniteBins - 1;
  }
  static std::string label(int bin);  // "0", "1", "2", "3-4", "5-8", ...
  void add(uint64_t ulps) { ++finite[bin_of(ulps)]; }
  void merge(const UlpHistogram& o);
  uint64_t total() const;
};

class ErrorStats {
 public:
  // ulps: distance of the GPU value from the reference value. Inline: called per value.
  void add_finite(uint64_t ulps) {
    ++count_;
    sum_ += ulps;
    if (ulps > max_) max_ = ulps;
    if (ulps < kExact) ++fine_[size_t(ulps)];
    else add_large(ulps);
  }
  // k values at 0 ULP: add_finite(0) k times.
  void add_zeros(uint64_t k) {
    count_ += k;
    fine_[0] += k;
  }
  void add_nonfinite_mismatch();
  void merge(const ErrorStats& o);

  uint64_t count() const { return count_; }  // all judged values, non-finite included
  uint64_t nonfinite() const { return hist_.nonfinite; }
  uint64_t max_ulp() const { return max_; }
  double mean_ulp() const;
  uint64_t percentile(double p) const;  // over the finite values; p in [0, 1]
  UlpHistogram histogram() const;

 private:
  // Carries the statistics whole from `shaderconf run`'s worker process to its parent
  // (harness/run/result_wire.h): the buckets, not only what the accessors above derive.
  friend struct ErrorStatsWire;
  static constexpr uint64_t kExact = 4096;
  static constexpr int kSubBuckets = 64;
  static int fine_index(uint64_t ulps);
  static uint64_t fine_upper(int index);
  void add_large(uint64_t ulps);  // kExact ULP or more: a log-linear bucket, and hist_

  // hist_ counts the values of kExact ULP or more and the non-finite ones. The bins of the
  // smaller values are sums of their exact counts in fine_, added up by histogram() rather
  // than counted per value (two histograms per judged value were a share of the judge).

  uint64_t count_ = 0, max_ = 0;
  // Exact, so that the mean does not depend on the order values and parts were added in
  // (judge_parallel hands out blocks to whichever thread is free); a double sum was exact
  // only below 2^53 ULP in all.
  unsigned __int128 sum_ = 0;
  std::vector<uint64_t> fine_ = std::vector<uint64_t>(kExact + 64 * kSubBuckets, 0);
  UlpHistogram hist_;
};

}  // namespace sc
