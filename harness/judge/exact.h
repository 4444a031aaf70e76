// The judge of a function whose result has one right value: an integer, a bit pattern, a
// table entry (pcg_hash, sobol_sample). Every component must equal the expected float bit for
// bit; the allowed set is that one float.
#pragma once

#include <bit>
#include <cstdint>

#include "harness/judge/judge.h"

namespace sc {

// `expected(in, out)` writes the nout expected floats of one sample of `width` inputs.
template <class F>
JudgeFn exact_judge(int width, int nout, F expected) {
  return [=](const float* in, const float* gpu, uint64_t first, size_t n, Judgement& J) {
    float e[4] = {};  // every component is written by expected(); GCC 12 cannot see it
    for (size_t i = 0; i < n; ++i) {
      const float* x = in + i * size_t(width);
      expected(x, e);
      for (int c = 0; c < nout; ++c) {
        const float g = gpu[i * size_t(nout) + size_t(c)];
        const AllowedFloats a{e[c], e[c], false};
        if ((first + i) % Judgement::kWidthStride == 0) J.add_width(a);
        if (std::bit_cast<uint32_t>(g) == std::bit_cast<uint32_t>(e[c])) J.record_exact();
        else J.record(first + i, c, x, width, g, e[c], a);
      }
    }
  };
}

}  // namespace sc
