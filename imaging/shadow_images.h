// Golden images of glsl/common/shadow.glsl's texture functions on the synthetic occluder scene
// of suite/scenes/shadow_scene.h, rendered in fragment kernels (harness/vulkan/fragment.h): a receiver plane
// viewed from above (along the light), each pixel one shadow-map texel.
#pragma once

#include "harness/compile/compiler.h"
#include "harness/vulkan/context.h"
#include "imaging/golden.h"

namespace sc::golden {

// sample_shadow_pcf of the occluder scene at this radius, judged per pixel against
// reference/common/shadow.h's allowed range.
Rendered shadow_pcf_image(Context& ctx, Compiler& compiler, int radius);
// sample_shadow_pcss of the same scene (prepare_shadow_proj's derivatives, the per-pixel
// rotation of gl_FragCoord), judged against the allowed range described in the .cpp.
Rendered shadow_pcss_image(Context& ctx, Compiler& compiler);

}  // namespace sc::golden
