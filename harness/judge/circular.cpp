#include "harness/judge/circular.h"

#include <cmath>

#include "reference/numerics/ulp.h"

namespace sc {
namespace {

double wrap(double t) { return t - std::nearbyint(t); }

}  // namespace

void judge_circular(uint64_t sample, const float* x, int width, float g, double r,
                    std::span<const Interval> arcs, bool measure_width, Judgement& J) {
  AllowedFloats best{0, 0, false};
  uint64_t best_out = UINT64_MAX;
  const float gu = std::isfinite(g) ? float(1.5 + wrap(double(g) - r)) : g;
  for (const Interval& a : arcs) {
    const Interval c = a.closed();
    if (c.nan || c.hi - c.lo >= 0.5) {
      J.record(sample, 0, x, width, g, r, AllowedFloats{0, 0, true});
      return;
    }
    const double lo = 1.5 + wrap(c.lo - r), hi = lo + (c.hi - c.lo);
    const AllowedFloats au{float_down(lo), float_up(hi), false};
    const uint64_t out = !std::isfinite(gu) ? UINT64_MAX - 1
                         : gu < au.first    ? ulp_distance(gu, au.first)
                         : gu > au.last     ? ulp_distance(gu, au.last)
                                            : 0;
    if (out < best_out) {
      best_out = out;
      best = au;
    }
  }
  if (measure_width) J.add_width(best);
  J.derived_values = true;  // gu is not the GPU's value: none of these is kept to judge again
  J.record(sample, 0, x, width, gu, 1.5, best);
}


}  // namespace sc
