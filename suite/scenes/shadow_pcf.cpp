// sample_shadow_pcf on the shadow maps; see suite/scenes/shadow_checks.h.
#include "suite/scenes/shadow_checks.h"

#include "harness/core/parallel.h"

namespace sc::scene {

// Receivers at random (u, v) of a random cascade, at depths across the map's range, with
// random normals facing the light (the normal offset moves them 1.5 texels along it).
void check_pcf(const SceneRun& run, MapKind kind, int cascades, int radius, size_t n, uint32_t seed) {
  const LightFrame light;
  GlobalUniformData g = shadow_global(cascades, light);
  g.shadow_pcf_radius = uint32_t(radius);
  const auto map = make_map(kind, 4, seed);
  Lcg rng{seed * 7919u + 1};
  std::vector<float> rec;
  std::vector<glm::vec3> wp(n), nrm(n);
  std::vector<int> cas(n);
  for (size_t i = 0; i < n; ++i) {
    cas[i] = int(rng.unit() * float(cascades));
    const glm::dvec3 w = light.world_of(cas[i], rng.in(0.02f, 0.98f), rng.in(0.02f, 0.98f), rng.in(0.2f, 0.85f));
    wp[i] = glm::vec3(w);
    nrm[i] = glm::vec3(glm::normalize(-light.f + glm::dvec3(rng.in(-0.6f, 0.6f), rng.in(-0.6f, 0.6f), rng.in(-0.6f, 0.6f))));
    rec.insert(rec.end(), {wp[i].x, wp[i].y, wp[i].z, float(cas[i]), nrm[i].x, nrm[i].y, nrm[i].z, 0.0f});
  }
  const auto out = run_compute(run, "sample_shadow_pcf on a shadow map",
                               "vec4 a = q[2 * i], b = q[2 * i + 1]; r[i] = sample_shadow_pcf(a.xyz, b.xyz, int(a.w));",
                               map, g, rec, n, 1);
  Judgement J = check_judgement(run);
  const int bits = sub_texel_bits(run.ctx);
  // The allowed sets on every core, then judged in sample order. Not kept per process (as the
  // PCSS scenes' are): a key holds the map's bytes, and 32 keys of a 1 MiB map cost ~0.1 s of
  // fresh pages here, more than the sets themselves.
  std::vector<Interval> allowed(n);
  parallel_parts(n, 64, [&](unsigned, size_t a, size_t b) {
    for (size_t i = a; i < b; ++i) allowed[i] = ref::sample_shadow_pcf(map, g, wp[i], nrm[i], cas[i], bits);
  });
  for (size_t i = 0; i < n; ++i)
    judge_value(J, i, 0, {wp[i].x, wp[i].y, wp[i].z, nrm[i].x, nrm[i].y, nrm[i].z, float(cas[i])}, out[i],
                allowed[i].v, allowed[i].lo, allowed[i].hi);
  run.into.merge(J);
}

}  // namespace sc::scene
