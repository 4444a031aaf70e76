// The dashboard (harness/report/dashboard.h): its panels, charts and golden images from a history made
// by hand, and the page of two real runs in headless Chromium, which must load it with no
// console error and find every function's panel and charts.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>

#include "harness/report/dashboard.h"
#include "harness/core/error.h"
#include "harness/report/gate.h"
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

// --- against the baseline (issue 16) ---------------------------------------------------

json& record(json& d, const std::string& id) {
  for (auto& f : d["functions"])
    if (f["id"] == id) return f;
  throw std::runtime_error("no " + id);
}

// A deliberate regression: `id` fails 1234 values, its max ULP 40000, with a worst input.
void regress(json& d, const std::string& id) {
  json& f = record(d, id);
  f["verdict"] = "fail";
  f["failed"] = 1234;
  f["stats"]["max_ulp"] = 40000;
  f["stats"]["p999_ulp"] = 9000;
  f["worst"] = {{{"inputs", {{"NdotV", "0x3f000000"}, {"roughness", "0x3e800000"}}},
                 {"gpu", "0x3f100000"},
                 {"reference", 0.5},
                 {"allowed", {"0x3f000000", "0x3f000004"}},
                 {"ulps_from_reference", 40000},
                 {"component", 0}}};
}

void write_baseline(const fs::path& dir, const json& results) {
  fs::create_directories(dir);
  std::ofstream(dir / (driver_key(results) + ".json")) << make_baseline(results, nullptr).dump(2);
}

std::string between(const std::string& text, const std::string& from, const std::string& to) {
  const size_t a = text.find(from);
  if (a == std::string::npos) return {};
  const size_t b = text.find(to, a);
  return text.substr(a, b == std::string::npos ? std::string::npos : b - a);
}

// The section comes first and lists, per driver, what the gate finds against the baseline:
// worse, better, new, then the baseline's functions with no result; each with baseline -> now,
// its worst input and a link to its panel. A driver without a baseline says so.
TEST(Dashboard, TheChangedSectionComesFirstWithWhatGotWorseBetterNewAndMissing) {
  TempDir tmp;
  const fs::path baselines = tmp.path() / "baseline";
  json before = doc("MESA_LLVMPIPE", "2026-12-12T10:00:00Z",
                    {{"D_GGX", 2807}, {"F_Schlick", 81}, {"V_SmithGGX", 12}, {"gone_fn", 3}});
  write_baseline(baselines, before);
  json now = doc("MESA_LLVMPIPE", "2026-12-12T11:00:00Z", {{"D_GGX", 100}, {"F_Schlick", 81}, {"V_SmithGGX", 12},
                                                          {"new_fn", 5}});
  regress(now, "V_SmithGGX");
  History h(tmp.path() / "h.sqlite");
  h.record(now, "run");
  h.record(doc("NVIDIA_PROPRIETARY", "2026-12-12T11:05:00Z", {{"D_GGX", 7}}), "nv.json");
  DashboardOptions o{tmp.path() / "no-golden"};
  o.baseline_dir = baselines;
  const std::string html = read_text(write_dashboard(h, tmp.path() / "out", o));

  const size_t section = html.find("<section class=\"changes\" id=\"changes\"><h2>Changed since the baseline</h2>");
  ASSERT_NE(section, std::string::npos) << html;
  EXPECT_LT(section, html.find("<table class=\"summary\"")) << "the section comes before the summary";
  const std::string lava = between(html, "<div class=\"driver-changes\" data-driver=\"MESA_LLVMPIPE\">", "</div>\n");
  ASSERT_FALSE(lava.empty()) << html;
  // The order: worse, better, new, missing.
  const size_t worse = lava.find("<h4 class=\"worse\">Worse (1)</h4>"), better = lava.find("<h4 class=\"better\">Better (1)"),
               added = lava.find("<h4 class=\"new\">New (not in the baseline) (1)"),
               missing = lava.find("<h4 class=\"missing\">Missing: in the baseline, no result recorded (1)");
  ASSERT_NE(worse, std::string::npos) << lava;
  ASSERT_NE(better, std::string::npos) << lava;
  ASSERT_NE(added, std::string::npos) << lava;
  ASSERT_NE(missing, std::string::npos) << lava;
  EXPECT_LT(worse, better);
  EXPECT_LT(better, added);
  EXPECT_LT(added, missing);
  // The worse one: what changed, the rule it broke, its worst input, the link to its column.
  const std::string entry = between(lava, "<li class=\"change worse\" data-function=\"V_SmithGGX\"", "</li>");
  ASSERT_FALSE(entry.empty()) << lava;
  EXPECT_NE(entry.find("<a href=\"#fn-V_SmithGGX--MESA_LLVMPIPE\">V_SmithGGX</a>"), std::string::npos) << entry;
  for (const char* what : {"verdict pass → <b>fail</b>", "max ULP 12 → <b>40000</b>", "p99.9 6 → <b>9000</b>",
                           "failed 0 → <b>1234</b>", "broke: verdict pass → fail",
                           "max ULP 12 → 40000 (+39988 ULP, slack 1)",
                           "worst input (outside the allowed set): <code>V_SmithGGX(NdotV=0x3f000000, roughness=0x3e800000)</code>",
                           "GPU <code>0x3f100000</code>", "allowed <code>[0x3f000000, 0x3f000004]</code>"})
    EXPECT_NE(entry.find(what), std::string::npos) << what << "\n" << entry;
  EXPECT_NE(between(lava, "<li class=\"change better\" data-function=\"D_GGX\"", "</li>").find("max ULP 2807 → <b>100</b>"),
            std::string::npos)
      << lava;
  EXPECT_NE(lava.find("<li class=\"change new\" data-function=\"new_fn\""), std::string::npos) << lava;
  EXPECT_NE(lava.find("<span class=\"change missing\" data-function=\"gone_fn\" title=\"baseline: pass, max 3 ULP\">"),
            std::string::npos)
      << lava;
  // Unchanged functions are not in the section.
  EXPECT_EQ(lava.find("data-function=\"F_Schlick\""), std::string::npos) << lava;
  EXPECT_NE(lava.find("3 compared, 1 worse, 1 better, 1 new, 1 in the baseline with no result recorded"), std::string::npos)
      << lava;
  // No baseline for the second driver: said so, nothing compared.
  EXPECT_NE(html.find("<p class=\"none\" data-not-compared=\"NVIDIA_PROPRIETARY\">no baseline for NVIDIA_PROPRIETARY"),
            std::string::npos)
      << html;

  // The summary's change column, and the trend's baseline line.
  EXPECT_NE(between(html, "<tr data-function=\"V_SmithGGX\">", "</tr>").find("<td class=\"change-worse\" data-v=\"0\">worse</td>"),
            std::string::npos);
  EXPECT_NE(between(html, "<tr data-function=\"D_GGX\">", "</tr>").find("<td class=\"change-better\" data-v=\"1\">better</td>"),
            std::string::npos);
  EXPECT_NE(between(html, "<tr data-function=\"D_GGX\">", "</tr>").find("<td class=\"change-none\" data-v=\"4\">no baseline</td>"),
            std::string::npos);
  EXPECT_NE(html.find("class=\"trend\" data-function=\"V_SmithGGX\" data-driver=\"MESA_LLVMPIPE\" data-points=\"1\" "
                      "data-baseline-max=\"12\""),
            std::string::npos);
  EXPECT_NE(html.find("<th class=\"sortable\" data-col=\"3\" title=\"click to sort\">max ULP</th>"), std::string::npos);

  // Without a baseline directory: said so for each driver.
  const std::string none = read_text(write_dashboard(h, tmp.path() / "out2", {tmp.path() / "no-golden"}));
  EXPECT_NE(none.find("no baseline directory was given: nothing compared"), std::string::npos);
}

// A baseline that is not one is named in the section, not a page that fails to be written.
TEST(Dashboard, ABaselineThatCannotBeComparedIsNamedInTheSection) {
  TempDir tmp;
  fs::create_directories(tmp.path() / "baseline");
  std::ofstream(tmp.path() / "baseline" / "MESA_LLVMPIPE.json") << R"({"format": "shaderconf-baseline", "version": 99})";
  History h(tmp.path() / "h.sqlite");
  h.record(doc("MESA_LLVMPIPE", "2026-12-12T10:00:00Z", {{"D_GGX", 2807}}), "run");
  DashboardOptions o{tmp.path() / "no-golden"};
  o.baseline_dir = tmp.path() / "baseline";
  const std::string html = read_text(write_dashboard(h, tmp.path() / "out", o));
  EXPECT_NE(html.find("data-not-compared=\"MESA_LLVMPIPE\">the baseline cannot be compared: "), std::string::npos) << html;
}

// Trends run against commits (short ids, the run's date where there is none), with at least
// four y ticks that fit their margin (a label such as ".01e+06" was clipped).
TEST(Dashboard, TrendsAreAgainstCommitsWithReadableTicks) {
  TempDir tmp;
  History h(tmp.path() / "h.sqlite");
  const std::vector<uint64_t> maxes = {0, 3, 2807, 1010000, 3000000000ull};
  for (size_t i = 0; i < maxes.size(); ++i) {
    json d = doc("MESA_LLVMPIPE", "2026-12-1" + std::to_string(i) + "T10:0" + std::to_string(i) + ":00Z", {{"f", maxes[i]}});
    if (i != 2) d["git"] = {{"commit", std::string(1, char('a' + i)) + "123456789abcdef0123456789abcdef0123456"},
                           {"branch", "main"}, {"dirty", i == 3}};
    h.record(d, "run");
  }
  const std::string html = read_text(write_dashboard(h, tmp.path() / "out", {tmp.path() / "no-golden"}));
  const std::string trend = between(html, "<svg class=\"trend\" data-function=\"f\"", "</svg>");
  ASSERT_FALSE(trend.empty()) << html;
  for (const char* label : {">a123456</text>", ">b123456</text>", ">12-12 10:02</text>", ">d123456+</text>", ">e123456</text>"})
    EXPECT_NE(trend.find(label), std::string::npos) << label << "\n" << trend;
  std::regex tick("class=\"tick ytick\"[^>]*>([^<]*)</text>");
  size_t n = 0;
  for (auto it = std::sregex_iterator(trend.begin(), trend.end(), tick); it != std::sregex_iterator(); ++it, ++n)
    EXPECT_TRUE(std::regex_match((*it)[1].str(), std::regex("0|[1-9][0-9]{0,3}|[1-9]e[0-9]+"))) << (*it)[1];
  EXPECT_GE(n, 4u) << trend;
  EXPECT_NE(trend.find(">1e10</text>"), std::string::npos) << "the axis reaches above 3e9: " << trend;
  // A small function's axis still has four ticks: 0, 1, 2, 5.
  h.record(doc("MESA_LLVMPIPE", "2026-12-20T10:00:00Z", {{"tiny", 1}}), "run");
  const std::string small = between(read_text(write_dashboard(h, tmp.path() / "out", {tmp.path() / "no-golden"})),
                                    "<svg class=\"trend\" data-function=\"tiny\"", "</svg>");
  for (const char* t : {">0</text>", ">1</text>", ">2</text>", ">5</text>"}) EXPECT_NE(small.find(t), std::string::npos) << small;
}

// Two drivers' histograms of a function are drawn on the same bins and counts, and each
// driver's column lists the worst inputs of its latest result.
TEST(Dashboard, DriversHistogramsShareOneScaleAndListTheirWorstInputs) {
  TempDir tmp;
  History h(tmp.path() / "h.sqlite");
  json a = doc("MESA_LLVMPIPE", "2026-12-12T10:00:00Z", {{"D_GGX", 2807}});
  record(a, "D_GGX")["histogram"] = {{"bins", {"0", "1", "2", "3-4", "5-8", "9-16", "17-32", "33-64", "65-128", "129-256"}},
                                     {"counts", {5, 0, 0, 0, 0, 0, 0, 0, 0, 3}},
                                     {"nonfinite", 0}};
  record(a, "D_GGX")["largest_errors"] = json::array();
  for (int i = 0; i < 5; ++i)
    record(a, "D_GGX")["largest_errors"].push_back(
        {{"inputs", {{"NdotH", "0x3f7ff50" + std::to_string(i)}}}, {"gpu", "0x35fff09f"}, {"reference", 1.9e-06},
         {"allowed", {"0x00000000", "0x00000000"}}, {"ulps_from_reference", 2807 - i}});
  json b = doc("NVIDIA_PROPRIETARY", "2026-12-12T10:05:00Z", {{"D_GGX", 3}});
  record(b, "D_GGX")["histogram"] = {{"bins", {"0", "1", "2", "3-4"}}, {"counts", {1000000, 10, 1, 0}}, {"nonfinite", 0}};
  h.record(a, "run");
  h.record(b, "run");
  const std::string html = read_text(write_dashboard(h, tmp.path() / "out", {tmp.path() / "no-golden"}));
  std::regex scale("<svg class=\"histogram\" data-function=\"D_GGX\" data-driver=\"([A-Z_]+)\" data-bins=\"([0-9]+)\" "
                   "data-count-top=\"([0-9e]+)\"");
  std::vector<std::string> scales;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), scale); it != std::sregex_iterator(); ++it)
    scales.push_back((*it)[2].str() + " bins, top " + (*it)[3].str());
  ASSERT_EQ(scales.size(), 2u) << html;
  EXPECT_EQ(scales[0], scales[1]) << "one scale for both drivers";
  EXPECT_EQ(scales[0], "10 bins, top 1e6") << "lavapipe's bins up to 129-256, NVIDIA's count of 10^6";
  const std::string lava = between(html, "id=\"fn-D_GGX--MESA_LLVMPIPE\"", "<h3>Max and p99.9");
  EXPECT_NE(lava.find("<div class=\"worst\" data-worst=\"3\"><h4>Worst inputs of the latest result (largest errors; no "
                      "value failed)</h4><ol><li><code>D_GGX(NdotH=0x3f7ff500)</code>: GPU <code>0x35fff09f</code>, reference "
                      "1.9e-06, 2807 ULP from it</li>"),
            std::string::npos)
      << "the first three, without the allowed set largest_errors does not record: " << lava;
  const std::string nv = between(html, "id=\"fn-D_GGX--NVIDIA_PROPRIETARY\"", "<h3>Max and p99.9");
  EXPECT_NE(nv.find("<div class=\"worst\" data-worst=\"0\">"), std::string::npos) << nv;
}


// --- triage: worst first, the run list, branches, run against run (issue 28) -----------

// A run of `fns` at `commit` on `branch`.
json at(json d, const std::string& commit, const std::string& branch) {
  d["git"] = {{"commit", commit}, {"branch", branch}, {"dirty", false}};
  return d;
}

RunOrigin origin(const std::string& branch, const std::string& change_request = {}) {
  RunOrigin o;
  o.branch = branch;
  o.change_request = change_request;
  o.commit_link = "https://github.com/o/renderer/commit/{commit}";
  return o;
}

// Ids in the order the page lists them, by a pattern whose first group is the id.
std::vector<std::string> ids_in(const std::string& html, const std::string& pattern) {
  std::vector<std::string> out;
  const std::regex re(pattern);
  for (auto it = std::sregex_iterator(html.begin(), html.end(), re); it != std::sregex_iterator(); ++it)
    out.push_back((*it)[1]);
  return out;
}

// Everywhere: what fails first, then what got worse than its baseline, the most worse first,
// then what is new, then what passes (largest error first), each tie by name.
TEST(Dashboard, WorseFunctionsComeFirstInTheSummaryThePanelsAndTheSection) {
  TempDir tmp;
  json before = doc("MESA_LLVMPIPE", "2026-12-12T10:00:00Z",
                    {{"a_same", 5}, {"b_bit_worse", 2807}, {"c_much_worse", 12}, {"d_fails", 3}, {"z_same", 90}});
  write_baseline(tmp.path() / "baseline", before);
  json now = doc("MESA_LLVMPIPE", "2026-12-12T11:00:00Z",
                 {{"a_same", 5}, {"b_bit_worse", 3100}, {"c_much_worse", 900}, {"d_fails", 3}, {"e_new", 1}, {"z_same", 90}});
  regress(now, "d_fails");
  History h(tmp.path() / "h.sqlite");
  h.record(now, "run");
  DashboardOptions o{tmp.path() / "no-golden"};
  o.baseline_dir = tmp.path() / "baseline";
  const DashboardModel m = dashboard_model(h, o);
  std::vector<std::string> order;
  for (const auto& f : m.functions) order.push_back(f.id);
  const std::vector<std::string> expected = {"d_fails", "c_much_worse", "b_bit_worse", "e_new", "z_same", "a_same"};
  EXPECT_EQ(order, expected);
  ASSERT_EQ(m.functions.size(), 6u);
  EXPECT_EQ(m.functions[0].severity, 0);
  EXPECT_EQ(m.functions[1].severity, 1);
  EXPECT_GT(m.functions[1].worse_by, m.functions[2].worse_by) << "12 -> 900 is worse than 2807 -> 3100";

  const std::string html = read_text(render_dashboard(m, tmp.path() / "out", o));
  EXPECT_EQ(ids_in(html, "<tr data-function=\"([^\"]+)\"><td data-v="), expected) << "the summary";
  EXPECT_EQ(ids_in(html, "<section class=\"panel\" id=\"fn-[^\"]+\" data-function=\"([^\"]+)\""), expected) << "the panels";
  // d_fails failed before and after its regression's verdict change: worse, and first.
  EXPECT_EQ(ids_in(html, "<li class=\"change worse\" data-function=\"([^\"]+)\""),
            (std::vector<std::string>{"d_fails", "c_much_worse", "b_bit_worse"}))
      << "the section";
}

// The run list: newest first, each with its pass and fail counts, its branch, and its commit
// linked where the run recorded how (plain text where not: a run from before, or outside CI).
TEST(Dashboard, TheRunListCountsEachRunAndLinksItsCommit) {
  TempDir tmp;
  History h(tmp.path() / "h.sqlite");
  h.record(at(doc("MESA_LLVMPIPE", "2026-12-12T10:00:00Z", {{"D_GGX", 2807}, {"F", 3}}), "1111111aaaa", "main"), "run");
  json second = at(doc("MESA_LLVMPIPE", "2026-12-12T11:00:00Z", {{"D_GGX", 2807}, {"F", 3}, {"G", 1}}), "2222222bbbb", "HEAD");
  regress(second, "F");
  h.record(second, "run", origin("fix-ggx", "12"));
  const std::string html = read_text(write_dashboard(h, tmp.path() / "out", {tmp.path() / "no-golden"}));
  const std::string list = between(html, "<table class=\"run-list\">", "</table>");
  ASSERT_FALSE(list.empty()) << html;
  const size_t newer = list.find("<tr data-run=\"2\""), older = list.find("<tr data-run=\"1\"");
  ASSERT_NE(newer, std::string::npos) << list;
  ASSERT_NE(older, std::string::npos) << list;
  EXPECT_LT(newer, older) << "newest first";
  const std::string row2 = between(list, "<tr data-run=\"2\"", "</tr>"), row1 = between(list, "<tr data-run=\"1\"", "</tr>");
  EXPECT_NE(row2.find("<a class=\"commit\" href=\"https://github.com/o/renderer/commit/2222222bbbb\"><code>2222222</code></a>"),
            std::string::npos)
      << row2;
  EXPECT_NE(row2.find("fix-ggx <small>(pull request 12)</small>"), std::string::npos) << row2;
  EXPECT_NE(row2.find("<td class=\"pass\">2</td><td class=\"fail\">1</td><td>0</td>"), std::string::npos) << row2;
  EXPECT_NE(row1.find("<code class=\"commit\">1111111</code>"), std::string::npos) << "no link recorded: " << row1;
  EXPECT_NE(row1.find("<td class=\"pass\">2</td><td class=\"\">0</td>"), std::string::npos) << row1;
  EXPECT_NE(html.find("<select id=\"branch-select\">"), std::string::npos) << "two branches: a select";
}

// --branch: that branch's runs only; a pull request's run, even of a head branch with the same
// name (a fork's main), never becomes the branch's latest. A branch judged only in pull
// requests shows those.
TEST(Dashboard, TheBranchFilterKeepsPullRequestsOutOfTheBranchsLatest) {
  TempDir tmp;
  History h(tmp.path() / "h.sqlite");
  h.record(at(doc("MESA_LLVMPIPE", "2026-12-12T10:00:00Z", {{"D_GGX", 2807}}), "1111111aaaa", "main"), "run", origin("main"));
  h.record(at(doc("MESA_LLVMPIPE", "2026-12-12T11:00:00Z", {{"D_GGX", 9999}}), "2222222bbbb", "HEAD"), "run",
           origin("main", "7"));  // a fork's pull request from its main
  h.record(at(doc("MESA_LLVMPIPE", "2026-12-12T12:00:00Z", {{"D_GGX", 7777}}), "3333333cccc", "HEAD"), "run",
           origin("fix-ggx", "8"));
  DashboardOptions o{tmp.path() / "no-golden"};
  o.branch = "main";
  const DashboardModel main = dashboard_model(h, o);
  ASSERT_EQ(main.history_runs.size(), 1u);
  EXPECT_EQ(main.history_runs[0].id, 1);
  EXPECT_EQ(main.other_branches_left_out, 2u);
  const std::string html = read_text(render_dashboard(main, tmp.path() / "main", o));
  EXPECT_NE(html.find("max 2807 ULP"), std::string::npos);
  EXPECT_EQ(html.find("9999"), std::string::npos) << "the pull request's run is main's latest";
  EXPECT_NE(html.find("Branch <b class=\"branch\">main</b> (2 runs of other branches and pull requests left out)"),
            std::string::npos)
      << html;
  o.branch = "fix-ggx";
  const DashboardModel pr = dashboard_model(h, o);
  ASSERT_EQ(pr.history_runs.size(), 1u);
  EXPECT_EQ(pr.history_runs[0].id, 3);
  o.branch.clear();
  EXPECT_EQ(dashboard_model(h, o).history_runs.size(), 3u) << "no filter: every branch";
}

// Run against run: the latest against the previous run of its branch (a run of another branch
// between them is not its previous) and against the baseline, as function, before, now, change.
TEST(Dashboard, TheLatestRunIsComparedWithThePreviousOnItsBranchAndWithTheBaseline) {
  TempDir tmp;
  json first = at(doc("MESA_LLVMPIPE", "2026-12-12T10:00:00Z", {{"D_GGX", 2807}, {"V_SmithGGX", 12}, {"F", 3}, {"old", 1}}),
                  "1111111aaaa", "main");
  write_baseline(tmp.path() / "baseline", first);
  History h(tmp.path() / "h.sqlite");
  h.record(first, "run", origin("main"));
  h.record(at(doc("MESA_LLVMPIPE", "2026-12-12T11:00:00Z", {{"D_GGX", 1}, {"V_SmithGGX", 1}, {"F", 3}}), "2222222bbbb",
              "feature"),
           "run", origin("feature"));
  json latest = at(doc("MESA_LLVMPIPE", "2026-12-12T12:00:00Z", {{"D_GGX", 2700}, {"V_SmithGGX", 12}, {"F", 3}, {"G", 4}}),
                   "3333333cccc", "main");
  regress(latest, "V_SmithGGX");
  h.record(latest, "run", origin("main"));
  DashboardOptions o{tmp.path() / "no-golden"};
  o.baseline_dir = tmp.path() / "baseline";
  const DashboardModel m = dashboard_model(h, o);
  ASSERT_EQ(m.drivers.size(), 1u);
  const RunComparison& prev = m.drivers[0].previous;
  ASSERT_TRUE(prev.problem.empty()) << prev.problem;
  ASSERT_TRUE(prev.before_run);
  EXPECT_EQ(prev.before_run->run.id, 1) << "the previous run on main, not feature's";
  std::vector<std::string> rows;
  for (const auto& d : prev.changed) rows.push_back(d.id + " " + d.change);
  EXPECT_EQ(rows, (std::vector<std::string>{"V_SmithGGX worse", "G new", "D_GGX better"}));
  EXPECT_EQ(prev.same, 1u);
  EXPECT_EQ(prev.not_run, 1u) << "old: in the previous run only";
  const RunComparison& base = m.drivers[0].baseline;
  ASSERT_TRUE(base.problem.empty()) << base.problem;
  rows.clear();
  for (const auto& d : base.changed) rows.push_back(d.id + " " + d.change);
  EXPECT_EQ(rows, (std::vector<std::string>{"V_SmithGGX worse", "G new", "D_GGX better"}));

  const std::string html = read_text(render_dashboard(m, tmp.path() / "out", o));
  const std::string table = between(html, "<div class=\"versus\" data-driver=\"MESA_LLVMPIPE\" data-versus=\"previous\">", "</div>");
  ASSERT_FALSE(table.empty()) << html;
  EXPECT_NE(table.find("<th>function</th><th>previous</th><th>now</th><th>change</th>"), std::string::npos) << table;
  EXPECT_NE(table.find("against run 1 (1111111, 2026-12-12T10:00:00Z), the previous on branch main"), std::string::npos) << table;
  const std::string v = between(table, "<tr class=\"delta-worse\" data-function=\"V_SmithGGX\">", "</tr>");
  EXPECT_NE(v.find("<span class=\"pass\">pass</span>, max 12, p99.9 6</td><td><span class=\"fail\">fail</span>, max 40000, "
                   "p99.9 9000</td><td class=\"change-worse\">pass → fail; max +39988 ULP; p99.9 +8994 ULP</td>"),
            std::string::npos)
      << v;
  EXPECT_NE(table.find("3 changed, 1 unchanged, 1 not in the latest run"), std::string::npos) << table;
  EXPECT_NE(html.find("data-versus=\"baseline\"><h4>Latest results <small>against the baseline "), std::string::npos);
}

// The page names no absolute path (the history by its name), titles the library by its own
// name, and a failing function's panel shows this run's render beside the committed one,
// each labelled.
TEST(Dashboard, NoAbsolutePathTheLibrarysNameAndThisRunsHeatmapBesideTheCommittedOne) {
  TempDir tmp;
  auto heatmap = [](const fs::path& dir) {
    fs::create_directories(dir / "images");
    std::ofstream(dir / "images" / "V_heat_ulp.png") << "png";
    std::ofstream(dir / "images" / "V_heat.json") << json{
        {"format", "shaderconf-golden-image"}, {"name", "V_heat"}, {"function", "V_SmithGGX"}, {"caption", "NdotV by roughness"},
        {"views", {{{"file", "V_heat_ulp.png"}, {"kind", "ulp"}, {"mapping", "log(1 + ulp)"}, {"lo", 0}, {"hi", 9}}}}}.dump();
  };
  heatmap(tmp.path() / "golden");
  heatmap(tmp.path() / "current");
  json now = doc("MESA_LLVMPIPE", "2026-12-12T11:00:00Z", {{"V_SmithGGX", 12}, {"F_Schlick", 3}});
  now["library_root"] = (tmp.path() / "renderer" / "shaders").string();
  regress(now, "V_SmithGGX");
  History h(tmp.path() / "h.sqlite");
  h.record(now, "run");
  DashboardOptions o{tmp.path() / "golden"};
  o.current_golden_dir = tmp.path() / "current";
  o.baseline_dir = tmp.path() / "no-baseline";
  const std::string html = read_text(write_dashboard(h, tmp.path() / "out", o));
  EXPECT_EQ(html.find(tmp.path().string()), std::string::npos) << "an absolute path in the page: " << html;
  EXPECT_NE(html.find("from <code>h.sqlite</code>"), std::string::npos);
  EXPECT_NE(html.find("<h1>shaderconf: error histograms of shaders</h1>"), std::string::npos) << "the library root's name";
  o.library_name = "renderer/shaders";
  EXPECT_NE(read_text(write_dashboard(h, tmp.path() / "out", o)).find("<title>shaderconf: error histograms of renderer/shaders</title>"),
            std::string::npos);
  const std::string failing = between(html, "<section class=\"panel\" id=\"fn-V_SmithGGX\"", "</section>");
  const std::string committed = between(failing, "<figure data-origin=\"committed\">", "</figure>");
  const std::string current = between(failing, "<figure data-origin=\"current\">", "</figure>");
  EXPECT_NE(committed.find("<img src=\"golden/images/V_heat_ulp.png\""), std::string::npos) << failing;
  EXPECT_NE(committed.find("<b class=\"origin\">committed (golden/images/V_heat_ulp.png)</b>"), std::string::npos) << committed;
  EXPECT_NE(current.find("<img src=\"current/images/V_heat_ulp.png\""), std::string::npos) << failing;
  EXPECT_NE(current.find("<b class=\"origin\">this run</b>"), std::string::npos) << current;
  EXPECT_LT(failing.find("data-origin=\"committed\""), failing.find("data-origin=\"current\"")) << "side by side";
  EXPECT_TRUE(fs::exists(tmp.path() / "out" / "current" / "images" / "V_heat_ulp.png"));
  // Without this run's render the failing panel says how to get one.
  o.current_golden_dir.clear();
  const std::string without = read_text(write_dashboard(h, tmp.path() / "out2", o));
  EXPECT_NE(without.find("data-no-current=\"V_heat\""), std::string::npos);
}


// The run's own render, kept in the history (history import --renders), beside the committed
// one in a failing function's panel, labelled with the run and its commit.
TEST(Dashboard, AFailingPanelShowsTheRunsRecordedHeatmapBesideTheCommittedOne) {
  TempDir tmp;
  for (const char* dir : {"golden", "renders"})
    for (const auto& [name, function] : {std::pair<std::string, std::string>{"V_heat", "V_SmithGGX"}, {"F_heat", "F_Schlick"}}) {
      fs::create_directories(tmp.path() / dir / "images");
      std::ofstream(tmp.path() / dir / "images" / (name + "_ulp.png")) << dir;
      std::ofstream(tmp.path() / dir / "images" / (name + ".json")) << json{
          {"format", "shaderconf-golden-image"}, {"name", name}, {"function", function}, {"caption", "x by y"},
          {"views", {{{"file", name + "_ulp.png"}, {"kind", "ulp"}, {"mapping", "log(1 + ulp)"}, {"lo", 0}, {"hi", 9}}}}}.dump();
    }
  json now = at(doc("MESA_LLVMPIPE", "2026-12-12T11:00:00Z", {{"V_SmithGGX", 12}, {"F_Schlick", 3}}), "4444444dddd", "main");
  regress(now, "V_SmithGGX");
  const fs::path db = tmp.path() / "h.sqlite", results = tmp.path() / "r.json";
  std::ofstream(results) << now.dump();
  const ToolRun imp = run_tool("history --history " + db.string() + " import " + results.string() + " --renders " +
                               (tmp.path() / "renders").string());
  ASSERT_EQ(imp.rc, 0) << imp.output;
  EXPECT_NE(imp.output.find("2 rendered images"), std::string::npos) << imp.output;
  const History h(db, History::Mode::read_only);
  const fs::path out = tmp.path() / "out";
  const std::string html = read_text(write_dashboard(h, out, {tmp.path() / "golden"}));
  const std::string failing = between(html, "<section class=\"panel\" id=\"fn-V_SmithGGX\"", "</section>");
  const std::string current = between(failing, "<figure data-origin=\"current\">", "</figure>");
  EXPECT_NE(current.find("<img src=\"current/MESA_LLVMPIPE/run-1/V_heat_ulp.png\""), std::string::npos) << failing;
  EXPECT_NE(current.find("<b class=\"origin\">this run (run 1, 4444444, MESA_LLVMPIPE)</b>"), std::string::npos) << current;
  EXPECT_NE(current.find("<span>9 ULP</span>"), std::string::npos) << "its legend from the recorded sidecar: " << current;
  EXPECT_EQ(read_text(out / "current" / "MESA_LLVMPIPE" / "run-1" / "V_heat_ulp.png"), "renders");
  EXPECT_EQ(read_text(out / "golden" / "images" / "V_heat_ulp.png"), "golden");
  EXPECT_EQ(failing.find("data-no-current"), std::string::npos);
  // A passing function shows the committed image alone, though the run's render is recorded.
  const std::string passing = between(html, "<section class=\"panel\" id=\"fn-F_Schlick\"", "</section>");
  EXPECT_NE(passing.find("<img src=\"golden/images/F_heat_ulp.png\""), std::string::npos) << passing;
  EXPECT_EQ(passing.find("data-origin=\"current\""), std::string::npos) << passing;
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

// A screenshot of the page into the build's test-results/ (beside the JUnit files, where CI
// collects artifacts); a failure to take it fails the test.
fs::path screenshot(const fs::path& page, const std::string& name, const std::string& window, const fs::path& profile) {
  fs::create_directories(test_results_dir());
  const fs::path shot = test_results_dir() / name;
  fs::remove(shot);
  const ToolRun s = chromium("--window-size=" + window + " --screenshot=" + shot.string() + " file://" + page.string(), profile);
  EXPECT_EQ(s.rc, 0) << s.output;
  EXPECT_TRUE(fs::exists(shot)) << s.output;
  return shot;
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

  const fs::path shot = screenshot(page, "dashboard.png", "1280,2400", tmp.path() / "profile2");
  EXPECT_GT(fs::file_size(shot), 10000u) << "a blank screenshot? " << shot;
  std::printf("screenshot: %s\n", shot.c_str());
}

// What the layout test measures in the page, after everything is laid out: appended to a copy
// of the page (the page itself carries no test code), read back from the dumped DOM.
const char* kLayoutProbe = R"js(
(function () {
  var root = document.documentElement, out = {width: innerWidth, height: innerHeight, scrollWidth: root.scrollWidth};
  var entry = document.querySelector('section.changes li.change.worse[data-function="V_SmithGGX"]');
  if (entry) {
    var r = entry.getBoundingClientRect();
    out.entry = {top: r.top, bottom: r.bottom, left: r.left, right: r.right, text: entry.innerText};
  }
  // Every worse function of the first driver, in the page's order, where it is laid out.
  out.worse = [];
  document.querySelectorAll('section.changes .driver-changes[data-driver="MESA_LLVMPIPE"] li.change.worse').forEach(function (e) {
    var r = e.getBoundingClientRect();
    out.worse.push({id: e.dataset.function, top: r.top, bottom: r.bottom});
  });
  // The commit links, and whether one is on the first screen.
  out.commitLinks = [];
  document.querySelectorAll('a.commit').forEach(function (a) {
    var r = a.getBoundingClientRect();
    out.commitLinks.push({href: a.href, top: r.top, bottom: r.bottom, right: r.right, inChanges: !!a.closest('section.changes')});
  });
  out.firstRow = document.querySelector('table.summary tbody tr').dataset.function;
  out.firstPanel = document.querySelector('section.panel').dataset.function;
  // Anything that reaches past the right edge of the window, and any chart text outside its chart.
  out.wide = [];
  document.querySelectorAll('body *').forEach(function (e) {
    var r = e.getBoundingClientRect();
    if (r.width > 0 && r.right > innerWidth + 0.5) out.wide.push(e.tagName + '.' + e.getAttribute('class') + ' ' + r.right);
  });
  out.clipped = [];
  document.querySelectorAll('svg text').forEach(function (t) {
    var b = t.getBBox(), box = t.ownerSVGElement.viewBox.baseVal;
    if (b.x < -0.5 || b.y < -0.5 || b.x + b.width > box.width + 0.5 || b.y + b.height > box.height + 0.5)
      out.clipped.push(t.textContent + ' in ' + t.ownerSVGElement.getAttribute('class'));
  });
  // The regressed function's drivers: their columns and charts as laid out.
  out.drivers = [];
  document.querySelectorAll('#fn-V_SmithGGX .driver').forEach(function (d) {
    var r = d.getBoundingClientRect(), svg = d.querySelector('svg.histogram');
    out.drivers.push({left: r.left, top: r.top, right: r.right, chart: svg ? svg.getBoundingClientRect().width : 0});
  });
  // The summary sorts: lavapipe's max ULP, twice (descending).
  var th = document.querySelector('table.summary th[data-col="3"]');
  th.click(); th.click();
  out.sortedFirst = document.querySelector('table.summary tbody tr').dataset.function;
  out.sortedDir = th.dataset.dir;
  root.setAttribute('data-layout', JSON.stringify(out));
})();
)js";

std::string unescape_attribute(std::string s) {
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"&quot;", "\""}, {"&lt;", "<"}, {"&gt;", ">"},
                                 {"&#39;", "'"}, {"&nbsp;", "\u00a0"}, {"&amp;", "&"}}) {
    for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
  }
  return s;
}

// Issue 16's "done when": after a deliberate regression in one function among 30 on two
// drivers, the first screen of a 1366 x 768 window names that function, what changed and its
// worst input; nothing reaches past the window's right edge, no chart label is clipped, and
// the two drivers' columns stand side by side at their charts' full width.
TEST_F(DashboardInChromium, AtALaptopWidthTheFirstScreenNamesTheRegressionAndNothingIsClipped) {
  TempDir tmp;
  std::vector<std::pair<std::string, uint64_t>> fns;
  for (const char* id : {"D_GGX", "V_SmithGGX", "F_Schlick", "Fd_Lambert"}) fns.push_back({id, 2807});
  for (int i = 0; i < 26; ++i) fns.push_back({"linearize_depth_case_" + std::to_string(i), uint64_t(i * 37)});
  json before = doc("MESA_LLVMPIPE", "2026-12-12T10:00:00Z", fns);
  before["git"] = {{"commit", "1111111aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa"}, {"branch", "main"}, {"dirty", false}};
  write_baseline(tmp.path() / "baseline", before);
  json now = before;
  now["created"] = "2026-12-13T10:00:00Z";
  now["git"]["commit"] = "2222222bbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbb";
  regress(now, "V_SmithGGX");
  // A second, smaller regression: 2807 -> 3100 ULP, still passing. It comes after V_SmithGGX's.
  record(now, "D_GGX")["stats"]["max_ulp"] = 3100;
  RunOrigin main;
  main.branch = "main";
  main.commit_link = "https://github.com/o/renderer/commit/{commit}";
  History h(tmp.path() / "h.sqlite");
  h.record(before, "run", main);
  h.record(now, "run", main);
  h.record(doc("NVIDIA_PROPRIETARY", "2026-12-13T10:05:00Z", fns), "nvidia.json");
  DashboardOptions o{tmp.path() / "no-golden"};
  o.baseline_dir = tmp.path() / "baseline";
  const fs::path page = write_dashboard(h, tmp.path() / "out", o);
  const fs::path probe = tmp.path() / "out" / "probe.html";
  std::string html = read_text(page);
  html.replace(html.rfind("</body>"), 7, std::string("<script>") + kLayoutProbe + "</script></body>");
  std::ofstream(probe) << html;

  const ToolRun dom = chromium("--window-size=1366,768 --dump-dom file://" + probe.string(), tmp.path() / "profile");
  ASSERT_EQ(dom.rc, 0) << dom.output;
  EXPECT_EQ(console_errors(dom.output), "[]");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(dom.output, m, std::regex("data-layout=\"([^\"]*)\""))) << dom.output.substr(0, 4000);
  const json layout = json::parse(unescape_attribute(m[1]));
  // The window is 1366 x 768; Chromium keeps part of its height for the browser's own bars, as
  // a laptop's browser does (625 px of page here), and the first screen is what remains.
  ASSERT_EQ(layout["width"], 1366) << layout.dump(2);
  const double screen = layout["height"].get<double>();
  ASSERT_GE(screen, 600) << layout.dump(2);
  ASSERT_LE(screen, 768) << layout.dump(2);
  EXPECT_LE(layout["scrollWidth"].get<double>(), 1366) << "the page scrolls sideways: " << layout.dump(2);
  EXPECT_TRUE(layout["wide"].empty()) << "past the right edge: " << layout["wide"].dump(2);
  EXPECT_TRUE(layout["clipped"].empty()) << "chart text outside its chart: " << layout["clipped"].dump(2);

  // The first screen: the regressed function, what changed, its worst input.
  ASSERT_TRUE(layout.contains("entry")) << "no worse entry for V_SmithGGX: " << layout.dump(2);
  const json& e = layout["entry"];
  EXPECT_GE(e["top"].get<double>(), 0);
  EXPECT_LE(e["bottom"].get<double>(), screen) << "below the first screen: " << e.dump(2);
  EXPECT_LE(e["right"].get<double>(), 1366);
  const std::string text = e["text"];
  for (const char* what : {"V_SmithGGX", "verdict pass → fail", "max ULP 2807 → 40000", "p99.9 1403 → 9000",
                           "failed 0 → 1234", "NdotV=0x3f000000", "GPU 0x3f100000", "allowed [0x3f000000, 0x3f000004]"})
    EXPECT_NE(text.find(what), std::string::npos) << what << " is not in the first screen's entry: " << text;

  // Issue 28's "done when": the first screen lists the worse functions, worst first, with
  // commit links.
  ASSERT_EQ(layout["worse"].size(), 2u) << layout["worse"].dump(2);
  EXPECT_EQ(layout["worse"][0]["id"], "V_SmithGGX") << "the worst first: " << layout["worse"].dump(2);
  EXPECT_EQ(layout["worse"][1]["id"], "D_GGX");
  for (const auto& w : layout["worse"]) EXPECT_LE(w["bottom"].get<double>(), screen) << "below the first screen: " << w.dump();
  bool linked = false;
  for (const auto& a : layout["commitLinks"])
    linked = linked || (a["inChanges"].get<bool>() && a["bottom"].get<double>() <= screen &&
                        a["href"] == "https://github.com/o/renderer/commit/2222222bbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbb");
  EXPECT_TRUE(linked) << "no link to the latest run's commit on the first screen: " << layout["commitLinks"].dump(2);
  EXPECT_EQ(layout["firstRow"], "V_SmithGGX") << "the summary, before any click, worst first";
  EXPECT_EQ(layout["firstPanel"], "V_SmithGGX") << "the panels worst first";

  // The drivers readable: side by side, each chart at least its drawn 440 px (the columns share
  // the window's width: a chart grows with its column).
  ASSERT_EQ(layout["drivers"].size(), 2u) << layout.dump(2);
  const json& d0 = layout["drivers"][0];
  const json& d1 = layout["drivers"][1];
  EXPECT_EQ(d0["top"], d1["top"]) << "the drivers are not side by side: " << layout["drivers"].dump(2);
  EXPECT_LE(d0["right"].get<double>(), d1["left"].get<double>());
  EXPECT_LE(d1["right"].get<double>(), 1366);
  EXPECT_GE(d0["chart"].get<double>(), 440);
  EXPECT_GE(d1["chart"].get<double>(), 440);
  // The page's width used: the two columns fill the window, no narrow column beside blank space.
  EXPECT_GE(d1["right"].get<double>(), 1366 - 80) << layout["drivers"].dump(2);

  // The summary sorts by a click on a header.
  EXPECT_EQ(layout["sortedFirst"], "V_SmithGGX") << "lavapipe's max ULP, descending";
  EXPECT_EQ(layout["sortedDir"], "desc");

  // The first screen as a person sees it, for the CI artifacts.
  screenshot(page, "dashboard-1366.png", "1366,768", tmp.path() / "profile2");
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
