// Fragment kernels: the full-screen triangle covers every pixel once, gl_FragCoord is the
// pixel centre, derivatives of a linear function are its slope, and inputs come from buffers.
#include <gtest/gtest.h>

#include "harness/vulkan/fragment.h"
#include "tests/gpu_test.h"

namespace sc::testing {
namespace {

class Fragment : public GpuTest {};

FragmentKernel make(const std::string& body, uint32_t w, uint32_t h, std::vector<VkFormat> targets,
                    std::vector<BufferBinding> buffers = {}, uint32_t push = 0) {
  const auto vs = compiler().compile({"fullscreen triangle", fullscreen_triangle_vertex_source(), Stage::vertex, {}});
  const auto fs = compiler().compile({"fragment test", "#version 460\n" + body, Stage::fragment, {}});
  return FragmentKernel(gpu(), "fragment test", vs, fs, w, h, std::move(targets), std::move(buffers), {}, push);
}

TEST_F(Fragment, FragCoordIsThePixelCentreOfEveryPixel) {
  auto k = make("layout(location = 0) out vec4 o; void main() { o = vec4(gl_FragCoord.xy, 1.0, 0.0); }",
                37, 19, {VK_FORMAT_R32G32B32A32_SFLOAT});
  k.run();
  const auto t = k.target(0);
  size_t bad = 0;
  for (uint32_t y = 0; y < 19; ++y)
    for (uint32_t x = 0; x < 37; ++x) {
      const float* p = &t[(y * 37 + x) * 4];
      bad += !(p[0] == float(x) + 0.5f && p[1] == float(y) + 0.5f && p[2] == 1.0f);
    }
  EXPECT_EQ(bad, 0u) << "pixels not covered once at their centre";
}

// dFdx and dFdy are differences of neighbouring pixels (precision.md: correctly rounded); of
// f = 3x - 5y, with x and y exact pixel centres, they are exactly 3 and -5.
TEST_F(Fragment, DerivativesOfALinearFunctionAreItsSlope) {
  auto k = make("layout(location = 0) out vec4 o; void main() {\n"
                "  float f = 3.0 * gl_FragCoord.x - 5.0 * gl_FragCoord.y;\n"
                "  o = vec4(dFdx(f), dFdy(f), dFdxFine(f), dFdyCoarse(f)); }",
                16, 16, {VK_FORMAT_R32G32B32A32_SFLOAT});
  k.run();
  const auto t = k.target(0);
  for (size_t i = 0; i < 256; ++i) {
    ASSERT_EQ(t[4 * i], 3.0f) << "pixel " << i;
    ASSERT_EQ(t[4 * i + 1], -5.0f) << "pixel " << i;
    ASSERT_EQ(t[4 * i + 2], 3.0f) << "pixel " << i;
    ASSERT_EQ(t[4 * i + 3], -5.0f) << "pixel " << i;
  }
}

TEST_F(Fragment, InputsFromBuffersAndSeveralTargets) {
  const uint32_t w = 8, h = 4;
  Buffer in = storage_buffer<float>(gpu(), w * h);
  for (uint32_t i = 0; i < w * h; ++i) in.as<float>()[i] = float(i) * 0.25f;
  auto k = make("layout(std430, set = 3, binding = 0) readonly buffer In { float x[]; };\n"
                "layout(push_constant) uniform P { uint width; } p;\n"
                "layout(location = 0) out float a; layout(location = 1) out vec4 b;\n"
                "void main() { uint i = uint(gl_FragCoord.y) * p.width + uint(gl_FragCoord.x);\n"
                "  a = x[i] * 2.0; b = vec4(x[i], 0.0, 0.0, 1.0); }",
                w, h, {VK_FORMAT_R32_SFLOAT, VK_FORMAT_R32G32B32A32_SFLOAT}, {{0, &in, false, 3}}, 4);
  k.run(push_bytes(w));
  for (uint32_t i = 0; i < w * h; ++i) {
    ASSERT_EQ(k.target(0)[i], float(i) * 0.5f);
    ASSERT_EQ(k.target(1)[4 * i], float(i) * 0.25f);
  }
}

}  // namespace
}  // namespace sc::testing
