// The dashboard (harness/report/dashboard.h): its panels, charts and golden images from a history made
// by hand, and the page of two real runs in headless Chromium, which must load it with no
// console error and find every function's panel and charts.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>

#include "harness/report/dashboard.h"
#include "harness/core/error.h"
#include "harness/report/history.h"
#include "tests/tool_run.h"

namespace sc::testing {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

json doc(const std::string& driver_id, const std::string& created, const std::vector<std::pair<std::string, uint64_t>>& fns) {
  json f = json::array();
  for (const auto& [id, max] : fns)
    f.push_back({{"id", id},
                 {"function", id},
                 {"file", "common/brdf.glsl"},
                 {"samples", 1 << 20},
                 {"values", 1 << 20},
                 {"verdict", "pass"},
                 {"failed", 0},
                 {"stats", {{"max_ulp", max}, {"p999_ulp", max / 2}, {"nonfinite", 0}}},
                 {"histogram", {{"bins", {"0", "1", "2", "3-4"}}, {"counts", {100, 10, 1, 0}}, {"nonfinite", 2}}}});
  return {{"format", "shaderconf-results"},
          {"version", 1},
          {"created", created},
          {"driver", {{"driver_id", driver_id}, {"driver_name", driver_id == "MESA_LLVMPIPE" ? "llvmpipe" : "radv"},
                      {"driver_info", "Mesa 22.3.6"}}},
          {"functions", f}};
}

size_t count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// Issue 16: after a run filtered to some functions the page showed only those. Every function
// keeps its latest result, and says which run it comes from when that is not the latest.
TEST(Dashboard, AFilteredRunKeepsTheLatestResultOfEveryOtherFunction) {
  TempDir tmp;
  History h(tmp.path() / "h.sqlite");
  h.record(doc("MESA_LLVMPIPE", "2026-12-12T10:00:00Z", {{"D_GGX", 2807}, {"F_Schlick", 81}}), "run");
  h.record(doc("MESA_LLVMPIPE", "2026-12-12T11:00:00Z", {{"D_GGX", 2900}}), "run");
  const std::string html = read_text(write_dashboard(h, tmp.path() / "out", {tmp.path() / "no-golden"}));
  EXPECT_EQ(count(html, "<section class=\"panel\""), 2u) << html;
  const size_t at = html.find("<section class=\"panel\" id=\"fn-F_Schlick\"");
  ASSERT_NE(at, std::string::npos);
  const std::string panel = html.substr(at, html.find("</section>", at) - at);
  EXPECT_NE(panel.find("not in this driver's latest run (2); the latest result is run 1 of 2026-12-12T10:00:00Z"),
            std::string::npos)
      << panel;
  EXPECT_NE(panel.find("max 81 ULP"), std::string::npos) << panel;
}

// Issue 15: a record's findings (a driver's measured BC4 palette, a contract row's differences)
// are shown in its driver's column of the function's panel, each driver its own.
TEST(Dashboard, ARecordsFindingsAreShownInItsDriversColumn) {
  TempDir tmp;
  History h(tmp.path() / "h.sqlite");
  json a = doc("MESA_LLVMPIPE", "2026-12-12T10:00:00Z", {{"get_shading_normal_bc5_texture", 3}});
  a["functions"][0]["findings"] = {"BC4 palette as decoded, 6-value mode: 5: -1.600 <lavapipe>"};
  json b = doc("NVIDIA_PROPRIETARY", "2026-12-12T10:05:00Z", {{"get_shading_normal_bc5_texture", 3}});
  b["functions"][0]["findings"] = {"BC4 palette as decoded, 6-value mode: 3: -6.240"};
  h.record(a, "run");
  h.record(b, "run");
  const std::string html = read_text(write_dashboard(h, tmp.path() / "out", {tmp.path() / "no-golden"}));
  const size_t lava = html.find("id=\"fn-get_shading_normal_bc5_texture--MESA_LLVMPIPE\"");
  const size_t nv = html.find("id=\"fn-get_shading_normal_bc5_texture--NVIDIA_PROPRIETARY\"");
  ASSERT_NE(lava, std::string::npos) << html;
  ASSERT_NE(nv, std::string::npos) << html;
  const std::string lava_col = html.substr(lava, html.find("</div>", lava) - lava);
  const std::string nv_col = html.substr(nv, html.find("</div>", nv) - nv);
  EXPECT_NE(lava_col.find("<li>BC4 palette as decoded, 6-value mode: 5: -1.600 &lt;lavapipe&gt;</li>"), std::string::npos)
      << lava_col;
  EXPECT_NE(nv_col.find("<li>BC4 palette as decoded, 6-value mode: 3: -6.240</li>"), std::string::npos) << nv_col;
  EXPECT_EQ(nv_col.find("-1.600"), std::string::npos) << nv_col;
}

// A run of a tree with uncommitted changes (or outside a repository) is marked in the history;
// --committed-only leaves such runs out of the page and says how many.
TEST(Dashboard, RunsOfUncommittedTreesCanBeLeftOut) {
  TempDir tmp;
  History h(tmp.path() / "h.sqlite");
  json clean = doc("MESA_LLVMPIPE", "2026-12-12T10:00:00Z", {{"D_GGX", 2807}});
  clean["git"] = {{"commit", "0123456789abcdef0123456789abcdef01234567"}, {"branch", "main"}, {"dirty", false}};
  json dirty = doc("MESA_LLVMPIPE", "2026-12-12T11:00:00Z", {{"D_GGX", 9999}});
  dirty["git"] = {{"commit", "0123456789abcdef0123456789abcdef01234567"}, {"branch", "main"}, {"dirty", true}};
  h.record(clean, "run");
  h.record(dirty, "run");
  h.record(doc("MESA_LLVMPIPE", "2026-12-12T12:00:00Z", {{"D_GGX", 8888}}), "run");  // no repository
  const std::string all = read_text(write_dashboard(h, tmp.path() / "all", {tmp.path() / "no-golden"}));
  EXPECT_NE(all.find("3 recorded runs on 1 drivers; 1 functions"), std::string::npos) << all;
  EXPECT_NE(all.find("max 8888 ULP"), std::string::npos);
  DashboardOptions o{tmp.path() / "no-golden"};
  o.committed_only = true;
  const std::string committed = read_text(write_dashboard(h, tmp.path() / "committed", o));
  EXPECT_NE(committed.find("1 recorded runs on 1 drivers; 2 runs of uncommitted trees left out (--committed-only); "
                           "1 functions"),
            std::string::npos)
      << committed;
  EXPECT_NE(committed.find("max 2807 ULP"), std::string::npos) << committed;
  EXPECT_EQ(committed.find("9999"), std::string::npos) << committed;
  EXPECT_EQ(committed.find("8888"), std::string::npos) << committed;
}

TEST(Dashboard, OnePanelPerFunctionWithEachDriverSideBySideAndTheTrendOfEveryRun) {
  TempDir tmp;
  History h(tmp.path() / "h.sqlite");
  h.record(doc("MESA_LLVMPIPE", "2026-12-12T10:00:00Z", {{"D_GGX", 2807}, {"F<&>", 9}}), "run");
  h.record(doc("MESA_RADV", "2026-12-12T10:30:00Z", {{"D_GGX", 12}}), "radv.json");
  h.record(doc("MESA_LLVMPIPE", "2026-12-12T11:00:00Z", {{"D_GGX", 2900}, {"F<&>", 9}}), "run");
  const fs::path page = write_dashboard(h, tmp.path() / "out", {tmp.path() / "no-golden"});
  const std::string html = read_text(page);
  EXPECT_EQ(count(html, "<section class=\"panel\""), 2u);
  EXPECT_NE(html.find("<section class=\"panel\" id=\"fn-D_GGX\""), std::string::npos);
  // A name is escaped in the page and reduced to [A-Za-z0-9_-] in its anchor.
  EXPECT_NE(html.find("id=\"fn-F___\""), std::string::npos);
  EXPECT_NE(html.find("F&lt;&amp;&gt;"), std::string::npos);
  EXPECT_EQ(html.find("F<&>"), std::string::npos);
  // D_GGX: both drivers side by side; lavapipe's trend has two points per series, radv's one.
  EXPECT_NE(html.find("id=\"fn-D_GGX--MESA_LLVMPIPE\""), std::string::npos);
  EXPECT_NE(html.find("id=\"fn-D_GGX--MESA_RADV\""), std::string::npos);
  EXPECT_NE(html.find("class=\"trend\" data-function=\"D_GGX\" data-driver=\"MESA_LLVMPIPE\" data-points=\"2\""),
            std::string::npos);
  EXPECT_NE(html.find("class=\"trend\" data-function=\"D_GGX\" data-driver=\"MESA_RADV\" data-points=\"1\""),
            std::string::npos);
  EXPECT_NE(html.find("max 2900 ULP"), std::string::npos) << "the histogram is of the latest run";
  // F<&> never ran on radv: said so rather than left out.
  EXPECT_NE(html.find("never run on this driver"), std::string::npos);
  // 4 finite bins + the non-finite one.
  EXPECT_NE(html.find("<rect class=\"bar nonfinite\""), std::string::npos);
  EXPECT_NE(html.find("non-finite: 2 values"), std::string::npos);
  // Self-contained: nothing fetched from the network.
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_NE(html.find("none yet"), std::string::npos);
}

TEST(Dashboard, GoldenImagesOfAFunctionAreCopiedBesideThePageAndShown) {
  TempDir tmp;
  const fs::path golden = tmp.path() / "golden";
  fs::create_directories(golden / "D_GGX");
  fs::create_directories(golden / "MESA_LLVMPIPE");
  fs::create_directories(golden / "baseline");
  std::ofstream(golden / "D_GGX" / "heatmap.png") << "png";
  std::ofstream(golden / "MESA_LLVMPIPE" / "D_GGX_reference.svg") << "<svg xmlns='http://www.w3.org/2000/svg'/>";
  std::ofstream(golden / "D_GGXother.png") << "not D_GGX's";
  std::ofstream(golden / "baseline" / "D_GGX.png") << "baselines are not images of the page";
  History h(tmp.path() / "h.sqlite");
  h.record(doc("MESA_LLVMPIPE", "2026-12-12T10:00:00Z", {{"D_GGX", 2807}}), "run");
  const fs::path out = tmp.path() / "out";
  const std::string html = read_text(write_dashboard(h, out, {golden}));
  EXPECT_NE(html.find("<img src=\"golden/D_GGX/heatmap.png\""), std::string::npos) << html;
  EXPECT_NE(html.find("<img src=\"golden/MESA_LLVMPIPE/D_GGX_reference.svg\""), std::string::npos);
  EXPECT_EQ(html.find("D_GGXother"), std::string::npos);
  EXPECT_EQ(html.find("baseline/D_GGX.png"), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "golden" / "D_GGX" / "heatmap.png"));
}

// A sidecar attributes its views to the function it names, with its caption and legends, and
// only to it: f_long's images are not f's although their names start with "f_".
TEST(Dashboard, SidecarsAttributeGoldenImagesToTheirFunctionWithALegend) {
  TempDir tmp;
  const fs::path golden = tmp.path() / "golden";
  fs::create_directories(golden / "images");
  for (const char* f : {"f_long_heatmap.png", "f_long_heatmap_ulp.png", "f_old.png"})
    std::ofstream(golden / "images" / f) << "png";
  std::ofstream(golden / "images" / "f_long_heatmap.json") << json{
      {"format", "shaderconf-golden-image"},
      {"name", "f_long_heatmap"},
      {"function", "f_long"},
      {"caption", "x <along> y"},
      {"views",
       {{{"file", "f_long_heatmap.png"}, {"kind", "value"}, {"mapping", "linear"}, {"lo", 0}, {"hi", 1}},
        {{"file", "f_long_heatmap_ulp.png"}, {"kind", "ulp"}, {"mapping", "log(1 + ulp)"}, {"lo", 0}, {"hi", 72}}}}}.dump();
  std::ofstream(golden / "images" / "other.json") << R"({"not": "a sidecar"})";
  History h(tmp.path() / "h.sqlite");
  h.record(doc("MESA_LLVMPIPE", "2026-12-12T10:00:00Z", {{"f", 1}, {"f_long", 2}}), "run");
  const fs::path out = tmp.path() / "out";
  const std::string html = read_text(write_dashboard(h, out, {golden}));
  const size_t f_panel = html.find("<section class=\"panel\" id=\"fn-f\""),
               long_panel = html.find("<section class=\"panel\" id=\"fn-f_long\"");
  ASSERT_NE(f_panel, std::string::npos);
  ASSERT_NE(long_panel, std::string::npos);
  const size_t f_end = html.find("</section>", f_panel), long_end = html.find("</section>", long_panel);
  const std::string f_html = html.substr(f_panel, f_end - f_panel), long_html = html.substr(long_panel, long_end - long_panel);
  EXPECT_NE(long_html.find("<img src=\"golden/images/f_long_heatmap_ulp.png\""), std::string::npos) << long_html;
  EXPECT_NE(long_html.find("<img src=\"golden/images/f_long_heatmap.png\""), std::string::npos) << long_html;
  EXPECT_NE(long_html.find("data-golden-images=\"2\""), std::string::npos) << long_html;
  EXPECT_NE(long_html.find("x &lt;along&gt; y"), std::string::npos) << "the caption, escaped";
  EXPECT_NE(long_html.find("<span>72 ULP</span>"), std::string::npos) << "the heatmap's scale in its legend";
  EXPECT_EQ(f_html.find("f_long_heatmap"), std::string::npos) << "claimed by f_long's sidecar: " << f_html;
  EXPECT_NE(f_html.find("<img src=\"golden/images/f_old.png\""), std::string::npos) << "unclaimed: by its name";
  EXPECT_TRUE(fs::exists(out / "golden" / "images" / "f_long_heatmap_ulp.png"));

  // A sidecar naming a missing view is an error, not a broken image in the page.
  fs::remove(golden / "images" / "f_long_heatmap_ulp.png");
  EXPECT_THROW(write_dashboard(h, out, {golden}), Error);
}

// --- headless Chromium -----------------------------------------------------------------

std::string chromium_binary() {
  for (const char* c : {"/usr/bin/chromium", "/usr/bin/chromium-browser"})
    if (fs::exists(c)) return c;
  return {};
}

// One headless Chromium call: a fresh profile, nothing in the background that could reach
// the network, root-safe (--no-sandbox).
ToolRun chromium(const std::string& args, const fs::path& profile) {
  return run_command(chromium_binary() +
                     " --headless --no-sandbox --disable-gpu --no-first-run --disable-background-networking"
                     " --disable-component-update --disable-sync --user-data-dir=" +
                     profile.string() + " " + args);
}

// The data-console-errors attribute the page's first script keeps on <html>.
std::string console_errors(const std::string& dom) {
  std::smatch m;
  if (!std::regex_search(dom, m, std::regex("<html[^>]*data-console-errors=\"([^\"]*)\""))) return "(attribute missing)";
  return m[1];
}

class DashboardInChromium : public ::testing::Test {
 protected:
  void SetUp() override {
    if (chromium_binary().empty())
      GTEST_SKIP() << "chromium is not installed (tools/bootstrap installs it; Debian package 'chromium'): "
                      "the dashboard is not tested in a browser";
  }
};

// Two recorded runs of the suite, the dashboard of them, the page in Chromium.
TEST_F(DashboardInChromium, ThePageOfTwoRunsLoadsCleanlyWithEveryPanelAndChart) {
  TempDir tmp;
  const fs::path db = tmp.path() / "h.sqlite", out = tmp.path() / "dashboard", res = tmp.path() / "r.json";
  for (int i = 0; i < 2; ++i) {
    // The functions of brdf.glsl: the page, not the whole suite, is under test here.
    const ToolRun r = run_tool("run --filter common/brdf.glsl --history " + db.string() + " -o " + res.string());
    ASSERT_LE(r.rc, 1) << r.output;  // a failing function still has a panel
  }
  const ToolRun d = run_tool("dashboard --history " + db.string() + " -o " + out.string());
  ASSERT_EQ(d.rc, 0) << d.output;
  const fs::path page = out / "index.html";

  const ToolRun dom = chromium("--dump-dom file://" + page.string(), tmp.path() / "profile1");
  ASSERT_EQ(dom.rc, 0) << dom.output;
  EXPECT_EQ(console_errors(dom.output), "[]") << "console errors while loading " << page;

  const json latest = json::parse(read_text(res));
  const size_t n = latest["functions"].size();
  ASSERT_GT(n, 0u);
  EXPECT_NE(dom.output.find("data-panels-drawn=\"" + std::to_string(n) + "\""), std::string::npos)
      << "the page's script counts the panels with a histogram and a trend; expected " << n;
  for (const auto& f : latest["functions"]) {
    const std::string id = f["id"];
    const std::string anchor = dashboard_anchor(id);
    EXPECT_NE(dom.output.find("<section class=\"panel\" id=\"" + anchor + "\""), std::string::npos) << id;
    EXPECT_NE(dom.output.find("class=\"histogram\" data-function=\"" + id + "\""), std::string::npos) << id;
    EXPECT_NE(dom.output.find("class=\"trend\" data-function=\"" + id + "\" data-driver=\"MESA_LLVMPIPE\" data-points=\"2\""),
              std::string::npos)
        << id << ": two recorded runs are two points of its trend";
  }

  fs::create_directories(test_results_dir());
  const fs::path shot = test_results_dir() / "dashboard.png";
  fs::remove(shot);
  const ToolRun s = chromium("--window-size=1280,2400 --screenshot=" + shot.string() + " file://" + page.string(),
                             tmp.path() / "profile2");
  ASSERT_EQ(s.rc, 0) << s.output;
  ASSERT_TRUE(fs::exists(shot)) << s.output;
  EXPECT_GT(fs::file_size(shot), 10000u) << "a blank screenshot? " << shot;
  std::printf("screenshot: %s\n", shot.c_str());
}

// The check itself: a page that throws and logs an error is caught.
TEST_F(DashboardInChromium, ConsoleErrorsAreCaught) {
  TempDir tmp;
  History h(tmp.path() / "h.sqlite");
  h.record(doc("MESA_LLVMPIPE", "2026-12-12T10:00:00Z", {{"D_GGX", 2807}}), "run");
  const fs::path page = write_dashboard(h, tmp.path() / "out", {});
  std::string html = read_text(page);
  html.replace(html.find("</body>"), 7,
               "<script>console.error('deliberate'); no_such_function();</script><img src=\"missing.png\"></body>");
  std::ofstream(page, std::ios::trunc) << html;
  const ToolRun dom = chromium("--dump-dom file://" + page.string(), tmp.path() / "profile");
  ASSERT_EQ(dom.rc, 0) << dom.output;
  const std::string errors = console_errors(dom.output);
  EXPECT_NE(errors.find("console.error: deliberate"), std::string::npos) << errors;
  EXPECT_NE(errors.find("no_such_function"), std::string::npos) << errors;
}

}  // namespace
}  // namespace sc::testing
