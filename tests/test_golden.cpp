// Golden images (golden/images/, written only by `shaderconf-golden --update`): a fresh render
// of each must match its stored EXR within each pixel's tolerance, the width of the allowed set
// there (two conformant results can differ by that much), with a budget of no failing pixel.
// A failure writes the actual image and a difference heatmap under the build tree's
// test-output/ and names them.
#include <gtest/gtest.h>

#include "harness/golden/golden.h"
#include "tests/gpu_test.h"

#ifndef SHADERCONF_BINARY_DIR
#define SHADERCONF_BINARY_DIR "."
#endif

namespace sc::testing {
namespace {

class GoldenImageTest : public GpuTest {
 public:
  explicit GoldenImageTest(const golden::GoldenImage* g) : g_(g) {}
  void TestBody() override {
    int w = 0, h = 0;
    const auto stored = golden::read_exr(golden::golden_dir() / (g_->name + ".exr"), &w, &h);
    ASSERT_EQ(w, g_->width);
    ASSERT_EQ(h, g_->height);
    SuiteRunner runner(gpu(), compiler());
    const auto actual = golden::render(runner, *g_);
    const auto c = golden::compare(stored, actual);
    if (c.passed()) return;
    const std::filesystem::path out = std::filesystem::path(SHADERCONF_BINARY_DIR) / "test-output";
    const auto actual_exr = out / (g_->name + "_actual.exr"), diff_png = out / (g_->name + "_diff.png");
    golden::write_exr(actual_exr, w, h, actual.gpu);
    std::vector<double> diff(stored.size());
    for (size_t i = 0; i < diff.size(); ++i)
      diff[i] = std::isfinite(stored[i]) && std::isfinite(actual.gpu[i]) ? double(ulp_distance(stored[i], actual.gpu[i])) : NAN;
    golden::write_png_view(diff_png, w, h, diff, true);
    ADD_FAILURE() << g_->name << " (" << g_->caption << "): " << c.failed << " of " << c.pixels
                  << " pixels moved beyond their tolerance (budget " << c.budget << "); worst at pixel ("
                  << c.worst_x << ", " << c.worst_y << "): golden " << c.worst_golden << " (" << hex(c.worst_golden)
                  << "), now " << c.worst_actual << " (" << hex(c.worst_actual) << "), " << c.worst_ulps
                  << " ULP apart, tolerance " << actual.tolerance[size_t(c.worst_y) * size_t(w) + size_t(c.worst_x)]
                  << " ULP\n  actual: " << actual_exr.string() << "\n  difference: " << diff_png.string();
  }

 private:
  const golden::GoldenImage* g_;
};

void register_golden_tests() {
  for (const auto& g : golden::images()) {
    const golden::GoldenImage* gp = &g;
    ::testing::RegisterTest("GoldenImage", g.name.c_str(), nullptr, nullptr, __FILE__, __LINE__,
                            [gp]() -> GpuTest* { return new GoldenImageTest(gp); });
  }
}
const bool registered [[maybe_unused]] = add_test_registrar(&register_golden_tests);

// The comparison bites: one pixel moved beyond its tolerance fails and is named.
TEST(GoldenCompare, APixelBeyondItsToleranceIsNamed) {
  golden::Rendered r;
  r.width = 4;
  r.height = 2;
  r.gpu = {1, 1, 1, 1, 1, 1, 1, 1};
  r.tolerance = std::vector<double>(8, 2.0);
  std::vector<float> stored = r.gpu;
  stored[6] = std::nextafter(std::nextafter(std::nextafter(1.0f, 2.0f), 2.0f), 2.0f);  // 3 ULP away
  const auto c = golden::compare(stored, r);
  EXPECT_FALSE(c.passed());
  EXPECT_EQ(c.failed, 1u);
  EXPECT_EQ(c.worst_x, 2);
  EXPECT_EQ(c.worst_y, 1);
  EXPECT_EQ(c.worst_ulps, 3.0);
  stored[6] = std::nextafter(std::nextafter(1.0f, 2.0f), 2.0f);  // 2 ULP: within
  EXPECT_TRUE(golden::compare(stored, r).passed());
}

}  // namespace
}  // namespace sc::testing
