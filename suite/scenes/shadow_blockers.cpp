// blocker_search on the shadow maps; see suite/scenes/shadow_checks.h.
#include "suite/scenes/shadow_checks.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "harness/core/parallel.h"

namespace sc::scene {

BlockerCoverage check_blockers(const SceneRun& run, MapKind kind, int cascades, uint32_t taps, size_t n,
                               uint32_t seed) {
  const LightFrame light;
  GlobalUniformData g = shadow_global(cascades, light);
  g.pcss_blocker_samples = taps;
  const auto map = make_map(kind, 4, seed);
  Lcg rng{seed * 31u + 3};
  std::vector<float> rec;
  std::vector<ref::ShadowProjInput> proj(n);
  std::vector<int> cas(n);
  std::vector<float> rot(n);
  for (size_t i = 0; i < n; ++i) {
    cas[i] = int(rng.unit() * float(cascades));
    proj[i] = {{rng.in(0.05f, 0.95f), rng.in(0.05f, 0.95f)},
               kind == MapKind::occluder ? rng.in(0.39f, 0.7f) : rng.in(0.2f, 0.8f), rng.in(-0.01f, 0.01f),
               rng.in(-0.01f, 0.01f)};
    // Rotations inside [-pi, pi], where cos and sin are bounded (precision.md).
    rot[i] = rng.in(-3.1415925f, 3.1415925f);
    if (i % 4 == 3) {
      // A flat receiver at the exact depth of the texel under it: every tap into texels of
      // that depth compares equal, which `>` counts as no blocker and `>=` as one (the
      // receiver is ref_depth + 0 * ox + 0 * oy, exactly ref_depth on every driver).
      const int tx = std::min(int(proj[i].shadow_uv.x * float(kMapSize)), kMapSize - 1);
      const int ty = std::min(int(proj[i].shadow_uv.y * float(kMapSize)), kMapSize - 1);
      proj[i].ref_depth = map.fetch(tx, ty, cas[i], ref::Address::clamp_to_edge);
      proj[i].dz_du = proj[i].dz_dv = 0.0f;
    }
    rec.insert(rec.end(), {proj[i].shadow_uv.x, proj[i].shadow_uv.y, proj[i].ref_depth, proj[i].dz_du, proj[i].dz_dv,
                           rot[i], float(cas[i]), 0.0f});
  }
  const auto out = run_compute(run, "blocker_search on a shadow map",
                               "vec4 a = q[2 * i], b = q[2 * i + 1]; ShadowProjData pr;\n"
                               "pr.shadow_uv = a.xy; pr.ref_depth = a.z; pr.dz_du = a.w; pr.dz_dv = b.x;\n"
                               "float avg, num; blocker_search(pr, int(b.z), b.y, avg, num);\n"
                               "r[2 * i] = avg; r[2 * i + 1] = num;",
                               map, g, rec, n, 2);
  Judgement J = check_judgement(run);
  BlockerCoverage seen;
  // The allowed sets on every core, then judged in sample order (not kept per process: see
  // check_pcf).
  std::vector<ref::BlockerRange> allowed(n);
  parallel_parts(n, 64, [&](unsigned, size_t a, size_t b) {
    for (size_t i = a; i < b; ++i) allowed[i] = ref::blocker_search(map, g, proj[i], cas[i], rot[i]);
  });
  for (size_t i = 0; i < n; ++i) {
    const auto& b = allowed[i];
    const float avg = out[2 * i], num = out[2 * i + 1];
    seen.with_blockers += b.count_lo > 0;
    seen.unambiguous += !b.ambiguous;
    // The reference values of the statistics: the middle of each allowed set (the count is
    // exact wherever no tap is decided by rounding; the average has no single float value).
    const std::vector<float> in{proj[i].shadow_uv.x, proj[i].shadow_uv.y, proj[i].ref_depth, proj[i].dz_du,
                                proj[i].dz_dv, rot[i], float(cas[i])};
    judge_value(J, i, 1, in, num, 0.5 * (b.count_lo + b.count_hi), b.count_lo, b.count_hi);
    // No blocker: the average is 0 by definition of the function.
    if (num == 0)
      judge_value(J, i, 0, in, avg, 0, 0, 0);
    else
      judge_value(J, i, 0, in, avg, 0.5 * (b.avg_lo + b.avg_hi), b.avg_lo, b.avg_hi);
    // A count is a whole number, which an allowed set of floats cannot say.
    if (std::isfinite(num) && num != std::floor(num)) {
      std::ostringstream m;
      m.precision(9);
      m << "blocker_search on the " << name_of(kind) << " map, " << taps << " taps, sample " << i
        << ": num_blockers " << num << " is not a whole number";
      fail_property(J, m.str());
    }
  }
  run.into.merge(J);
  return seen;
}

}  // namespace sc::scene
