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
// A failure writes the expected, actual and difference images (the difference with its colour
// scale and range) and a sidecar to the build tree's test-output/golden/<function>/ and names
// them (golden::check); `shaderconf dashboard --golden-output build/test-output/golden` shows
// them beside the committed image.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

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

std::filesystem::path comparison_root() { return std::filesystem::path(SHADERCONF_BINARY_DIR) / "test-output" / "golden"; }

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
    // On a failure the expected, actual and difference images are written where the
    // dashboard (--golden-output) and CI's artifacts find them; a pass removes old ones.
    const auto r = golden::check(comparison_root(), *g_, stored, actual);
    if (!r.comparison.passed()) ADD_FAILURE() << r.message;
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

std::vector<unsigned char> read_rgb(const std::filesystem::path& p, int* w, int* h) {
  auto in = OIIO::ImageInput::open(p.string());
  if (!in) throw std::runtime_error("cannot read " + p.string());
  *w = in->spec().width;
  *h = in->spec().height;
  std::vector<unsigned char> px(size_t(*w) * size_t(*h) * 3);
  in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, px.data());
  return px;
}

std::string read_all(const std::filesystem::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Issue 16: a failing comparison leaves the expected, actual and difference images (the
// difference with its colour scale and range drawn under it) and a sidecar, through the same
// golden::check every GoldenImage test calls; the dashboard shows them beside the committed
// image, with the difference's scale; a passing comparison removes them. The planted failure:
// one pixel of eight moved 3 ULP against a tolerance of 2. Written under test-output/
// golden-planted/, not test-output/golden/, so that no dashboard of this build's real
// comparisons shows it.
TEST(GoldenCompare, AFailedComparisonWritesExpectedActualAndDifferenceThatTheDashboardShows) {
  namespace fs = std::filesystem;
  const fs::path tmp = fs::path(SHADERCONF_BINARY_DIR) / "test-output" / "golden-planted";
  fs::remove_all(tmp);
  golden::GoldenImage g;
  g.name = "planted_heatmap";
  g.function = "D_GGX";
  g.width = 4;
  g.height = 2;
  g.caption = "a planted failure: one pixel 3 ULP away";
  g.view = golden::ValueView::linear_grey;
  golden::Rendered r;
  r.width = 4;
  r.height = 2;
  r.gpu = std::vector<float>(8, 0.5f);
  r.tolerance = std::vector<double>(8, 2.0);
  std::vector<float> stored = r.gpu;
  stored[6] = std::nextafter(std::nextafter(std::nextafter(0.5f, 1.0f), 1.0f), 1.0f);  // pixel (2, 1), 3 ULP away

  const fs::path root = tmp / "output";
  const golden::Checked c = golden::check(root, g, stored, r);
  ASSERT_FALSE(c.comparison.passed());
  EXPECT_EQ(c.files.dir, root / "D_GGX");
  for (const auto& p : {c.files.expected, c.files.actual, c.files.difference, c.files.data, c.files.sidecar}) {
    EXPECT_TRUE(fs::exists(p)) << p;
    EXPECT_NE(c.message.find(p.string()), std::string::npos) << "the failure names " << p << ": " << c.message;
  }
  EXPECT_NE(c.message.find("1 of 8 pixels moved beyond their tolerance"), std::string::npos) << c.message;

  int w = 0, h = 0;
  const auto expected = read_rgb(c.files.expected, &w, &h);
  EXPECT_EQ(w, 4);
  EXPECT_EQ(h, 2);
  const auto actual = read_rgb(c.files.actual, &w, &h);
  EXPECT_EQ(expected[0], 127) << "0.5 on the linear grey scale";
  EXPECT_EQ(actual, std::vector<unsigned char>(24, 127)) << "on the expected image's scale";
  // The difference: the picture, then the colour bar and its range under it (at least 160
  // pixels wide, so that the legend fits under a small picture).
  const auto diff = read_rgb(c.files.difference, &w, &h);
  ASSERT_EQ(w, 160);
  ASSERT_GT(h, 2 + 10 + 7);
  auto px = [&](int x, int y) {
    const size_t i = 3 * (size_t(y) * size_t(w) + size_t(x));
    return std::vector<int>{diff[i], diff[i + 1], diff[i + 2]};
  };
  EXPECT_EQ(px(2, 1), (std::vector<int>{255, 255, 255})) << "the moved pixel is the top of the scale";
  EXPECT_EQ(px(0, 0), (std::vector<int>{0, 0, 0})) << "an unmoved pixel is 0";
  EXPECT_EQ(px(0, 2 + 6), (std::vector<int>{0, 0, 0})) << "the colour bar starts at 0";
  EXPECT_EQ(px(159, 2 + 6), (std::vector<int>{255, 255, 255})) << "and ends at the top";
  size_t ink_right = 0;  // the "3 ULP" label at the right under the bar
  for (int y = 2 + 6 + 10; y < h; ++y)
    for (int x = 110; x < 160; ++x) ink_right += px(x, y) == std::vector<int>{0, 0, 0};
  EXPECT_GT(ink_right, 20u) << "no range label under the colour bar";

  const nlohmann::json side = nlohmann::json::parse(read_all(c.files.sidecar));
  EXPECT_EQ(side["format"], "shaderconf-golden-comparison");
  EXPECT_EQ(side["function"], "D_GGX");
  EXPECT_EQ(side["failed"], 1);
  ASSERT_EQ(side["views"].size(), 3u);
  EXPECT_EQ(side["views"][2]["kind"], "difference");
  EXPECT_EQ(side["views"][2]["hi"], 3.0);
  EXPECT_EQ(side["worst"]["x"], 2);
  EXPECT_EQ(side["worst"]["y"], 1);

  // The dashboard: this build's images beside the committed one of the same name.
  const fs::path committed = tmp / "golden" / "images";
  const golden::ViewScale value = golden::write_value_view(committed / (g.name + ".png"), r, g.view);
  const golden::ViewScale ulp = golden::write_png_view(committed / (g.name + "_ulp.png"), 4, 2, std::vector<double>(8, 1.0), true);
  golden::write_sidecar(committed / (g.name + ".json"), g, r, value, ulp, "planted");
  History hist(tmp / "h.sqlite");
  hist.record({{"format", "shaderconf-results"}, {"version", 1}, {"created", "2026-12-15T00:00:00Z"},
               {"driver", {{"driver_id", "MESA_LLVMPIPE"}, {"driver_name", "llvmpipe"}, {"driver_info", "Mesa"}}},
               {"functions",
                {{{"id", "D_GGX"}, {"function", "D_GGX"}, {"file", "common/brdf.glsl"}, {"verdict", "pass"},
                  {"samples", 1}, {"values", 1}, {"failed", 0}, {"stats", {{"max_ulp", 1}, {"p999_ulp", 1}, {"nonfinite", 0}}},
                  {"histogram", {{"bins", {"0"}}, {"counts", {1}}, {"nonfinite", 0}}}}}}},
              "golden test");
  DashboardOptions o;
  o.golden_dir = tmp / "golden";
  o.golden_output_dir = root;
  const fs::path page = write_dashboard(hist, tmp / "page", o);
  const std::string html = read_all(page);
  const size_t set = html.find("<div class=\"set\" data-golden=\"planted_heatmap\">");
  ASSERT_NE(set, std::string::npos) << html;
  const std::string set_html = html.substr(set, html.find("</section>", set) - set);
  const size_t mine = set_html.find("<img src=\"golden/images/planted_heatmap.png\""),
               theirs = set_html.find("<div class=\"comparison\" data-comparison=\"planted_heatmap\">");
  ASSERT_NE(mine, std::string::npos) << set_html;
  ASSERT_NE(theirs, std::string::npos) << set_html;
  EXPECT_LT(mine, theirs) << "the committed image, then this build's beside it";
  for (const char* what : {"This build's comparison failed: 1 of 8 pixels moved beyond their tolerance",
                           "<img src=\"this-run/D_GGX/planted_heatmap_expected.png\"",
                           "<img src=\"this-run/D_GGX/planted_heatmap_actual.png\"",
                           "<img src=\"this-run/D_GGX/planted_heatmap_diff.png\"",
                           "<div class=\"legend-bar\" data-kind=\"difference\"><span>0 ULP</span>", "<span>3 ULP</span>"})
    EXPECT_NE(set_html.find(what), std::string::npos) << what << "\n" << set_html;
  EXPECT_TRUE(fs::exists(tmp / "page" / "this-run" / "D_GGX" / "planted_heatmap_diff.png"));

  // A comparison that passes removes what the failure left: what lies there is this build's.
  EXPECT_TRUE(golden::check(root, g, r.gpu, r).comparison.passed());
  for (const auto& p : {c.files.expected, c.files.actual, c.files.difference, c.files.data, c.files.sidecar})
    EXPECT_FALSE(fs::exists(p)) << p << " outlived a passing comparison";
  const std::string after = read_all(write_dashboard(hist, tmp / "page2", o));
  EXPECT_EQ(after.find("data-comparison="), std::string::npos);
}

}  // namespace
}  // namespace sc::testing
