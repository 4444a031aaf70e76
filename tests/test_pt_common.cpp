// glsl/rt/pt_common.glsl: interpolate_hit over its scenes on lavapipe (suite/pt_common.cpp,
// through real buffer device addresses), and the file itself compiling for a ray-generation
// shader. The file is named as the library file it tests, so that `affected` maps a change of
// it, of suite/pt_common.cpp or of reference/rt/pt_common.h to interpolate_hit alone.
#include <gtest/gtest.h>

#include "harness/core/error.h"
#include "tests/gpu_test.h"

namespace sc::testing {
namespace {

class PtCommonProperty : public GpuTest {};

// The ray-tracing half: rt/pt_common.glsl with bindings.glsl's HIMALAYA_RT bindings compiles
// for a ray-generation shader (lavapipe cannot run it; the compile checks the declarations,
// the buffer references and interpolate_hit).
TEST_F(PtCommonProperty, compiles_for_ray_generation) {
  const std::string src = R"(#version 460
#define HIMALAYA_RT
#include "common/bindings.glsl"
#include "rt/pt_common.glsl"
layout(location = PT_PAYLOAD_PRIMARY) rayPayloadEXT PrimaryPayload payload;
void main() {
    HitAttributes h = interpolate_hit(geometry_infos[0], vec2(0.25), 0);
    payload.position = h.position;
    payload.hit_distance = sobol_sample(0u, 1u) + pcg_hash(1u);
    traceRayEXT(tlas, gl_RayFlagsOpaqueEXT, 0xff, 0, 0, 0, vec3(0), 0.0, vec3(0, 0, 1), 1.0, PT_PAYLOAD_PRIMARY);
}
)";
  EXPECT_NO_THROW(compiler().compile({"pt_common raygen", src, Stage::raygen, {}}));
  // Without HIMALAYA_RT the file says what it needs.
  EXPECT_THROW(compiler().compile({"pt_common compute", "#version 460\n#include \"common/bindings.glsl\"\n"
                                   "#include \"rt/pt_common.glsl\"\nlayout(local_size_x = 1) in;\nvoid main() {}\n",
                                   Stage::compute, {}}),
               Error);
}

}  // namespace
}  // namespace sc::testing
