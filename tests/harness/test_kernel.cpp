// The compute kernel runner: storage and uniform buffers, push constants, counts that are not
// a multiple of the workgroup, and grids larger than one dimension of workgroups allows.
#include <gtest/gtest.h>

#include "harness/core/error.h"
#include "harness/vulkan/compute.h"
#include "tests/gpu_test.h"

namespace sc::testing {
namespace {

class Kernel : public GpuTest {};

std::vector<uint32_t> compile(const std::string& body) {
  return compiler().compile({"kernel test", "#version 460\nlayout(local_size_x = 256) in;\n" + body,
                             Stage::compute, {}});
}

TEST_F(Kernel, BuffersUniformsAndPushConstants) {
  const auto spirv = compile(R"(
    layout(std430, binding = 0) readonly buffer In { float x[]; };
    layout(std430, binding = 1) writeonly buffer Out { float y[]; };
    layout(std140, binding = 2) uniform U { float scale; } u;
    layout(push_constant) uniform P { uint count; float offset; } p;
    void main() {
      uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * 256u;
      if (i >= p.count) return;
      y[i] = x[i] * u.scale + p.offset;
    })");
  const size_t n = 1000;  // not a multiple of 256: the tail must be guarded, not overrun
  Buffer in = storage_buffer<float>(gpu(), n);
  Buffer out = storage_buffer<float>(gpu(), n + 16);
  Buffer ubo = uniform_buffer(gpu(), 16);
  for (size_t i = 0; i < n; ++i) in.as<float>()[i] = float(i);
  for (auto& v : out.as<float>()) v = -1.0f;
  ubo.as<float>()[0] = 2.0f;
  ComputeKernel k(gpu(), "affine", spirv, {{0, &in}, {1, &out}, {2, &ubo, true}}, 8);
  struct { uint32_t count; float offset; } push{uint32_t(n), 0.5f};
  k.run(n, push_bytes(push));
  for (size_t i = 0; i < n; ++i) ASSERT_EQ(out.as<float>()[i], float(i) * 2.0f + 0.5f) << i;
  for (size_t i = n; i < n + 16; ++i) EXPECT_EQ(out.as<float>()[i], -1.0f) << "overrun at " << i;
}

TEST_F(Kernel, GridsBeyondOneDimensionOfWorkgroups) {
  const auto spirv = compile(R"(
    layout(std430, binding = 0) writeonly buffer Out { uint y[]; };
    layout(push_constant) uniform P { uint count; } p;
    void main() {
      uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * 256u;
      if (i >= p.count) return;
      y[i] = i;
    })");
  const uint64_t groups_x = gpu().limits().maxComputeWorkGroupCount[0];
  const size_t n = size_t(std::min<uint64_t>(groups_x, 1u << 16) * 256 + 777);
  Buffer out = storage_buffer<uint32_t>(gpu(), n);
  ComputeKernel k(gpu(), "iota", spirv, {{0, &out}}, 4);
  const uint32_t count = uint32_t(n);
  k.run(n, push_bytes(count));
  const auto y = out.as<uint32_t>();
  size_t wrong = 0;
  for (size_t i = 0; i < n; ++i) wrong += y[i] != i;
  EXPECT_EQ(wrong, 0u) << "of " << n;
}

TEST_F(Kernel, TwoSubmissionsInFlight) {
  const auto spirv = compile(R"(
    layout(std430, binding = 0) buffer Out { uint y[]; };
    layout(push_constant) uniform P { uint base; uint count; } p;
    void main() {
      uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * 256u;
      if (i >= p.count) return;
      y[p.base + i] = p.base + i + 1u;
    })");
  Buffer out = storage_buffer<uint32_t>(gpu(), 2048);
  ComputeKernel k(gpu(), "halves", spirv, {{0, &out}}, 8);
  const uint32_t first[2] = {0, 1024}, second[2] = {1024, 1024};
  const int a = k.submit(1024, push_bytes(first));
  const int b = k.submit(1024, push_bytes(second));
  EXPECT_THROW(k.submit(1, push_bytes(first)), Error);  // a third would overwrite a live slot
  k.wait(a);
  k.wait(b);
  for (uint32_t i = 0; i < 2048; ++i) ASSERT_EQ(out.as<uint32_t>()[i], i + 1);
}

}  // namespace
}  // namespace sc::testing
