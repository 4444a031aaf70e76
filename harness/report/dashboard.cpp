#include "harness/report/dashboard.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "harness/core/error.h"
#include "harness/report/results.h"

namespace sc {

namespace fs = std::filesystem;

namespace {

std::string esc(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string fmt(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", x);
  return buf;
}

std::string compact(uint64_t x) {
  if (x < 100000) return std::to_string(x);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", double(x));
  return buf;
}

// Short axis label of a histogram bin: its upper edge (0, 1, 2, 4, 8, ... 2^k).
std::string bin_tick(int i) {
  if (i <= 2) return std::to_string(i);
  const int k = i - 1;
  return k < 11 ? std::to_string(1u << k) : "2^" + std::to_string(k);
}

constexpr int kW = 440, kH = 170, kLeft = 44, kRight = 10, kTop = 12, kBottom = 34;

std::string histogram_svg(const HistoryFunction& f, const std::string& driver_key) {
  const size_t nb = f.counts.size() + 1;  // + non-finite
  uint64_t top = f.hist_nonfinite;
  for (auto c : f.counts) top = std::max(top, c);
  const double plot_w = kW - kLeft - kRight, plot_h = kH - kTop - kBottom;
  const double bw = plot_w / double(nb);
  const double ly = std::log10(1.0 + double(std::max<uint64_t>(top, 1)));
  std::ostringstream s;
  s << "<svg class=\"histogram\" data-function=\"" << esc(f.id) << "\" data-driver=\"" << esc(driver_key)
    << "\" width=\"" << kW << "\" height=\"" << kH << "\" viewBox=\"0 0 " << kW << " " << kH
    << "\" role=\"img\" aria-label=\"ULP error histogram of " << esc(f.id) << "\">";
  s << "<line class=\"axis\" x1=\"" << kLeft << "\" y1=\"" << kTop + plot_h << "\" x2=\"" << kW - kRight << "\" y2=\""
    << kTop + plot_h << "\"/>";
  // Count axis: decades, log scale (a histogram of 10^6 values with a tail of 5 must show both).
  for (int dec = 0; std::pow(10.0, dec) <= double(std::max<uint64_t>(top, 1)); dec += std::max(1, int(ly / 4))) {
    const double y = kTop + plot_h - plot_h * std::log10(1.0 + std::pow(10.0, dec)) / ly;
    s << "<text class=\"tick\" x=\"" << kLeft - 4 << "\" y=\"" << fmt(y + 3) << "\" text-anchor=\"end\">1e" << dec << "</text>";
  }
  for (size_t i = 0; i < nb; ++i) {
    const bool nonfinite = i + 1 == nb;
    const uint64_t c = nonfinite ? f.hist_nonfinite : f.counts[i];
    const double h = c ? plot_h * std::log10(1.0 + double(c)) / ly : 0;
    const double x = kLeft + bw * double(i);
    const std::string label = nonfinite ? "non-finite" : (i < f.bins.size() ? f.bins[i] : std::to_string(i));
    s << "<rect class=\"bar" << (nonfinite ? " nonfinite" : "") << "\" x=\"" << fmt(x + 0.5) << "\" y=\""
      << fmt(kTop + plot_h - h) << "\" width=\"" << fmt(std::max(bw - 1, 1.0)) << "\" height=\"" << fmt(h)
      << "\"><title>" << esc(label) << (nonfinite ? "" : " ULP") << ": " << c << " values</title></rect>";
    if (nonfinite || i % 4 == 0)
      s << "<text class=\"tick\" x=\"" << fmt(x + bw / 2) << "\" y=\"" << kTop + plot_h + 12 << "\" text-anchor=\"middle\">"
        << (nonfinite ? "NaN" : esc(bin_tick(int(i)))) << "</text>";
  }
  s << "<text class=\"label\" x=\"" << kLeft + plot_w / 2 << "\" y=\"" << kH - 4
    << "\" text-anchor=\"middle\">ULP from the reference (bin upper edge)</text></svg>";
  return s.str();
}

struct TrendPoint {
  const HistoryRun* run;
  const HistoryFunction* f;
};

std::string trend_svg(const std::string& id, const std::string& driver_key, const std::vector<TrendPoint>& pts) {
  const double plot_w = kW - kLeft - kRight, plot_h = kH - kTop - kBottom;
  uint64_t top = 1;
  for (const auto& p : pts) top = std::max({top, p.f->max_ulp, p.f->p999_ulp});
  // y: log2(1 + ULP), so that 0 ULP sits on the axis and every doubling is one step.
  const double ly = std::log2(1.0 + double(top));
  auto y_of = [&](uint64_t u) { return kTop + plot_h - plot_h * std::log2(1.0 + double(u)) / ly; };
  auto x_of = [&](size_t i) { return pts.size() == 1 ? kLeft + plot_w / 2 : kLeft + plot_w * double(i) / double(pts.size() - 1); };
  std::ostringstream s;
  s << "<svg class=\"trend\" data-function=\"" << esc(id) << "\" data-driver=\"" << esc(driver_key) << "\" data-points=\""
    << pts.size() << "\" width=\"" << kW << "\" height=\"" << kH << "\" viewBox=\"0 0 " << kW << " " << kH
    << "\" role=\"img\" aria-label=\"max and p99.9 ULP of " << esc(id) << " over the recorded runs\">";
  s << "<line class=\"axis\" x1=\"" << kLeft << "\" y1=\"" << kTop + plot_h << "\" x2=\"" << kW - kRight << "\" y2=\""
    << kTop + plot_h << "\"/>";
  for (uint64_t u : {uint64_t(0), top}) {
    s << "<text class=\"tick\" x=\"" << kLeft - 4 << "\" y=\"" << fmt(y_of(u) + 3) << "\" text-anchor=\"end\">" << compact(u)
      << "</text>";
  }
  for (const auto& [series, get] :
       {std::pair<std::string, uint64_t HistoryFunction::*>{"max", &HistoryFunction::max_ulp},
        std::pair<std::string, uint64_t HistoryFunction::*>{"p999", &HistoryFunction::p999_ulp}}) {
    s << "<polyline class=\"series " << series << "\" points=\"";
    for (size_t i = 0; i < pts.size(); ++i) s << (i ? " " : "") << fmt(x_of(i)) << "," << fmt(y_of(pts[i].f->*get));
    s << "\"/>";
    for (size_t i = 0; i < pts.size(); ++i) {
      const auto& r = *pts[i].run;
      s << "<circle class=\"pt " << series << "\" data-run=\"" << r.id << "\" cx=\"" << fmt(x_of(i)) << "\" cy=\""
        << fmt(y_of(pts[i].f->*get)) << "\" r=\"3.5\"><title>run " << r.id << ", " << esc(r.created) << ", "
        << esc(r.commit.substr(0, 10)) << (r.dirty ? "+dirty" : "") << ": " << (series == "max" ? "max " : "p99.9 ")
        << (pts[i].f->*get) << " ULP, " << esc(pts[i].f->verdict) << "</title></circle>";
    }
  }
  s << "<text class=\"label\" x=\"" << kLeft + plot_w / 2 << "\" y=\"" << kH - 4
    << "\" text-anchor=\"middle\">recorded runs, oldest to latest (" << pts.size() << ")</text>";
  s << "<g class=\"legend\"><line class=\"series max\" x1=\"" << kW - 150 << "\" y1=\"10\" x2=\"" << kW - 134
    << "\" y2=\"10\"/><text x=\"" << kW - 130 << "\" y=\"13\">max</text><line class=\"series p999\" x1=\"" << kW - 90
    << "\" y1=\"10\" x2=\"" << kW - 74 << "\" y2=\"10\"/><text x=\"" << kW - 70 << "\" y=\"13\">p99.9</text></g></svg>";
  return s.str();
}

bool is_image(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".svg" || e == ".webp" || e == ".gif";
}

// A golden image's JSON sidecar (imaging/golden.h writes them): the function it
// shows, its caption, and each PNG view with its scale, the legend drawn under it.
struct GoldenView {
  fs::path file;  // relative to the golden directory
  std::string kind, mapping, ramp;
  double lo = 0, hi = 0;
};
struct GoldenSidecar {
  std::string name, function, caption;
  std::vector<GoldenView> views;
};

bool under_baseline(const fs::path& rel) { return rel.begin() != rel.end() && *rel.begin() == "baseline"; }

// Every sidecar under the golden directory (baseline/ aside). A file that is not one (another
// JSON, or unreadable) is not a sidecar; a sidecar that names a missing view is an error, as a
// broken image in the page would be.
std::vector<GoldenSidecar> golden_sidecars(const fs::path& golden) {
  std::vector<GoldenSidecar> out;
  std::error_code ec;
  if (golden.empty() || !fs::is_directory(golden, ec)) return out;
  for (auto it = fs::recursive_directory_iterator(golden, ec); it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (ec) break;
    const fs::path rel = fs::relative(it->path(), golden, ec);
    if (under_baseline(rel) || !it->is_regular_file(ec) || it->path().extension() != ".json") continue;
    std::ifstream in(it->path());
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded() || !j.is_object() || j.value("format", "") != "shaderconf-golden-image") continue;
    GoldenSidecar s{j.value("name", ""), j.value("function", ""), j.value("caption", ""), {}};
    for (const auto& v : j.value("views", nlohmann::json::array())) {
      GoldenView gv{rel.parent_path() / v.value("file", ""), v.value("kind", ""), v.value("mapping", ""),
                    v.value("ramp", ""), v.value("lo", 0.0), v.value("hi", 0.0)};
      if (!fs::is_regular_file(golden / gv.file, ec))
        throw Error("golden sidecar " + (golden / rel).string() + " names " + gv.file.string() + ", which is missing");
      s.views.push_back(std::move(gv));
    }
    out.push_back(std::move(s));
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  return out;
}

// Other golden images of `id` (no sidecar claims them), relative to the golden directory.
std::vector<fs::path> golden_images(const fs::path& golden, const std::string& id, const std::set<fs::path>& claimed) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (golden.empty() || !fs::is_directory(golden, ec)) return out;
  for (auto it = fs::recursive_directory_iterator(golden, ec); it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (ec) break;
    const fs::path rel = fs::relative(it->path(), golden, ec);
    if (under_baseline(rel) || claimed.count(rel)) continue;
    if (!it->is_regular_file(ec) || !is_image(it->path())) continue;
    const std::string name = it->path().filename().string();
    bool mine = name.size() > id.size() && name.compare(0, id.size(), id) == 0 &&
                (name[id.size()] == '.' || name[id.size()] == '_' || name[id.size()] == '-');
    for (const auto& part : rel.parent_path()) mine = mine || part == id;
    if (mine) out.push_back(rel);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

// The legend of one view: the colour ramp from lo to hi and the mapping between.
std::string legend_html(const GoldenView& v) {
  std::ostringstream s;
  const bool ulp = v.kind == "ulp";
  // The heatmap's ramp (black, red, yellow, white at thirds of the mapped range) or grey.
  const std::string ramp = ulp ? "linear-gradient(to right,#000,#f00,#ff0,#fff)" : "linear-gradient(to right,#000,#fff)";
  s << "<div class=\"legend-bar\" data-kind=\"" << esc(v.kind) << "\"><span>" << esc(num(v.lo)) << (ulp ? " ULP" : "")
    << "</span><i style=\"background:" << ramp << "\"></i><span>" << esc(num(v.hi)) << (ulp ? " ULP" : "")
    << "</span> <small>" << esc(v.mapping) << (v.ramp.empty() ? "" : "; " + v.ramp) << "</small></div>";
  return s.str();
}

const char* kStyle = R"css(
body{font:14px/1.4 system-ui,sans-serif;margin:1.5em;color:#222;background:#fafafa}
h1{font-size:1.4em} h2{font-size:1.15em;margin:0 0 .3em} h3{font-size:1em;margin:.2em 0}
table.summary{border-collapse:collapse;margin-bottom:1.5em} .summary td,.summary th{border:1px solid #ccc;padding:2px 8px;text-align:right}
.summary td:first-child,.summary th:first-child{text-align:left}
.panel{background:#fff;border:1px solid #ddd;border-radius:6px;padding:1em;margin:0 0 1.2em}
.panel:target{outline:3px solid #e8a33d}
.findings{font-size:.9em;margin:.3em 0;padding-left:1.2em;overflow-wrap:anywhere}
.drivers{display:flex;flex-wrap:wrap;gap:1.2em}
.driver{border-left:3px solid #9ab;padding-left:.8em}
.pass{color:#17702a} .fail,.error,.flaky{color:#b3261e;font-weight:bold}
svg{display:block;background:#fff} .axis{stroke:#444} .tick{font-size:9px;fill:#555} .label{font-size:10px;fill:#333}
.bar{fill:#4a78b0} .bar.nonfinite{fill:#c0392b}
.series{fill:none;stroke-width:1.5} .series.max{stroke:#b3261e} .series.p999{stroke:#4a78b0;stroke-dasharray:4 3}
.pt.max{fill:#b3261e} .pt.p999{fill:#4a78b0} .legend text{font-size:10px}
.golden img{max-width:320px;border:1px solid #ccc;margin-right:.5em;image-rendering:pixelated} .none{color:#777;font-style:italic}
.golden figure{display:inline-block;vertical-align:top;margin:0 1em .8em 0;max-width:340px} .golden .set{margin-bottom:.6em}
.legend-bar{font-size:11px;display:flex;align-items:center;gap:4px;flex-wrap:wrap} .legend-bar i{display:inline-block;width:120px;height:10px;border:1px solid #999}
#filter{margin-bottom:1em;padding:3px 6px}
)css";

// First in the page: catches everything after it.
const char* kErrorCapture = R"js(
(function () {
  var root = document.documentElement, errors = [];
  function note(m) { errors.push(String(m)); root.setAttribute('data-console-errors', JSON.stringify(errors)); }
  root.setAttribute('data-console-errors', '[]');
  window.addEventListener('error', function (e) {
    if (e.target && e.target !== window) note('failed to load ' + (e.target.src || e.target.href || e.target.tagName));
    else note('error: ' + e.message + ' at ' + e.filename + ':' + e.lineno);
  }, true);
  window.addEventListener('unhandledrejection', function (e) { note('unhandled rejection: ' + e.reason); });
  var original = console.error;
  console.error = function () { note('console.error: ' + Array.prototype.join.call(arguments, ' ')); return original.apply(console, arguments); };
})();
)js";

// Last in the page: the filter box, and a count of the panels that were drawn.
const char* kPanelScript = R"js(
(function () {
  var panels = document.querySelectorAll('section.panel');
  var drawn = 0;
  panels.forEach(function (p) { if (p.querySelector('svg.histogram') && p.querySelector('svg.trend')) drawn++; });
  document.documentElement.setAttribute('data-panels-drawn', String(drawn));
  var box = document.getElementById('filter');
  box.addEventListener('input', function () {
    var q = box.value.toLowerCase();
    panels.forEach(function (p) { p.style.display = p.id.toLowerCase().indexOf(q) >= 0 || p.dataset.file.toLowerCase().indexOf(q) >= 0 ? '' : 'none'; });
  });
})();
)js";

}  // namespace

fs::path write_dashboard(const History& history, const fs::path& out_dir, const DashboardOptions& options) {
  std::vector<HistoryRun> runs = history.runs();
  const size_t recorded = runs.size();
  if (options.committed_only)
    std::erase_if(runs, [](const HistoryRun& r) { return r.dirty || r.commit.empty(); });
  const size_t left_out = recorded - runs.size();
  const std::vector<HistoryFunction> rows = history.all_functions();
  std::map<int64_t, std::vector<const HistoryFunction*>> by_run;
  for (const auto& f : rows) by_run[f.run_id].push_back(&f);

  // Drivers in order of first appearance; each one's runs oldest first.
  std::vector<std::string> drivers;
  std::map<std::string, std::vector<const HistoryRun*>> runs_of;
  for (const auto& r : runs) {
    if (!runs_of.count(r.driver_key)) drivers.push_back(r.driver_key);
    runs_of[r.driver_key].push_back(&r);
  }
  // Functions: those of the latest run first, in its order, then those of every earlier run,
  // newest first. A run filtered to a few functions must not hide the others: each keeps its
  // latest result, marked with the run it comes from when that is not the driver's latest.
  std::vector<std::string> ids;
  std::map<std::string, std::string> file_of;
  auto add_ids_of = [&](const HistoryRun* r) {
    for (const auto* f : by_run[r->id]) {
      if (!file_of.count(f->id)) ids.push_back(f->id);
      file_of[f->id] = f->file;
    }
  };
  for (auto it = runs.rbegin(); it != runs.rend(); ++it) add_ids_of(&*it);

  auto latest_of = [&](const std::string& driver, const std::string& id) -> const HistoryFunction* {
    const auto& rs = runs_of[driver];
    for (auto it = rs.rbegin(); it != rs.rend(); ++it)
      for (const auto* f : by_run[(*it)->id])
        if (f->id == id) return f;
    return nullptr;
  };
  auto driver_title = [&](const std::string& d) {
    const HistoryRun* r = runs_of[d].back();
    return r->driver_name + " " + r->driver_info + " (" + d + ")";
  };

  const std::vector<GoldenSidecar> sidecars = golden_sidecars(options.golden_dir);
  std::set<fs::path> claimed;
  for (const auto& sc : sidecars)
    for (const auto& v : sc.views) claimed.insert(v.file);

  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw Error("cannot create the dashboard directory " + out_dir.string() + ": " + ec.message());

  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << esc(options.title)
    << "</title>\n<script>" << kErrorCapture << "</script>\n<style>" << kStyle << "</style></head>\n<body>\n<h1>"
    << esc(options.title) << "</h1>\n<p>" << runs.size() << " recorded runs on " << drivers.size() << " drivers; "
    << (left_out ? std::to_string(left_out) + " runs of uncommitted trees left out (--committed-only); " : std::string())
    << ids.size() << " functions. Generated " << esc(iso_time_now()) << " by <code>shaderconf dashboard</code>"
    << " from <code>" << esc(history.path().string()) << "</code>.</p>\n";
  if (runs.empty()) h << "<p class=\"none\">The history is empty: run <code>shaderconf run</code> first.</p>\n";

  // Summary: every function, its latest verdict and errors per driver, linked to its panel.
  h << "<table class=\"summary\"><tr><th>function</th>";
  for (const auto& d : drivers) h << "<th colspan=\"3\">" << esc(driver_title(d)) << "</th>";
  h << "</tr><tr><th></th>";
  for (size_t i = 0; i < drivers.size(); ++i) h << "<th>verdict</th><th>max ULP</th><th>p99.9</th>";
  h << "</tr>\n";
  for (const auto& id : ids) {
    h << "<tr><td><a href=\"#" << dashboard_anchor(id) << "\">" << esc(id) << "</a></td>";
    for (const auto& d : drivers) {
      const HistoryFunction* f = latest_of(d, id);
      if (!f) {
        h << "<td colspan=\"3\" class=\"none\">not run</td>";
        continue;
      }
      const std::string v = f->flaky ? "flaky" : f->verdict;
      h << "<td class=\"" << esc(v) << "\">" << esc(v) << "</td><td>" << compact(f->max_ulp) << "</td><td>"
        << compact(f->p999_ulp) << "</td>";
    }
    h << "</tr>\n";
  }
  h << "</table>\n<input id=\"filter\" type=\"search\" placeholder=\"filter functions\">\n";

  std::map<int64_t, std::map<std::string, std::vector<std::string>>> findings_of;
  for (const auto& id : ids) {
    h << "<section class=\"panel\" id=\"" << dashboard_anchor(id) << "\" data-function=\"" << esc(id) << "\" data-file=\""
      << esc(file_of[id]) << "\">\n<h2><a href=\"#" << dashboard_anchor(id) << "\">" << esc(id) << "</a> <small>"
      << esc(file_of[id]) << "</small></h2>\n<div class=\"drivers\">\n";
    for (const auto& d : drivers) {
      const HistoryFunction* f = latest_of(d, id);
      h << "<div class=\"driver\" id=\"" << dashboard_anchor(id) << "--" << esc(d) << "\"><h3>" << esc(driver_title(d))
        << "</h3>\n";
      if (!f) {
        h << "<p class=\"none\">never run on this driver</p></div>\n";
        continue;
      }
      if (f->run_id != runs_of[d].back()->id) {
        const HistoryRun* from = nullptr;
        for (const auto* r : runs_of[d])
          if (r->id == f->run_id) from = r;
        h << "<p class=\"stale\">not in this driver's latest run (" << runs_of[d].back()->id << "); the latest result is run "
          << f->run_id << " of " << esc(from ? from->created : std::string("?")) << "</p>\n";
      }
      const std::string v = f->flaky ? "flaky" : f->verdict;
      h << "<p><span class=\"" << esc(v) << "\">" << esc(v) << "</span>, " << f->samples << " samples, " << f->values
        << " values; max " << f->max_ulp << " ULP, p99.9 " << f->p999_ulp << ", mean " << fmt(f->mean_ulp)
        << "; non-finite mismatches " << f->nonfinite << "; " << f->failed << " failed</p>\n";
      // What the record found beside its statistics (a contract row's differences, a driver's
      // measured BC4 palette): the results document's findings, read per run once.
      auto found = findings_of.find(f->run_id);
      if (found == findings_of.end()) found = findings_of.emplace(f->run_id, history.findings(f->run_id)).first;
      if (const auto it = found->second.find(id); it != found->second.end() && !it->second.empty()) {
        h << "<ul class=\"findings\">";
        for (const auto& x : it->second) h << "<li>" << esc(x) << "</li>";
        h << "</ul>\n";
      }
      h << "<h3>Histogram of the latest run</h3>\n" << histogram_svg(*f, d) << "\n";
      std::vector<TrendPoint> pts;
      for (const auto* r : runs_of[d])
        for (const auto* g : by_run[r->id])
          if (g->id == id) pts.push_back({r, g});
      h << "<h3>Max and p99.9 over the history</h3>\n" << trend_svg(id, d, pts) << "\n</div>\n";
    }
    std::vector<const GoldenSidecar*> sets;
    for (const auto& sc : sidecars)
      if (sc.function == id) sets.push_back(&sc);
    const auto images = golden_images(options.golden_dir, id, claimed);
    size_t shown = images.size();
    for (const auto* sc : sets) shown += sc->views.size();
    h << "</div>\n<div class=\"golden\" data-golden-images=\"" << shown << "\"><h3>Golden images and heatmaps</h3>";
    if (shown == 0)
      h << "<p class=\"none\">none yet (golden/" << esc(id) << "/*.png or golden/**/" << esc(id) << "_*.png)</p>";
    auto copy_in = [&](const fs::path& rel) {
      const fs::path dst = out_dir / "golden" / rel;
      fs::create_directories(dst.parent_path(), ec);
      fs::copy_file(options.golden_dir / rel, dst, fs::copy_options::overwrite_existing, ec);
      if (ec) throw Error("cannot copy the golden image " + (options.golden_dir / rel).string() + ": " + ec.message());
      return ("golden" / rel).generic_string();
    };
    for (const auto* sc : sets) {
      h << "<div class=\"set\" data-golden=\"" << esc(sc->name) << "\"><p>" << esc(sc->caption) << "</p>";
      for (const auto& v : sc->views)
        h << "<figure><img src=\"" << esc(copy_in(v.file)) << "\" alt=\"" << esc(v.file.generic_string())
          << "\"><figcaption>" << esc(v.kind == "ulp" ? "ULP error per pixel" : "value") << ": "
          << esc(v.file.filename().string()) << legend_html(v) << "</figcaption></figure>";
      h << "</div>";
    }
    for (const auto& rel : images) {
      const std::string src = copy_in(rel);
      h << "<figure><img src=\"" << esc(src) << "\" alt=\"" << esc(rel.generic_string()) << "\"><figcaption>"
        << esc(rel.generic_string()) << "</figcaption></figure>";
    }
    h << "</div>\n</section>\n";
  }
  h << "<script>" << kPanelScript << "</script>\n</body></html>\n";
  const fs::path page = out_dir / "index.html";
  write_file_atomically(page, h.str());
  return page;
}

}  // namespace sc
