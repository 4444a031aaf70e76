// Golden images (golden/images/, written only by `shaderconf-golden --update`): a fresh render
// of each must match its stored EXR, component by component, within that value's tolerance,
// with a budget of no failing pixel.
//
// The tolerance of a value is the width, in ULP, of the set of results the Vulkan precision
// rules allow for its formula and its input (reference/numerics/interval.h, the same set the suite's
// verdicts use): two conformant runs may return any two members of that set, so they can be
// that far apart and no farther; a driver update, another LLVM, another evaluation order or
// fusion into fma legitimately moves a value inside it. Where the set is everything
// (unconstrained) the value is not compared. The budget is 0 because the bound is per value
// and exact: a value outside it is not a conformant difference. What it catches: a relative
// change of 1e-4 in F_Schlick's pow term or in get_shading_normal's final normalisation
// (~800 ULP) fails ~60 % and ~100 % of the pixels; a change below a value's width (a few ULP
// in the BRDFs, hundreds in the normal's frame, whose allowed sets follow five dependent
// roundings) is by design one this record cannot tell from a conformant difference; the
// suite's interval judge catches it where it leaves the allowed set. The distance is counted in the float's own ULP even for unit-vector components (whose
// statistics use abs_floor), as the width is: the two are in the same units.
//
// The shadow pictures (imaging/shadow_images.cpp) take the same rule with the allowed
// ranges of reference/common/shadow.h: for PCF the range of every tap's bilinear comparison
// over the subTexelPrecisionBits weights and the rounded projection; for PCSS, built on the
// GPU's own ShadowProjData, the noise rotation over its allowed arcs, the blocker search, the
// penumbra and the 49 taps at Interval coordinates (pixels whose blocker count may or may not
// be 0 are unconstrained). Measured: a one-texel shift of the PCF grid moves 669 (radius 1) and
// 1832 (radius 3) pixels out of it, a penumbra 25 % wider moves the PCSS picture out.
// Every fresh render must also lie in its allowed sets (a non-conformant render is no record).
//
// A failure writes the actual image and a difference heatmap under the build tree's
// test-output/ and names them.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "harness/report/dashboard.h"
#include "imaging/golden.h"
#include "harness/report/history.h"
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
    int w = 0, h = 0, ch = 0;
    const auto stored = golden::read_exr(golden::golden_dir() / (g_->name + ".exr"), &w, &h, &ch);
    ASSERT_EQ(w, g_->width);
    ASSERT_EQ(h, g_->height);
    const auto actual = golden::render(gpu(), compiler(), *g_);
    EXPECT_EQ(actual.outside_allowed, 0u) << g_->name << ": the fresh render has values outside their allowed set";
    ASSERT_EQ(ch, actual.channels) << g_->name << ": the stored EXR has " << ch << " channels, " << g_->function
                                   << " returns " << actual.channels << " components (regenerate on purpose)";
    const auto c = golden::compare(stored, actual);
    if (c.passed()) return;
    const std::filesystem::path out = std::filesystem::path(SHADERCONF_BINARY_DIR) / "test-output";
    const auto actual_exr = out / (g_->name + "_actual.exr"), diff_png = out / (g_->name + "_diff.png");
    golden::write_exr(actual_exr, w, h, actual.gpu, ch);
    std::vector<double> diff(size_t(w) * size_t(h), 0.0);  // per pixel, the largest over its components
    for (size_t i = 0; i < stored.size(); ++i)
      diff[i / size_t(ch)] = std::max(diff[i / size_t(ch)], std::isfinite(stored[i]) && std::isfinite(actual.gpu[i])
                                                               ? double(ulp_distance(stored[i], actual.gpu[i]))
                                                               : INFINITY);
    golden::write_png_view(diff_png, w, h, diff, true);
    ADD_FAILURE() << g_->name << " (" << g_->caption << "): " << c.failed << " of " << c.pixels
                  << " pixels moved beyond their tolerance (budget " << c.budget << "); worst at pixel ("
                  << c.worst_x << ", " << c.worst_y << ") component " << c.worst_channel << ": golden " << c.worst_golden << " (" << hex(c.worst_golden)
                  << "), now " << c.worst_actual << " (" << hex(c.worst_actual) << "), " << c.worst_ulps
                  << " ULP apart, tolerance " << actual.tolerance[(size_t(c.worst_y) * size_t(w) + size_t(c.worst_x)) * size_t(ch) + size_t(c.worst_channel)]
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

// Every golden image is committed with its views and its sidecar, and the dashboard shows
// both views, with their legends, in the panel of the function the image belongs to.
TEST(GoldenFiles, EveryImageIsCommittedWithItsViewsAndShownInItsFunctionsPanel) {
  const auto dir = golden::golden_dir();
  nlohmann::json functions = nlohmann::json::array();
  for (const auto& g : golden::images()) {
    for (const std::string suffix : {".exr", ".png", "_ulp.png", ".json"})
      EXPECT_TRUE(std::filesystem::exists(dir / (g.name + suffix))) << g.name << suffix << ": run shaderconf-golden --update";
    ASSERT_NE(Registry::global().find(g.function), nullptr) << g.function;
    bool listed = false;
    for (const auto& f : functions) listed = listed || f["id"] == g.function;
    if (!listed)
      functions.push_back({{"id", g.function}, {"function", g.function}, {"file", "x.glsl"}, {"verdict", "pass"},
                         {"samples", 1}, {"values", 1}, {"failed", 0},
                         {"stats", {{"max_ulp", 1}, {"p999_ulp", 1}, {"nonfinite", 0}}},
                         {"histogram", {{"bins", {"0"}}, {"counts", {1}}, {"nonfinite", 0}}}});
  }
  const auto tmp = std::filesystem::path(SHADERCONF_BINARY_DIR) / "test-output" / "golden-dashboard";
  std::filesystem::remove_all(tmp);
  std::filesystem::create_directories(tmp);
  {
    History h(tmp / "h.sqlite");
    h.record({{"format", "shaderconf-results"}, {"version", 1}, {"created", "2026-12-15T00:00:00Z"},
              {"driver", {{"driver_id", "MESA_LLVMPIPE"}, {"driver_name", "llvmpipe"}, {"driver_info", "Mesa"}}},
              {"functions", functions}},
             "golden test");
    DashboardOptions o;
    o.golden_dir = dir.parent_path();  // <checkout>/golden, as `shaderconf dashboard` passes it
    std::ifstream in(write_dashboard(h, tmp / "page", o));
    const std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (const auto& g : golden::images()) {
      const size_t at = html.find("<section class=\"panel\" id=\"" + dashboard_anchor(g.function) + "\"");
      ASSERT_NE(at, std::string::npos) << g.function;
      const std::string panel = html.substr(at, html.find("</section>", at) - at);
      for (const std::string view : {".png", "_ulp.png"})
        EXPECT_NE(panel.find("<img src=\"golden/images/" + g.name + view + "\""), std::string::npos)
            << g.name << view << " is not in the panel of " << g.function;
      EXPECT_NE(panel.find("data-golden=\"" + g.name + "\""), std::string::npos) << g.name << ": no caption and legend";
    }
  }
}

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
