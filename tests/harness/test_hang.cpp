// A shader that never ends must fail its test within its time limit instead of hanging CI.
// In a binary of its own: after the timeout the device is still busy, so nothing else in the
// process can use it (main() then leaves with _exit, not through Mesa's thread joins).
#include <gtest/gtest.h>

#include <chrono>

#include "harness/core/error.h"
#include "harness/vulkan/compute.h"
#include "tests/gpu_test.h"

namespace sc::testing {
namespace {

TEST(HungShader, FailsWithinItsTimeLimit) {
  const auto spirv = compiler().compile({"kernel endless", R"(#version 460
    layout(local_size_x = 1) in;
    layout(std430, binding = 0) coherent buffer B { uint y[]; };
    layout(push_constant) uniform P { uint stop; } p;
    void main() {
      // Waits for a value nobody writes. Atomics on both sides: a plain load would be hoisted
      // and the loop, left without side effects, removed (NIR assumes loops terminate).
      // Lavapipe ends every loop after 65535 iterations (measured: one invocation stops with
      // y[0] == 65535, and nesting does not help: the inner loop's counter is not reset), so
      // on lavapipe the "endless" dispatch is 2^22 invocations of 65535 atomics each, about
      // 2.7e11 atomics: tens of minutes. A real GPU would spin forever.
      while (atomicAdd(y[1], 0u) != p.stop) atomicAdd(y[0], 1u);
    })", Stage::compute, {}});
  Buffer b = storage_buffer<uint32_t>(gpu(), 2);
  b.as<uint32_t>()[0] = 0;
  b.as<uint32_t>()[1] = 0;
  ComputeKernel k(gpu(), "endless", spirv, {{0, &b}}, 4, 1);
  const uint64_t invocations = uint64_t(1) << 22;
  const uint32_t stop = 1;
  const double limit = 1.0;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    k.run(invocations, push_bytes(stop), limit);
    FAIL() << "an endless loop finished: y = " << b.as<uint32_t>()[0] << ", " << b.as<uint32_t>()[1];
  } catch (const TimeoutError& e) {
    const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LT(waited, limit + 2.0);
    EXPECT_NE(std::string(e.what()).find("endless did not finish within its time limit of 1 s"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(gpu().poisoned());
}

}  // namespace
}  // namespace sc::testing
