#include "harness/judge/stats.h"
#include "harness/core/warnings.h"

#include <bit>
#include <cmath>

namespace sc {

SC_GCC12_FALSE_POSITIVES_BEGIN
std::string UlpHistogram::label(int bin) {
  if (bin <= 2) return std::to_string(bin);
  if (bin == kFiniteBins - 1) return ">" + std::to_string(uint64_t(1) << 31);
  const uint64_t hi = uint64_t(1) << (bin - 1), lo = (hi >> 1) + 1;
  return std::to_string(lo) + "-" + std::to_string(hi);
}
SC_GCC12_FALSE_POSITIVES_END

void UlpHistogram::merge(const UlpHistogram& o) {
  for (int i = 0; i < kFiniteBins; ++i) finite[i] += o.finite[i];
  nonfinite += o.nonfinite;
}

uint64_t UlpHistogram::total() const {
  uint64_t t = nonfinite;
  for (auto c : finite) t += c;
  return t;
}

int ErrorStats::fine_index(uint64_t ulps) {
  if (ulps < kExact) return int(ulps);
  const int octave = 63 - std::countl_zero(ulps);  // >= 12
  const int sub = int((ulps >> (octave - 6)) & (kSubBuckets - 1));
  const int idx = int(kExact) + (octave - 12) * kSubBuckets + sub;
  return idx < int(kExact) + 64 * kSubBuckets ? idx : int(kExact) + 64 * kSubBuckets - 1;
}

uint64_t ErrorStats::fine_upper(int index) {
  if (index < int(kExact)) return uint64_t(index);
  const int octave = (index - int(kExact)) / kSubBuckets + 12;
  const int sub = (index - int(kExact)) % kSubBuckets;
  if (octave >= 63) return UINT64_MAX;
  // Values in this bucket are [2^o + sub*2^(o-6), 2^o + (sub+1)*2^(o-6)).
  return (uint64_t(1) << octave) + (uint64_t(sub + 1) << (octave - 6)) - 1;
}

void ErrorStats::add_large(uint64_t ulps) {
  ++fine_[size_t(fine_index(ulps))];
  hist_.add(ulps);
}

UlpHistogram ErrorStats::histogram() const {
  UlpHistogram h = hist_;
  for (uint64_t u = 0; u < kExact; ++u) h.finite[size_t(UlpHistogram::bin_of(u))] += fine_[size_t(u)];
  return h;
}

void ErrorStats::add_nonfinite_mismatch() {
  ++count_;
  ++hist_.nonfinite;
}

void ErrorStats::merge(const ErrorStats& o) {
  count_ += o.count_;
  sum_ += o.sum_;
  if (o.max_ > max_) max_ = o.max_;
  for (size_t i = 0; i < fine_.size(); ++i) fine_[i] += o.fine_[i];
  hist_.merge(o.hist_);
}

double ErrorStats::mean_ulp() const {
  const uint64_t finite = count_ - hist_.nonfinite;
  return finite ? double(sum_) / double(finite) : 0.0;
}

uint64_t ErrorStats::percentile(double p) const {
  const uint64_t finite = count_ - hist_.nonfinite;
  if (finite == 0) return 0;
  // Smallest v such that at least ceil(p * n) values are <= v (nearest-rank definition).
  uint64_t rank = uint64_t(std::ceil(p * double(finite)));
  if (rank == 0) rank = 1;
  uint64_t seen = 0;
  for (size_t i = 0; i < fine_.size(); ++i) {
    seen += fine_[i];
    if (seen >= rank) {
      const uint64_t up = fine_upper(int(i));
      return up < max_ ? up : max_;
    }
  }
  return max_;
}

}  // namespace sc
