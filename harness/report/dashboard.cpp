#include "harness/report/dashboard.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>

#include "harness/core/error.h"
#include "harness/report/gate.h"
#include "harness/report/junit.h"
#include "harness/report/results.h"
#include "harness/report/schema.h"

namespace sc {

namespace fs = std::filesystem;

namespace {

// The page's text is escaped as the JUnit's is (one escaper: they had come to differ, &#39;
// against &apos;), HTML5 reading XML's character references the same.
std::string esc(const std::string& s) { return xml_escape(s); }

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

constexpr int kW = 440, kH = 170, kLeft = 50, kRight = 12, kTop = 14, kBottom = 34;
constexpr double kPlotW = kW - kLeft - kRight, kPlotH = kH - kTop - kBottom;

// A count or ULP axis on log(1 + v), so that 0 sits on the axis and a tail of 5 values shows
// beside a peak of 10^6 (the base cancels: histograms and trends share it). Its ticks are the
// densest of 1-2-5, every decade, every second decade, ... that gives at most 7, so there are
// at least 4 (the axis reaches at least 4), and the top is the first tick at or above the
// largest value: every tick is a round number that a reader can read off.
struct LogAxis {
  double top = 1;
  std::vector<double> ticks;
  double frac(double v) const { return std::log1p(std::max(v, 0.0)) / std::log1p(top); }
  double y(double v) const { return kTop + kPlotH - kPlotH * frac(v); }
};

LogAxis log_axis(double largest) {
  largest = std::max(largest, 4.0);
  for (int step = 0;; ++step) {
    LogAxis a;
    a.ticks = {0};
    static constexpr double k125[] = {1, 2, 5};
    for (int i = 0; a.ticks.back() < largest; ++i)
      a.ticks.push_back(step == 0 ? k125[i % 3] * std::pow(10.0, i / 3) : std::pow(10.0, step * i));
    a.top = a.ticks.back();
    if (a.ticks.size() <= 7) return a;
  }
}

// "0", "20", "5000", then "1e4", "2e5", ...: never wider than the axis margin.
std::string tick_label(double v) {
  if (v < 1e4) return std::to_string(uint64_t(std::llround(v)));
  const int e = int(std::floor(std::log10(v) + 1e-9));
  return std::to_string(std::llround(v / std::pow(10.0, e))) + "e" + std::to_string(e);
}

// The y ticks and their grid lines. On a tall axis 0 and 1 are close: a label that would
// overlap the one below it is left out (its grid line stays).
std::string y_axis_svg(const LogAxis& a) {
  std::ostringstream s;
  double last = 1e9;
  for (double v : a.ticks) {
    const double y = a.y(v);
    s << "<line class=\"grid\" x1=\"" << kLeft << "\" y1=\"" << fmt(y) << "\" x2=\"" << kW - kRight << "\" y2=\"" << fmt(y)
      << "\"/>";
    if (last - y < 10) continue;
    last = y;
    s << "<text class=\"tick ytick\" x=\"" << kLeft - 4 << "\" y=\"" << fmt(y + 3) << "\" text-anchor=\"end\">"
      << tick_label(v) << "</text>";
  }
  s << "<line class=\"axis\" x1=\"" << kLeft << "\" y1=\"" << kTop + kPlotH << "\" x2=\"" << kW - kRight << "\" y2=\""
    << kTop + kPlotH << "\"/><line class=\"axis\" x1=\"" << kLeft << "\" y1=\"" << kTop << "\" x2=\"" << kLeft
    << "\" y2=\"" << kTop + kPlotH << "\"/>";
  return s.str();
}

// One scale for every driver's histogram of a function: the same bins (up to the last one any
// driver has a value in, so that the plot is not 30 empty bins wide) and the same count axis.
struct HistogramScale {
  size_t bins = 1;  // finite bins shown; the non-finite bar follows
  std::vector<std::string> labels;
  LogAxis counts;
};

HistogramScale histogram_scale(const std::vector<const HistoryFunction*>& latest) {
  HistogramScale h;
  size_t widest = 1, used = 1;
  uint64_t top = 0;
  for (const auto* f : latest) {
    if (f->bins.size() > h.labels.size()) h.labels = f->bins;
    widest = std::max(widest, f->counts.size());
    top = std::max(top, f->hist_nonfinite);
    for (size_t i = 0; i < f->counts.size(); ++i) {
      top = std::max(top, f->counts[i]);
      if (f->counts[i]) used = std::max(used, i + 1);
    }
  }
  h.bins = std::min(widest, std::max<size_t>(used, 8));  // room for a few ticks even for an exact function
  h.counts = log_axis(double(top));
  return h;
}

std::string histogram_svg(const HistoryFunction& f, const std::string& driver_key, const HistogramScale& sc) {
  const size_t nb = sc.bins + 1;  // + non-finite
  const double bw = kPlotW / double(nb);
  std::ostringstream s;
  s << "<svg class=\"histogram\" data-function=\"" << esc(f.id) << "\" data-driver=\"" << esc(driver_key)
    << "\" data-bins=\"" << sc.bins << "\" data-count-top=\"" << tick_label(sc.counts.top) << "\" width=\"" << kW
    << "\" height=\"" << kH << "\" viewBox=\"0 0 " << kW << " " << kH << "\" role=\"img\" aria-label=\"ULP error histogram of "
    << esc(f.id) << "\">" << y_axis_svg(sc.counts);
  // A value beyond the bins shown (a driver of another bin layout) goes into the last one.
  std::vector<uint64_t> counts(sc.bins, 0);
  for (size_t i = 0; i < f.counts.size(); ++i) counts[std::min(i, sc.bins - 1)] += f.counts[i];
  const size_t every = std::max<size_t>(1, (sc.bins + 9) / 10);
  for (size_t i = 0; i < nb; ++i) {
    const bool nonfinite = i + 1 == nb;
    const uint64_t c = nonfinite ? f.hist_nonfinite : counts[i];
    const double h = kPlotH * sc.counts.frac(double(c));
    const double x = kLeft + bw * double(i);
    const std::string label = nonfinite ? "non-finite" : (i < sc.labels.size() ? sc.labels[i] : std::to_string(i));
    s << "<rect class=\"bar" << (nonfinite ? " nonfinite" : "") << "\" x=\"" << fmt(x + 0.5) << "\" y=\""
      << fmt(kTop + kPlotH - h) << "\" width=\"" << fmt(std::max(bw - 1, 1.0)) << "\" height=\"" << fmt(h)
      << "\"><title>" << esc(label) << (nonfinite ? "" : " ULP") << ": " << c << " values</title></rect>";
    if (nonfinite || i % every == 0)
      s << "<text class=\"tick\" x=\"" << fmt(x + bw / 2) << "\" y=\"" << kTop + kPlotH + 12 << "\" text-anchor=\"middle\">"
        << (nonfinite ? "NaN" : esc(bin_tick(int(i)))) << "</text>";
  }
  s << "<text class=\"label\" x=\"" << kLeft + kPlotW / 2 << "\" y=\"" << kH - 4
    << "\" text-anchor=\"middle\">ULP from the reference (bin upper edge); values, log scale</text></svg>";
  return s.str();
}

struct TrendPoint {
  const HistoryRun* run;
  const HistoryFunction* f;
};

// A run on the commit axis: its short commit ("+" for a tree with uncommitted changes), or
// where it has none the month, day and time it started.
std::string run_label(const HistoryRun& r) {
  if (!r.commit.empty()) return r.commit.substr(0, 7) + (r.dirty ? "+" : "");
  return r.created.size() >= 16 ? r.created.substr(5, 5) + " " + r.created.substr(11, 5) : r.created;
}

std::string trend_svg(const std::string& id, const std::string& driver_key, const std::vector<TrendPoint>& pts,
                      const LogAxis& axis, std::optional<uint64_t> baseline_max) {
  auto x_of = [&](size_t i) { return pts.size() == 1 ? kLeft + kPlotW / 2 : kLeft + kPlotW * double(i) / double(pts.size() - 1); };
  std::ostringstream s;
  s << "<svg class=\"trend\" data-function=\"" << esc(id) << "\" data-driver=\"" << esc(driver_key) << "\" data-points=\""
    << pts.size() << "\"";
  if (baseline_max) s << " data-baseline-max=\"" << *baseline_max << "\"";
  s << " width=\"" << kW << "\" height=\"" << kH << "\" viewBox=\"0 0 " << kW << " " << kH
    << "\" role=\"img\" aria-label=\"max and p99.9 ULP of " << esc(id) << " over the recorded runs\">" << y_axis_svg(axis);
  // The commit axis: at most one label per 90 px, the first and the last always, kept inside
  // the chart (the first from its start, the last to its end).
  const size_t most = size_t(kPlotW / 90) + 1, n = pts.size();
  std::set<size_t> labelled;
  for (size_t k = 0; k < std::min(most, n); ++k)
    labelled.insert(n <= most ? k : size_t(std::llround(double(k) * double(n - 1) / double(most - 1))));
  for (size_t i : labelled) {
    const char* anchor = n == 1 ? "middle" : i == 0 ? "start" : i + 1 == n ? "end" : "middle";
    s << "<line class=\"axis\" x1=\"" << fmt(x_of(i)) << "\" y1=\"" << kTop + kPlotH << "\" x2=\"" << fmt(x_of(i))
      << "\" y2=\"" << kTop + kPlotH + 3 << "\"/><text class=\"tick xtick\" x=\"" << fmt(x_of(i)) << "\" y=\""
      << kTop + kPlotH + 13 << "\" text-anchor=\"" << anchor << "\">" << esc(run_label(*pts[i].run)) << "</text>";
  }
  if (baseline_max) {
    const double y = axis.y(double(*baseline_max));
    s << "<line class=\"baseline\" x1=\"" << kLeft << "\" y1=\"" << fmt(y) << "\" x2=\"" << kW - kRight << "\" y2=\""
      << fmt(y) << "\"><title>the baseline's max: " << *baseline_max << " ULP</title></line>";
  }
  for (const auto& [series, get] :
       {std::pair<std::string, uint64_t HistoryFunction::*>{"max", &HistoryFunction::max_ulp},
        std::pair<std::string, uint64_t HistoryFunction::*>{"p999", &HistoryFunction::p999_ulp}}) {
    s << "<polyline class=\"series " << series << "\" points=\"";
    for (size_t i = 0; i < pts.size(); ++i) s << (i ? " " : "") << fmt(x_of(i)) << "," << fmt(axis.y(double(pts[i].f->*get)));
    s << "\"/>";
    for (size_t i = 0; i < pts.size(); ++i) {
      const auto& r = *pts[i].run;
      s << "<circle class=\"pt " << series << "\" data-run=\"" << r.id << "\" cx=\"" << fmt(x_of(i)) << "\" cy=\""
        << fmt(axis.y(double(pts[i].f->*get))) << "\" r=\"3.5\"><title>run " << r.id << ", " << esc(r.created) << ", "
        << esc(r.commit.empty() ? std::string("no commit") : r.commit.substr(0, 10)) << (r.dirty ? "+dirty" : "") << ": "
        << (series == "max" ? "max " : "p99.9 ") << (pts[i].f->*get) << " ULP, " << esc(pts[i].f->verdict)
        << "</title></circle>";
    }
  }
  s << "<text class=\"label\" x=\"" << kLeft + kPlotW / 2 << "\" y=\"" << kH - 4
    << "\" text-anchor=\"middle\">commit (run date where none), oldest to latest: " << pts.size()
    << (pts.size() == 1 ? " run" : " runs") << "; ULP, log scale</text>";
  s << "<g class=\"legend\"><line class=\"series max\" x1=\"" << kW - 210 << "\" y1=\"8\" x2=\"" << kW - 196
    << "\" y2=\"8\"/><text x=\"" << kW - 193 << "\" y=\"11\">max</text><line class=\"series p999\" x1=\"" << kW - 165
    << "\" y1=\"8\" x2=\"" << kW - 151 << "\" y2=\"8\"/><text x=\"" << kW - 148 << "\" y=\"11\">p99.9</text>";
  if (baseline_max)
    s << "<line class=\"baseline\" x1=\"" << kW - 112 << "\" y1=\"8\" x2=\"" << kW - 98 << "\" y2=\"8\"/><text x=\""
      << kW - 95 << "\" y=\"11\">baseline max</text>";
  s << "</g></svg>";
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
  std::string summary;  // a comparison's: how many pixels failed, and the worst
  std::vector<GoldenView> views;
  nlohmann::json document;  // the sidecar as written
};

// One view of a sidecar ("views": [{"file", "kind", "mapping", "ramp", "lo", "hi"}]), its file
// relative to `dir`.
GoldenView view_of(const nlohmann::json& v, const fs::path& dir) {
  return {dir / v.value("file", ""), v.value("kind", ""), v.value("mapping", ""), v.value("ramp", ""), v.value("lo", 0.0),
          v.value("hi", 0.0)};
}

bool under_baseline(const fs::path& rel) { return rel.begin() != rel.end() && *rel.begin() == "baseline"; }

// Every sidecar of `format` under the golden directory (baseline/ aside): the committed images'
// ("shaderconf-golden-image") or a test run's failed comparisons ("shaderconf-golden-comparison",
// the same shape). A file that is not one (another JSON, or unreadable) is not a sidecar; a
// sidecar that names a missing view is an error, as a broken image in the page would be.
std::vector<GoldenSidecar> golden_sidecars(const fs::path& golden, const std::string& format) {
  std::vector<GoldenSidecar> out;
  std::error_code ec;
  if (golden.empty() || !fs::is_directory(golden, ec)) return out;
  for (auto it = fs::recursive_directory_iterator(golden, ec); it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (ec) break;
    const fs::path rel = fs::relative(it->path(), golden, ec);
    if (under_baseline(rel) || !it->is_regular_file(ec) || it->path().extension() != ".json") continue;
    std::ifstream in(it->path());
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded() || !j.is_object() || j.value("format", "") != format) continue;
    GoldenSidecar s{j.value("name", ""), j.value("function", ""), j.value("caption", ""), j.value("summary", ""), {}, j};
    for (const auto& v : j.value("views", nlohmann::json::array())) {
      GoldenView gv = view_of(v, rel.parent_path());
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
  // A difference is in ULP, on the heatmaps' ramp.
  const bool ulp = v.kind == "ulp" || v.kind == "difference";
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
table.summary{border-collapse:collapse;margin-bottom:1.5em;max-width:100%;display:block;overflow-x:auto} .summary td,.summary th{border:1px solid #ccc;padding:2px 8px;text-align:right}
.summary td:first-child,.summary th:first-child{text-align:left}
.panel{background:#fff;border:1px solid #ddd;border-radius:6px;padding:1em;margin:0 0 1.2em}
.panel:target{outline:3px solid #e8a33d}
.findings{font-size:.9em;margin:.3em 0;padding-left:1.2em;overflow-wrap:anywhere}
.drivers{display:grid;grid-template-columns:repeat(auto-fit,minmax(460px,1fr));gap:1.2em}
.driver{border-left:3px solid #9ab;padding-left:.8em;min-width:0} .driver:target{outline:3px solid #e8a33d}
.driver svg{width:100%;max-width:660px;height:auto}
.top{display:grid;grid-template-columns:repeat(auto-fit,minmax(min(100%,560px),1fr));gap:1.2em;align-items:start;margin:0 0 1.2em}
.top section{margin:0 0 1.2em} .side{min-width:0} .changes{min-width:0}
section.versus,section.runs{background:#fff;border:1px solid #ddd;border-radius:6px;padding:.6em 1em;overflow-x:auto}
table.versus,table.run-list{border-collapse:collapse;font-size:.88em;width:100%} .versus td,.versus th,.run-list td,.run-list th{border-bottom:1px solid #e4e4e4;padding:2px 6px;text-align:left;vertical-align:top}
.run-list td:nth-child(n+6){text-align:right} .versus h4 small{font-weight:normal;color:#555} .latest-run{margin:.1em 0;font-size:.92em}
td.change-gone{color:#805b00} #branch-select{margin:0 0 .4em}
code{font-size:.92em;overflow-wrap:anywhere}
section.changes{background:#fff;border:1px solid #ddd;border-left:4px solid #b3261e;border-radius:6px;padding:.6em 1em}
.changes h3{margin:.4em 0 .1em} .changes h4{margin:.5em 0 .1em;font-size:.95em} .changes ul{margin:.1em 0;padding-left:1.2em}
.change{margin:.1em 0 .45em;overflow-wrap:anywhere} .change .delta b{color:#b3261e} .change.better .delta b{color:#17702a}
.change .rules,.change .worst-input{font-size:.9em;color:#333} .against{margin:.1em 0;font-size:.9em}
.worst ol{font-size:.85em;margin:.2em 0;padding-left:1.4em;overflow-wrap:anywhere} h4{font-size:.9em;margin:.5em 0 .1em}
th.sortable{cursor:pointer;user-select:none} th.sortable:after{content:" \2195";color:#999}
th[data-dir=asc]:after{content:" \2191"} th[data-dir=desc]:after{content:" \2193"}
td.change-worse{color:#b3261e;font-weight:bold} td.change-better{color:#17702a} td.change-new{color:#805b00}
.pass{color:#17702a} .fail,.error,.flaky{color:#b3261e;font-weight:bold}
svg{display:block;background:#fff} .axis{stroke:#444} .tick{font-size:9px;fill:#555} .label{font-size:10px;fill:#333}
.bar{fill:#4a78b0} .bar.nonfinite{fill:#c0392b}
.series{fill:none;stroke-width:1.5} .series.max{stroke:#b3261e} .series.p999{stroke:#4a78b0;stroke-dasharray:4 3}
.pt.max{fill:#b3261e} .pt.p999{fill:#4a78b0} .legend text{font-size:10px}
.grid{stroke:#eee} .baseline{stroke:#222;stroke-width:1;stroke-dasharray:2 2}
.golden img{max-width:min(100%,320px);border:1px solid #ccc;margin-right:.5em;image-rendering:pixelated} .none{color:#777;font-style:italic}
.golden figure{display:inline-block;vertical-align:top;margin:0 1em .8em 0;max-width:340px} .golden .origin{color:#333}
.golden figure[data-origin=current] .origin{color:#b3261e} .golden .set{margin-bottom:.6em}
.golden .comparison{border-left:3px solid #b3261e;padding-left:.6em;margin:.3em 0}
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

// Last in the page: the filter box, the sortable summary (a click on a header sorts its
// column, a second click reverses; each cell's data-v is its key, numeric where it is a
// number), and a count of the panels that were drawn.
const char* kPanelScript = R"js(
(function () {
  document.querySelectorAll('table.summary th.sortable').forEach(function (th) {
    th.addEventListener('click', function () {
      var body = th.closest('table').tBodies[0], col = Number(th.dataset.col);
      var dir = th.dataset.dir === 'asc' ? -1 : 1;
      th.closest('thead').querySelectorAll('th').forEach(function (h) { h.removeAttribute('data-dir'); });
      th.dataset.dir = dir > 0 ? 'asc' : 'desc';
      var rows = Array.prototype.slice.call(body.rows);
      function key(r) { var v = r.cells[col].dataset.v; return v !== '' && !isNaN(v) ? Number(v) : v.toLowerCase(); }
      rows.sort(function (a, b) {
        var x = key(a), y = key(b);
        if (typeof x !== typeof y) { x = String(x); y = String(y); }
        return (x < y ? -1 : x > y ? 1 : 0) * dir;
      });
      rows.forEach(function (r) { body.appendChild(r); });
    });
  });
  var panels = document.querySelectorAll('section.panel');
  var drawn = 0;
  panels.forEach(function (p) { if (p.querySelector('svg.histogram') && p.querySelector('svg.trend')) drawn++; });
  document.documentElement.setAttribute('data-panels-drawn', String(drawn));
  // The run list's branch select: only the runs of the branch chosen.
  var select = document.getElementById('branch-select');
  if (select) select.addEventListener('change', function () {
    document.querySelectorAll('table.run-list tbody tr').forEach(function (r) {
      r.style.display = select.value === '*' || r.dataset.branch === select.value ? '' : 'none';
    });
  });
  var box = document.getElementById('filter');
  box.addEventListener('input', function () {
    var q = box.value.toLowerCase();
    panels.forEach(function (p) { p.style.display = p.id.toLowerCase().indexOf(q) >= 0 || p.dataset.file.toLowerCase().indexOf(q) >= 0 ? '' : 'none'; });
  });
})();
)js";

// --- against the baseline --------------------------------------------------------------

// One worst input: the call with its inputs in hex, the GPU value, the allowed set.
std::string sample_html(const std::string& id, const GateSample& w) {
  std::ostringstream s;
  s << "<code>" << esc(id) << "(";
  for (size_t i = 0; i < w.inputs.size(); ++i)
    s << (i ? ", " : "") << esc(w.inputs[i].first) << "=" << esc(w.inputs[i].second);
  s << ")</code>" << (w.component ? " component " + std::to_string(w.component) : "") << ": GPU <code>" << esc(w.gpu)
    << "</code>";
  if (!w.allowed_lo.empty() || !w.allowed_hi.empty())
    s << ", allowed <code>[" << esc(w.allowed_lo) << ", " << esc(w.allowed_hi) << "]</code>";
  s << ", reference " << esc(w.reference) << ", " << w.ulps_from_reference << " ULP from it";
  return s.str();
}

// Which list a worst input comes from (GateSample::source), as its heading says it.
std::string sample_kind(const std::string& source) {
  return source == "worst"    ? "outside the allowed set"
         : source == "strict" ? "strict judge: differs from the formula as written"
                              : "largest errors; no value failed";
}

// A driver's latest result of every function as one results document: the latest run's,
// with the records of the functions later runs did not select taken from the runs that last
// had them, and a selection of exactly those. The gate then compares each function's latest
// result, and reports the baseline's functions that no run recorded as not run, never as gone.
// Records of documents of either version mix here: each was read by its own document's rules.
ResultsDocument latest_results(const ResultsDocument& latest_document, const std::vector<const FunctionRecord*>& records) {
  ResultsDocument doc = latest_document;
  doc.functions.clear();
  doc.selection.emplace();
  for (const auto* r : records) {
    doc.functions.push_back(*r);
    doc.selection->push_back(r->id);
  }
  return doc;
}

// One driver against its baseline, by the gate's comparison (harness/report/gate.h).
BaselineComparison compare_with_baseline(const fs::path& dir, const std::string& driver, const ResultsDocument* latest) {
  BaselineComparison c;
  if (dir.empty()) {
    c.problem = "no baseline directory was given: nothing compared";
    return c;
  }
  const fs::path path = dir / (driver + ".json");
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    c.problem = "no baseline for " + driver + " (" + repository_relative(path, (dir.filename() / path.filename()).string()) +
                " does not exist): nothing compared; `shaderconf baseline update` writes one";
    return c;
  }
  try {
    c.baseline = parse_baseline(read_baseline_file(path), path.string());
    if (!latest) throw Error("the latest results of " + driver + " cannot be read back from the history");
    c.report = gate(*c.baseline, *latest, path.string(), "the latest results of " + driver);
  } catch (const Error& e) {
    c.problem = std::string("the baseline cannot be compared: ") + e.what();
    c.report.reset();
    return c;
  }
  const GateReport& rep = *c.report;
  auto add = [&](std::vector<std::string>& to, const std::string& id, const char* kind) {
    if (c.change.count(id)) return;
    c.change[id] = kind;
    to.push_back(id);
  };
  for (const auto& ch : rep.changes)
    if (ch.worse) add(c.worse, ch.id, "worse");
  for (const auto& ch : rep.changes)
    if (!ch.worse) add(c.better, ch.id, "better");
  for (const auto& id : rep.added) add(c.added, id, "new");
  c.missing = rep.not_run;
  return c;
}

// One function of the section: baseline -> now of its verdict, max, p99.9 and failed values
// (the changed ones in bold), the rules it broke or what improved, its worst input.
std::string change_html(const std::string& id, const std::string& driver, const std::string& kind, const GateReport& rep) {
  const GateFunction& g = rep.functions.at(id);
  const auto opt = [](const std::optional<uint64_t>& x) { return x ? std::to_string(*x) : std::string("-"); };
  std::ostringstream s;
  s << "<li class=\"change " << kind << "\" data-function=\"" << esc(id) << "\" data-driver=\"" << esc(driver)
    << "\"><a href=\"#" << dashboard_anchor(id) << "--" << esc(driver) << "\">" << esc(id) << "</a> <small>"
    << esc(g.file) << "</small>: <span class=\"delta\">";
  const std::pair<const char*, std::pair<std::string, std::string>> rows[] = {
      {"verdict", {g.verdict_before, g.verdict_after}},
      {"max ULP", {opt(g.max_before), opt(g.max_after)}},
      {"p99.9", {opt(g.p999_before), opt(g.p999_after)}},
      {"failed", {opt(g.failed_before), opt(g.failed_after)}}};
  for (size_t i = 0; i < std::size(rows); ++i) {
    const auto& [label, v] = rows[i];
    s << (i ? " · " : "") << label << " " << esc(v.first) << " → "
      << (v.first != v.second ? "<b>" + esc(v.second) + "</b>" : esc(v.second));
  }
  s << "</span>";
  std::string rules;
  for (const auto& c : rep.changes)
    if (c.id == id && c.worse == (kind == "worse"))
      rules += (rules.empty() ? "" : "; ") + esc(c.what) + " " + esc(c.before) + " → " + esc(c.after) +
               (c.note.empty() ? "" : " (" + esc(c.note) + ")");
  if (!rules.empty()) s << "<div class=\"rules\">" << (kind == "worse" ? "broke: " : "") << rules << "</div>";
  if (g.worst)
    s << "<div class=\"worst-input\">worst input (" << esc(sample_kind(g.worst->source)) << "): " << sample_html(id, *g.worst)
      << "</div>";
  s << "</li>\n";
  return s.str();
}

// The section for one driver: what got worse, better, what is new, what has no result.
std::string commit_html(const DashboardRun& r);
std::string branch_html(const HistoryRun& r);

std::string changes_html(const std::string& driver, const std::string& title, const BaselineComparison& c,
                         const DashboardRun& latest) {
  std::ostringstream s;
  s << "<div class=\"driver-changes\" data-driver=\"" << esc(driver) << "\"><h3>" << esc(title) << "</h3>\n"
    << "<p class=\"latest-run\">latest run " << latest.run.id << " at " << commit_html(latest) << " on "
    << branch_html(latest.run) << ", " << esc(latest.run.created) << ": " << latest.passed << " passed, " << latest.failed
    << " failed" << (latest.other ? ", " + std::to_string(latest.other) + " other" : std::string()) << "</p>\n";
  if (!c.report) {
    s << "<p class=\"none\" data-not-compared=\"" << esc(driver) << "\">" << esc(c.problem) << "</p></div>\n";
    return s.str();
  }
  const GateReport& rep = *c.report;
  s << "<p class=\"against\">against <code>" << esc(rep.baseline_display) << "</code>";
  if (c.baseline && c.baseline->from_git) s << " (recorded at " << esc(c.baseline->from_git->commit.substr(0, 7)) << ")";
  s << ", by the gate's rules (slack " << esc(rep.slack.describe()) << "): " << rep.compared.size() << " compared, "
    << c.worse.size() << " worse, " << c.better.size() << " better, " << c.added.size() << " new, " << c.missing.size()
    << " in the baseline with no result recorded</p>\n";
  for (const auto& n : rep.notes) s << "<p class=\"against\">note: " << esc(n) << "</p>\n";
  for (const auto& f : rep.failures) s << "<p class=\"against fail\">" << esc(f) << "</p>\n";
  if (c.worse.empty() && c.better.empty() && c.added.empty() && c.missing.empty())
    s << "<p class=\"pass\">No function changed.</p>\n";
  for (const auto& [kind, list, heading] :
       {std::tuple<const char*, const std::vector<std::string>*, const char*>{"worse", &c.worse, "Worse"},
        {"better", &c.better, "Better"},
        {"new", &c.added, "New (not in the baseline)"}}) {
    if (list->empty()) continue;
    s << "<h4 class=\"" << kind << "\">" << heading << " (" << list->size() << ")</h4><ul class=\"changes-" << kind << "\">\n";
    for (const auto& id : *list) s << change_html(id, driver, kind, rep);
    s << "</ul>\n";
  }
  // No panel to link to: no run of this driver recorded them. One line, so that a history of
  // filtered runs does not push the rest down.
  if (!c.missing.empty()) {
    s << "<h4 class=\"missing\">Missing: in the baseline, no result recorded (" << c.missing.size()
      << ")</h4><p class=\"changes-missing\">";
    for (size_t i = 0; i < c.missing.size(); ++i) {
      const GateFunction& g = rep.functions.at(c.missing[i]);
      s << (i ? ", " : "") << "<span class=\"change missing\" data-function=\"" << esc(g.id) << "\" title=\"baseline: "
        << esc(g.verdict_before) << ", max " << (g.max_before ? std::to_string(*g.max_before) : "-") << " ULP\">"
        << esc(g.id) << "</span>";
    }
    s << "</p>\n";
  }
  s << "</div>\n";
  return s.str();
}

}  // namespace

std::optional<uint64_t> BaselineComparison::baseline_max(const std::string& id) const {
  if (!baseline) return std::nullopt;
  const auto it = baseline->functions.find(id);
  return it == baseline->functions.end() ? std::nullopt : std::optional<uint64_t>(it->second.stats.max_ulp);
}

std::vector<HistoryImage> golden_renders(const fs::path& dir) {
  std::vector<HistoryImage> out;
  for (const auto& sc : golden_sidecars(dir, "shaderconf-golden-image"))
    for (const auto& v : sc.views) {
      HistoryImage im;
      im.name = sc.name;
      im.function = sc.function;
      im.sidecar = sc.document;
      im.file = v.file.filename().string();
      std::ifstream in(dir / v.file, std::ios::binary);
      im.bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
      if (!in.good() && !in.eof()) throw Error("cannot read " + (dir / v.file).string());
      out.push_back(std::move(im));
    }
  if (out.empty()) throw Error("no rendered golden image in " + dir.string() + " (`shaderconf-golden --output DIR` writes them)");
  return out;
}

bool worse_first(const DashboardFunction& a, const DashboardFunction& b) {
  return std::make_tuple(a.severity, -a.worse_by, -double(a.max_ulp), a.id) <
         std::make_tuple(b.severity, -b.worse_by, -double(b.max_ulp), b.id);
}

namespace {

// How bad a verdict is, for run against run: a verdict that moves up this scale got worse.
int verdict_rank(const std::string& v) {
  if (v == "pass") return 0;
  if (v == "missing" || v == "skipped") return 1;
  if (v == "fail" || v == "flaky") return 2;
  return v.empty() ? -1 : 3;  // error, or a verdict this version does not know
}

std::string verdict_of(const HistoryFunction& f) { return f.flaky ? "flaky" : f.verdict; }

bool judged(const std::string& v) { return v == "pass" || v == "fail" || v == "flaky"; }

// Before and now of one function: worse where the verdict moved up verdict_rank or, both
// judged, an error statistic grew (the grids are deterministic: run-to-run noise is zero, so
// any growth is a change of the code or the driver); better the other way; worse wins a mix.
std::string delta_change(const RunDelta& d) {
  if (d.verdict_before.empty()) return "new";
  if (d.verdict_after.empty()) return "gone";
  const int vb = verdict_rank(d.verdict_before), va = verdict_rank(d.verdict_after);
  bool worse = va > vb, better = va < vb;
  if (judged(d.verdict_before) && judged(d.verdict_after))
    for (const auto& [b, a] : {std::pair{d.max_before, d.max_after}, std::pair{d.p999_before, d.p999_after}}) {
      if (!a || !b) continue;
      worse = worse || *a > *b;
      better = better || *a < *b;
    }
  return worse ? "worse" : better ? "better" : "same";
}

RunDelta delta_of(const std::string& id, const HistoryFunction* before, const HistoryFunction* now) {
  RunDelta d;
  d.id = id;
  if (before) {
    d.verdict_before = verdict_of(*before);
    d.max_before = before->max_ulp;
    d.p999_before = before->p999_ulp;
  }
  if (now) {
    d.verdict_after = verdict_of(*now);
    d.max_after = now->max_ulp;
    d.p999_after = now->p999_ulp;
  }
  d.change = delta_change(d);
  return d;
}

// Worse, new, gone, better; each in the page's function order (worst first).
void order_deltas(std::vector<RunDelta>& rows, const std::map<std::string, size_t>& position) {
  static const std::map<std::string, int> kOrder = {{"worse", 0}, {"new", 1}, {"gone", 2}, {"better", 3}, {"same", 4}};
  auto pos = [&](const std::string& id) {
    const auto it = position.find(id);
    return it == position.end() ? position.size() : it->second;
  };
  std::stable_sort(rows.begin(), rows.end(), [&](const RunDelta& a, const RunDelta& b) {
    return std::make_tuple(kOrder.at(a.change), pos(a.id), a.id) < std::make_tuple(kOrder.at(b.change), pos(b.id), b.id);
  });
}

std::string short_commit(const HistoryRun& r) {
  return r.commit.empty() ? std::string("no commit") : r.commit.substr(0, 7) + (r.dirty ? "+" : "");
}

DashboardRun run_line(const HistoryRun& r, const std::vector<const HistoryFunction*>& rows) {
  DashboardRun l;
  l.run = r;
  l.commit_url = commit_url(r);
  for (const auto* f : rows) {
    const std::string v = verdict_of(*f);
    ++l.functions;
    if (v == "pass") ++l.passed;
    else if (v == "fail" || v == "error" || v == "flaky") ++l.failed;
    else ++l.other;
  }
  return l;
}

// The name of the library a run judged, where the caller gave none: its root's directory name.
std::string library_name_of(const ResultsDocument* doc) {
  if (!doc) return {};
  const fs::path root = fs::path(doc->library_root).lexically_normal();
  const fs::path name = root.has_filename() ? root.filename() : root.parent_path().filename();
  return name.string();
}

}  // namespace

namespace {

// dashboard_model's steps, over the state they share: the runs shown, their rows by run and the
// results documents read back from the history.
struct ModelBuild {
  const History& history;
  const DashboardOptions& options;
  DashboardModel m;
  std::vector<HistoryRun> runs;
  std::vector<HistoryFunction> rows;
  std::map<int64_t, std::vector<const HistoryFunction*>> by_run;
  std::vector<std::string> ids;  // the latest run's functions first, then every earlier run's
  std::map<std::string, std::string> file_of;
  // The results documents, read once each and only those that hold a latest result: the
  // worst inputs and findings are in them, not in the rows. The history validated each when
  // it recorded it; one that no longer reads (a database written by hand) has no records
  // here, and its driver no comparison.
  std::map<int64_t, std::optional<ResultsDocument>> documents;
  std::map<std::string, size_t> position;  // of each function in the page's order

  const ResultsDocument* document_of(int64_t run) {
    auto it = documents.find(run);
    if (it == documents.end()) {
      std::optional<ResultsDocument> doc;
      try {
        doc = parse_results(history.document(run), "history run " + std::to_string(run));
      } catch (const Error&) {
      }
      it = documents.emplace(run, std::move(doc)).first;
    }
    return it->second ? &*it->second : nullptr;
  }
  const FunctionRecord* record_of(const HistoryFunction* f) {
    const ResultsDocument* doc = document_of(f->run_id);
    return doc ? doc->find(f->id) : nullptr;
  }
  const HistoryFunction* latest_of(const DashboardDriver& d, const std::string& id) {
    for (auto it = d.runs.rbegin(); it != d.runs.rend(); ++it)
      for (const auto* f : by_run[runs[*it].id])
        if (f->id == id) return f;
    return nullptr;
  }

  void select_runs() {
    runs = history.runs();
    m.recorded = runs.size();
    if (options.committed_only) {
      const size_t before = runs.size();
      std::erase_if(runs, [](const HistoryRun& r) { return r.dirty || r.commit.empty(); });
      m.uncommitted_left_out = before - runs.size();
    }
    if (!options.branch.empty()) {
      // The branch's own runs (pushes): a pull request's run, even one whose head branch has
      // the same name (a fork's main), is not the branch's. A branch with no run of its own
      // (one judged only in pull requests) shows its pull requests' runs.
      const bool own = std::any_of(runs.begin(), runs.end(), [&](const HistoryRun& r) {
        return r.branch == options.branch && r.change_request.empty();
      });
      const size_t before = runs.size();
      std::erase_if(runs, [&](const HistoryRun& r) {
        return r.branch != options.branch || (own && !r.change_request.empty());
      });
      m.other_branches_left_out = before - runs.size();
    }
    m.history_runs = runs;
    std::set<std::string> branches;
    for (const auto& r : runs) branches.insert(r.branch);
    m.branches.assign(branches.begin(), branches.end());
    rows = history.all_functions();
    for (const auto& f : rows) by_run[f.run_id].push_back(&f);
  }

  // Drivers in order of first appearance; each one's runs oldest first. Functions: those of the
  // latest run first, then those of every earlier run, newest first. A run filtered to a few
  // functions must not hide the others: each keeps its latest result.
  void drivers_and_functions() {
    std::map<std::string, size_t> driver_at;
    for (size_t i = 0; i < runs.size(); ++i) {
      auto [it, fresh] = driver_at.emplace(runs[i].driver_key, m.drivers.size());
      if (fresh) {
        DashboardDriver d;
        d.key = runs[i].driver_key;
        m.drivers.push_back(std::move(d));
      }
      m.drivers[it->second].runs.push_back(i);
    }
    for (auto& d : m.drivers) {
      const HistoryRun& r = runs[d.runs.back()];
      d.title = r.driver_name + " " + r.driver_info + " (" + d.key + ")";
    }
    for (auto it = runs.rbegin(); it != runs.rend(); ++it)
      for (const auto* f : by_run[it->id])
        if (file_of.emplace(f->id, f->file).second) ids.push_back(f->id);
  }

  // Each driver's latest result of every function against its baseline.
  void compare_with_baselines() {
    for (auto& d : m.drivers) {
      std::vector<const FunctionRecord*> records;
      for (const auto& id : ids)
        if (const HistoryFunction* f = latest_of(d, id))
          if (const FunctionRecord* r = record_of(f)) records.push_back(r);
      const ResultsDocument* latest = document_of(runs[d.runs.back()].id);
      const std::optional<ResultsDocument> merged = latest ? std::optional(latest_results(*latest, records)) : std::nullopt;
      d.against = compare_with_baseline(options.baseline_dir, d.key, merged ? &*merged : nullptr);
    }
  }

  // One function on one driver, and how it moves the function's place in the ordering.
  DashboardCell cell(const DashboardDriver& d, const std::string& id, DashboardFunction& fn) {
    DashboardCell c;
    if (const HistoryFunction* f = latest_of(d, id)) {
      c.latest = *f;
      if (const FunctionRecord* r = record_of(f)) c.record = *r;
    }
    if (const auto ch = d.against.change.find(id); ch != d.against.change.end()) c.change = ch->second;
    for (size_t i : d.runs)
      for (const auto* g : by_run[runs[i].id])
        if (g->id == id) c.trend.push_back({i, *g});
    int severity = 5;
    if (c.latest) {
      const std::string v = verdict_of(*c.latest);
      severity = v == "fail" || v == "error" || v == "flaky" ? 0
                 : c.change == "worse"                       ? 1
                 : v == "missing" || v == "skipped"          ? 2
                 : c.change == "new"                         ? 3
                                                             : 4;
      fn.max_ulp = std::max(fn.max_ulp, c.latest->max_ulp);
      if (const auto b = d.against.baseline_max(id))
        fn.worse_by = std::max(fn.worse_by, std::log2(double(c.latest->max_ulp) + 1) - std::log2(double(*b) + 1));
    }
    fn.severity = std::min(fn.severity, severity);
    // What fails or got worse shows the run's own renders, where the history keeps them.
    if (severity <= 1)
      for (auto& im : history.images(c.latest->run_id))
        if (im.function == id) c.renders.push_back(std::move(im));
    return c;
  }

  void functions() {
    for (const auto& id : ids) {
      DashboardFunction fn;
      fn.id = id;
      fn.file = file_of[id];
      for (const auto& d : m.drivers) fn.cells.push_back(cell(d, id, fn));
      m.functions.push_back(std::move(fn));
    }
    std::sort(m.functions.begin(), m.functions.end(), worse_first);
    for (size_t i = 0; i < m.functions.size(); ++i) position[m.functions[i].id] = i;
  }

  void by_position(std::vector<std::string>& list) const {
    std::stable_sort(list.begin(), list.end(), [&](const std::string& a, const std::string& b) {
      const auto pa = position.find(a), pb = position.find(b);
      return (pa == position.end() ? position.size() : pa->second) < (pb == position.end() ? position.size() : pb->second);
    });
  }

  // The latest run against the previous one of its driver on its branch.
  void against_previous(DashboardDriver& d) {
    const HistoryRun& latest = runs[d.runs.back()];
    const HistoryRun* previous = nullptr;
    for (size_t k = d.runs.size() - 1; k-- > 0;)
      if (runs[d.runs[k]].branch == latest.branch) {
        previous = &runs[d.runs[k]];
        break;
      }
    const std::string branch = latest.branch.empty() ? std::string("no branch") : "branch " + latest.branch;
    if (!previous) {
      d.previous.problem = "no earlier run of this driver on " + branch;
      return;
    }
    d.previous.before_run = run_line(*previous, by_run[previous->id]);
    d.previous.before = "run " + std::to_string(previous->id) + " (" + short_commit(*previous) + ", " + previous->created +
                        "), the previous on " + branch;
    std::map<std::string, const HistoryFunction*> before;
    for (const auto* f : by_run[previous->id]) before[f->id] = f;
    for (const auto* f : by_run[latest.id]) {
      const auto it = before.find(f->id);
      RunDelta delta = delta_of(f->id, it == before.end() ? nullptr : it->second, f);
      if (it != before.end()) before.erase(it);
      if (delta.change == "same") ++d.previous.same;
      else d.previous.changed.push_back(std::move(delta));
    }
    // What the previous run had and the latest did not run: a filtered run selects fewer, so
    // these are not results that went away; counted, not listed.
    d.previous.not_run = before.size();
    order_deltas(d.previous.changed, position);
  }

  // The latest results against the baseline, as the same table.
  void against_baseline(DashboardDriver& d) const {
    if (!d.against.report) {
      d.baseline.problem = d.against.problem;
      return;
    }
    const GateReport& rep = *d.against.report;
    d.baseline.before = "the baseline " + rep.baseline_display;
    std::vector<std::string> listed = rep.compared;
    listed.insert(listed.end(), rep.added.begin(), rep.added.end());
    for (const auto& id : listed) {
      const auto g = rep.functions.find(id);
      if (g == rep.functions.end()) continue;
      RunDelta delta;
      delta.id = id;
      delta.verdict_before = g->second.verdict_before == "new" ? "" : g->second.verdict_before;
      delta.verdict_after = g->second.verdict_after;
      delta.max_before = g->second.max_before;
      delta.max_after = g->second.max_after;
      delta.p999_before = g->second.p999_before;
      delta.p999_after = g->second.p999_after;
      // The gate's word, so that the table and the section above it agree.
      const auto ch = d.against.change.find(id);
      delta.change = ch == d.against.change.end() ? "same" : ch->second;
      if (delta.change == "same") ++d.baseline.same;
      else d.baseline.changed.push_back(std::move(delta));
    }
    order_deltas(d.baseline.changed, position);
  }
};

}  // namespace

DashboardModel dashboard_model(const History& history, const DashboardOptions& options) {
  ModelBuild b{history, options, {}, {}, {}, {}, {}, {}, {}, {}};
  DashboardModel& m = b.m;
  m.generated = iso_time_now();
  m.branch = options.branch;
  m.history_name = options.history_name.empty() ? history.path().filename().string() : options.history_name;
  b.select_runs();
  b.drivers_and_functions();
  b.compare_with_baselines();
  b.functions();
  for (auto& d : m.drivers) {
    for (auto* list : {&d.against.worse, &d.against.better, &d.against.added}) b.by_position(*list);
    b.against_previous(d);
    b.against_baseline(d);
  }
  for (auto it = b.runs.rbegin(); it != b.runs.rend() && m.run_list.size() < options.run_list_most; ++it)
    m.run_list.push_back(run_line(*it, b.by_run[it->id]));
  m.library_name = options.library_name;
  if (m.library_name.empty() && !b.runs.empty()) m.library_name = library_name_of(b.document_of(b.runs.back().id));
  m.title = "shaderconf: error histograms of " + (m.library_name.empty() ? std::string("the shader library") : m.library_name);
  return std::move(m);
}

namespace {

// A run's commit: a link where the run recorded how its repository links commits, else text.
std::string commit_html(const DashboardRun& r) {
  const std::string text = esc(short_commit(r.run));
  if (r.commit_url.empty()) return "<code class=\"commit\">" + text + "</code>";
  return "<a class=\"commit\" href=\"" + esc(r.commit_url) + "\"><code>" + text + "</code></a>";
}

std::string branch_html(const HistoryRun& r) {
  std::string b = r.branch.empty() ? "<i>none</i>" : esc(r.branch);
  if (!r.change_request.empty()) b += " <small>(pull request " + esc(r.change_request) + ")</small>";
  return b;
}

std::string opt_text(const std::optional<uint64_t>& x) { return x ? compact(*x) : std::string("-"); }

// "pass, 12" for one side of a run-versus-run row.
std::string side_html(const std::string& verdict, const std::optional<uint64_t>& max, const std::optional<uint64_t>& p999) {
  if (verdict.empty()) return "<span class=\"none\">-</span>";
  return "<span class=\"" + esc(verdict) + "\">" + esc(verdict) + "</span>, max " + opt_text(max) + ", p99.9 " +
         opt_text(p999);
}

// What moved: the verdict, then max and p99.9 with their signed difference.
std::string change_text(const RunDelta& d) {
  if (d.change == "new") return "new";
  if (d.change == "gone") return "no result now";
  std::string out;
  if (d.verdict_before != d.verdict_after) out = esc(d.verdict_before) + " → " + esc(d.verdict_after);
  for (const auto& [label, b, a] : {std::tuple{"max", d.max_before, d.max_after}, std::tuple{"p99.9", d.p999_before, d.p999_after}}) {
    if (!a || !b || *a == *b) continue;
    const int64_t diff = int64_t(*a) - int64_t(*b);
    out += (out.empty() ? "" : "; ") + std::string(label) + " " + (diff > 0 ? "+" : "") + std::to_string(diff) + " ULP";
  }
  return out.empty() ? esc(d.change) : out;
}

// The run-versus-run table (LNT's and piglit's): function, before, now, change; the rows that
// changed, worst first, and how many did not.
std::string comparison_table(const std::string& driver, const char* kind, const std::string& heading,
                             const RunComparison& c, size_t most) {
  std::ostringstream s;
  s << "<div class=\"versus\" data-driver=\"" << esc(driver) << "\" data-versus=\"" << kind << "\"><h4>" << heading;
  if (!c.problem.empty()) {
    s << "</h4><p class=\"none\">" << esc(c.problem) << "</p></div>";
    return s.str();
  }
  s << " <small>against " << esc(c.before) << "</small></h4>";
  if (c.changed.empty()) {
    s << "<p class=\"pass\">No function changed (" << c.same << " compared)";
  } else {
    s << "<table class=\"versus\"><thead><tr><th>function</th><th>" << (std::string(kind) == "baseline" ? "baseline" : "previous")
      << "</th><th>now</th><th>change</th></tr></thead><tbody>";
    for (size_t i = 0; i < c.changed.size() && i < most; ++i) {
      const RunDelta& d = c.changed[i];
      s << "<tr class=\"delta-" << esc(d.change) << "\" data-function=\"" << esc(d.id) << "\"><td><a href=\"#"
        << dashboard_anchor(d.id) << "--" << esc(driver) << "\">" << esc(d.id) << "</a></td><td>"
        << side_html(d.verdict_before, d.max_before, d.p999_before) << "</td><td>"
        << side_html(d.verdict_after, d.max_after, d.p999_after) << "</td><td class=\"change-" << esc(d.change) << "\">"
        << change_text(d) << "</td></tr>";
    }
    s << "</tbody></table><p class=\"against\">" << c.changed.size() << " changed";
    if (c.changed.size() > most) s << " (the first " << most << " listed)";
    s << ", " << c.same << " unchanged";
  }
  if (c.not_run) s << ", " << c.not_run << " not in the latest run";
  s << "</p></div>";
  return s.str();
}

std::string run_list_html(const DashboardModel& m) {
  std::ostringstream s;
  s << "<section class=\"runs\" id=\"runs\"><h2>Runs <small>newest first</small></h2>";
  if (m.branches.size() > 1) {
    s << "<label>branch <select id=\"branch-select\"><option value=\"*\">all</option>";
    for (const auto& b : m.branches)
      s << "<option value=\"" << esc(b) << "\">" << (b.empty() ? "(none)" : esc(b)) << "</option>";
    s << "</select></label>";
  }
  s << "<table class=\"run-list\"><thead><tr><th>run</th><th>date</th><th>commit</th><th>branch</th><th>driver</th>"
       "<th>passed</th><th>failed</th><th>other</th></tr></thead><tbody>";
  for (const auto& r : m.run_list)
    s << "<tr data-run=\"" << r.run.id << "\" data-branch=\"" << esc(r.run.branch) << "\"><td>" << r.run.id << "</td><td>"
      << esc(r.run.created.substr(0, 16)) << "</td><td>" << commit_html(r) << "</td><td>" << branch_html(r.run)
      << "</td><td>" << esc(r.run.driver_key) << "</td><td class=\"" << (r.passed ? "pass" : "") << "\">" << r.passed
      << "</td><td class=\"" << (r.failed ? "fail" : "") << "\">" << r.failed << "</td><td>" << r.other << "</td></tr>";
  s << "</tbody></table>";
  if (m.history_runs.size() > m.run_list.size())
    s << "<p class=\"against\">" << m.history_runs.size() - m.run_list.size() << " older runs not listed</p>";
  s << "</section>\n";
  return s.str();
}

}  // namespace

namespace {

// render_dashboard's parts, in the page's order, over what they share: the model, the golden
// images found and the page being written.
struct PageWriter {
  const DashboardModel& m;
  const fs::path& out_dir;
  const DashboardOptions& options;
  std::ostringstream& h;
  std::vector<GoldenSidecar> sidecars, comparisons, current;
  std::set<fs::path> claimed;  // the images a sidecar names
  std::error_code ec;

  // The latest run of each driver, for the first screen's commit links.
  DashboardRun latest_line(const DashboardDriver& d) const {
    const HistoryRun& r = m.history_runs[d.runs.back()];
    for (const auto& l : m.run_list)
      if (l.run.id == r.id) return l;
    DashboardRun l;
    l.run = r;
    l.commit_url = commit_url(r);
    return l;
  }

  void header() {
    h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
      << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"><title>" << esc(m.title)
      << "</title>\n<script>" << kErrorCapture << "</script>\n<style>" << kStyle << "</style></head>\n<body>\n<h1>"
      << esc(m.title) << "</h1>\n<p class=\"header\">" << m.history_runs.size() << " recorded runs on " << m.drivers.size()
      << " drivers; "
      << (m.uncommitted_left_out
              ? std::to_string(m.uncommitted_left_out) + " runs of uncommitted trees left out (--committed-only); "
              : std::string())
      << m.functions.size() << " functions. "
      << (m.branch.empty() ? std::string("Every branch") : "Branch <b class=\"branch\">" + esc(m.branch) + "</b>")
      << (m.other_branches_left_out ? " (" + std::to_string(m.other_branches_left_out) + " runs of other branches and pull requests left out)"
                                    : std::string())
      << ". Generated " << esc(m.generated) << " by <code>shaderconf dashboard</code> from <code>" << esc(m.history_name)
      << "</code>.</p>\n";
    if (m.history_runs.empty()) h << "<p class=\"none\">The history is empty: run <code>shaderconf run</code> first.</p>\n";
  }

  // First what changed: a person who opens the page after a red CI run starts here; beside it
  // (on a wide window) the latest run against the previous one and the run list.
  void changes() {
    h << "<div class=\"top\"><section class=\"changes\" id=\"changes\"><h2>Changed since the baseline</h2>\n";
    if (m.drivers.empty()) h << "<p class=\"none\">No run recorded: nothing to compare.</p>\n";
    for (const auto& d : m.drivers) h << changes_html(d.key, d.title, d.against, latest_line(d));
    h << "</section>\n<div class=\"side\"><section class=\"versus\" id=\"versus\"><h2>Run against run</h2>\n";
    for (const auto& d : m.drivers)
      h << "<div class=\"driver-versus\" data-driver=\"" << esc(d.key) << "\"><h3>" << esc(d.title) << "</h3>"
        << comparison_table(d.key, "previous", "Latest run", d.previous, 20)
        << comparison_table(d.key, "baseline", "Latest results", d.baseline, 20) << "</div>\n";
    h << "</section>\n" << run_list_html(m) << "</div></div>\n";
  }

  // Summary: every function, worst first, its change, latest verdict and errors per driver,
  // linked to its panel; sortable by every column (data-v is the key the page's script sorts by).
  void summary() {
    h << "<table class=\"summary\"><thead><tr><th></th>";
    for (const auto& d : m.drivers) h << "<th colspan=\"4\">" << esc(d.title) << "</th>";
    h << "</tr><tr><th class=\"sortable\" data-col=\"0\" title=\"click to sort\">function</th>";
    for (size_t i = 0; i < m.drivers.size(); ++i) {
      int col = int(1 + 4 * i);
      for (const char* name : {"change", "verdict", "max ULP", "p99.9"})
        h << "<th class=\"sortable\" data-col=\"" << col++ << "\" title=\"click to sort\">" << name << "</th>";
    }
    h << "</tr></thead><tbody>\n";
    for (const auto& fn : m.functions) summary_row(fn);
    h << "</tbody></table>\n<input id=\"filter\" type=\"search\" placeholder=\"filter functions\">\n";
  }

  void summary_row(const DashboardFunction& fn) {
    static const std::map<std::string, int> kChangeRank = {{"worse", 0}, {"better", 1}, {"new", 2}};
    static const std::map<std::string, int> kVerdictRank = {{"error", 0}, {"flaky", 1}, {"fail", 2}, {"missing", 3},
                                                             {"skipped", 4}, {"pass", 5}};
    h << "<tr data-function=\"" << esc(fn.id) << "\"><td data-v=\"" << esc(fn.id) << "\"><a href=\"#"
      << dashboard_anchor(fn.id) << "\">" << esc(fn.id) << "</a></td>";
    for (size_t di = 0; di < m.drivers.size(); ++di) {
      const BaselineComparison& c = m.drivers[di].against;
      const DashboardCell& cell = fn.cells[di];
      h << "<td class=\"change-" << (cell.change.empty() ? "none" : cell.change) << "\" data-v=\""
        << (cell.change.empty() ? (c.report ? 3 : 4) : kChangeRank.at(cell.change)) << "\">"
        << (cell.change.empty() ? (c.report ? "" : "no baseline") : cell.change) << "</td>";
      if (!cell.latest) {
        h << "<td class=\"none\" data-v=\"9\">not run</td><td data-v=\"-1\"></td><td data-v=\"-1\"></td>";
        continue;
      }
      const HistoryFunction& f = *cell.latest;
      const std::string v = verdict_of(f);
      const auto rank = kVerdictRank.find(v);
      h << "<td class=\"" << esc(v) << "\" data-v=\"" << (rank != kVerdictRank.end() ? rank->second : 6) << "\">" << esc(v)
        << "</td><td data-v=\"" << f.max_ulp << "\">" << compact(f.max_ulp) << "</td><td data-v=\"" << f.p999_ulp << "\">"
        << compact(f.p999_ulp) << "</td>";
    }
    h << "</tr>\n";
  }

  std::string copy_in(const fs::path& root, const fs::path& rel, const fs::path& into) {
    const fs::path dst = out_dir / into / rel;
    fs::create_directories(dst.parent_path(), ec);
    fs::copy_file(root / rel, dst, fs::copy_options::overwrite_existing, ec);
    if (ec) throw Error("cannot copy the image " + (root / rel).generic_string() + ": " + ec.message());
    return (into / rel).generic_string();
  }
  // Each image says where it comes from: the committed record, this run's render, or this
  // build's failed comparison.
  static std::string figure_at(const std::string& src, const GoldenView& v, const std::string& origin,
                               const std::string& label, const std::string& caption) {
    return "<figure data-origin=\"" + esc(origin) + "\"><img src=\"" + esc(src) + "\" alt=\"" +
           esc(v.file.generic_string()) + "\"><figcaption><b class=\"origin\">" + esc(label) + "</b> " + esc(caption) +
           ": " + esc(v.file.filename().string()) + legend_html(v) + "</figcaption></figure>";
  }
  std::string figure(const fs::path& root, const fs::path& into, const GoldenView& v, const std::string& origin,
                     const std::string& caption) {
    const std::string label = origin == "committed" ? "committed (golden/" + v.file.generic_string() + ")"
                              : origin == "current" ? std::string("this run")
                                                    : origin;
    return figure_at(copy_in(root, v.file, into), v, origin, label, caption);
  }
  // A run's render the history keeps, written beside the page: current/<driver>/run-<id>/<file>.
  std::string render_figure(const DashboardDriver& d, const HistoryImage& im, const std::string& caption_of_kind) {
    GoldenView v;
    for (const auto& j : im.sidecar.value("views", nlohmann::json::array()))
      if (j.value("file", "") == im.file) v = view_of(j, {});
    v.file = im.file;
    const fs::path rel = fs::path("current") / d.key / ("run-" + std::to_string(im.run_id)) / fs::path(im.file).filename();
    fs::create_directories((out_dir / rel).parent_path(), ec);
    write_file_atomically(out_dir / rel, im.bytes);
    std::string label = "this run (run " + std::to_string(im.run_id);
    for (const auto& r : m.history_runs)
      if (r.id == im.run_id) label += ", " + short_commit(r);
    return figure_at(rel.generic_string(), v, "current", label + ", " + d.key + ")",
                     caption_of_kind.empty() ? (v.kind == "ulp" ? "ULP error per pixel" : "value") : caption_of_kind);
  }
  std::string comparison_html(const GoldenSidecar& c) {
    std::string out = "<div class=\"comparison\" data-comparison=\"" + esc(c.name) +
                      "\"><p class=\"fail\">This build's comparison failed: " + esc(c.summary) + "</p>";
    for (const auto& v : c.views)
      out += figure(options.golden_output_dir, "this-run", v,
                    v.kind == "expected" ? "expected (committed)" : v.kind == "actual" ? "actual (this build)" : "difference",
                    v.kind == "difference" ? "ULP distance per pixel" : "render");
    return out + "</div>";
  }
  static std::string view_caption(const GoldenView& v) { return v.kind == "ulp" ? std::string("ULP error per pixel") : "value"; }
  const GoldenSidecar* current_of(const std::string& name) const {
    for (const auto& c : current)
      if (c.name == name) return &c;
    return nullptr;
  }

  // One driver's part of a function's panel: its latest result, findings, histogram, worst
  // inputs and trend.
  void driver_part(const DashboardFunction& fn, size_t di, const HistogramScale& hist_scale, const LogAxis& trend_axis) {
    const std::string& id = fn.id;
    const DashboardDriver& d = m.drivers[di];
    const DashboardCell& c = fn.cells[di];
    h << "<div class=\"driver\" id=\"" << dashboard_anchor(id) << "--" << esc(d.key) << "\"><h3>" << esc(d.title)
      << "</h3>\n";
    if (!c.latest) {
      h << "<p class=\"none\">never run on this driver</p></div>\n";
      return;
    }
    const HistoryFunction& f = *c.latest;
    const HistoryRun& newest = m.history_runs[d.runs.back()];
    if (f.run_id != newest.id) {
      const HistoryRun* from = nullptr;
      for (size_t i : d.runs)
        if (m.history_runs[i].id == f.run_id) from = &m.history_runs[i];
      h << "<p class=\"stale\">not in this driver's latest run (" << newest.id << "); the latest result is run " << f.run_id
        << " of " << esc(from ? from->created : std::string("?")) << "</p>\n";
    }
    const std::string v = verdict_of(f);
    h << "<p><span class=\"" << esc(v) << "\">" << esc(v) << "</span>"
      << (c.change.empty() ? std::string() : " (" + c.change + " than the baseline)") << ", " << f.samples << " samples, "
      << f.values << " values; max " << f.max_ulp << " ULP, p99.9 " << f.p999_ulp << ", mean " << fmt(f.mean_ulp)
      << "; non-finite mismatches " << f.nonfinite << "; " << f.failed << " failed</p>\n";
    // What the record found beside its statistics (a contract row's differences, a driver's
    // measured BC4 palette): its findings in the results document.
    if (c.record && !c.record->findings.empty()) {
      h << "<ul class=\"findings\">";
      for (const auto& x : c.record->findings)
        if (x.is_string()) h << "<li>" << esc(x.get<std::string>()) << "</li>";
      h << "</ul>\n";
    }
    h << "<h3>Histogram of the latest result</h3>\n" << histogram_svg(f, d.key, hist_scale) << "\n";
    // The worst inputs of that result, as the terminal and the gate's comment quote them.
    const std::vector<GateSample> worst = c.record ? worst_samples(*c.record, 3) : std::vector<GateSample>{};
    h << "<div class=\"worst\" data-worst=\"" << worst.size() << "\">";
    if (worst.empty()) {
      h << "<p class=\"none\">no worst input recorded: no value failed or differed from the reference</p>";
    } else {
      h << "<h4>Worst inputs of the latest result (" << esc(sample_kind(worst.front().source)) << ")</h4><ol>";
      for (const auto& w : worst) h << "<li>" << sample_html(id, w) << "</li>";
      h << "</ol>";
    }
    std::vector<TrendPoint> points;
    for (const auto& [run, g] : c.trend) points.push_back({&m.history_runs[run], &g});
    h << "</div>\n<h3>Max and p99.9 over the history</h3>\n"
      << trend_svg(id, d.key, points, trend_axis, d.against.baseline_max(id)) << "\n</div>\n";
  }

  // One set of golden images of a function: each committed view, beside it the run's own
  // render (the history's, else --current-golden's) and this build's failed comparison.
  void golden_set(const DashboardFunction& fn, const GoldenSidecar& sc, const std::vector<const GoldenSidecar*>& failed,
                  std::set<const GoldenSidecar*>& placed) {
    // A function that fails or got worse shows this run's renders beside the committed ones.
    const bool beside = fn.severity <= 1;
    h << "<div class=\"set\" data-golden=\"" << esc(sc.name) << "\"><p>" << esc(sc.caption) << "</p>";
    const GoldenSidecar* now = beside ? current_of(sc.name) : nullptr;
    bool recorded = false;
    for (const auto& v : sc.views) {
      h << figure(options.golden_dir, "golden", v, "committed", view_caption(v));
      // Beside it, the run's own render of the same view: each driver's latest run's, as the
      // history keeps them; else the renders given with --current-golden.
      const std::string kind_file = v.file.filename().string();
      for (size_t di = 0; di < m.drivers.size(); ++di)
        for (const auto& im : fn.cells[di].renders)
          if (im.name == sc.name && im.file == kind_file) {
            h << render_figure(m.drivers[di], im, view_caption(v));
            recorded = true;
          }
      if (!now || recorded) continue;
      for (const auto& w : now->views)
        if (w.kind == v.kind) h << figure(options.current_golden_dir, "current", w, "current", view_caption(w));
    }
    if (beside && !now && !recorded)
      h << "<p class=\"none\" data-no-current=\"" << esc(sc.name)
        << "\">no render of this run beside the committed one (<code>shaderconf-golden --output DIR</code>, then "
           "<code>dashboard --current-golden DIR</code>)</p>";
    // Beside the committed image, this build's, where its comparison failed.
    for (const auto* c : failed)
      if (c->name == sc.name && placed.insert(c).second) h << comparison_html(*c);
    h << "</div>";
  }

  void golden(const DashboardFunction& fn) {
    const std::string& id = fn.id;
    std::vector<const GoldenSidecar*> sets, failed;
    for (const auto& sc : sidecars)
      if (sc.function == id) sets.push_back(&sc);
    for (const auto& c : comparisons)
      if (c.function == id) failed.push_back(&c);
    const auto images = golden_images(options.golden_dir, id, claimed);
    size_t shown = images.size();
    for (const auto* sc : sets) shown += sc->views.size();
    h << "</div>\n<div class=\"golden\" data-golden-images=\"" << shown << "\" data-failed-comparisons=\"" << failed.size()
      << "\"><h3>Golden images and heatmaps</h3>";
    if (shown == 0 && failed.empty())
      h << "<p class=\"none\">none yet (golden/" << esc(id) << "/*.png or golden/**/" << esc(id) << "_*.png)</p>";
    std::set<const GoldenSidecar*> placed;
    for (const auto* sc : sets) golden_set(fn, *sc, failed, placed);
    for (const auto* c : failed)
      if (!placed.count(c))
        h << "<div class=\"set\" data-golden=\"" << esc(c->name) << "\"><p>" << esc(c->caption) << "</p>"
          << comparison_html(*c) << "</div>";
    for (const auto& rel : images) {
      const std::string src = copy_in(options.golden_dir, rel, "golden");
      h << "<figure data-origin=\"committed\"><img src=\"" << esc(src) << "\" alt=\"" << esc(rel.generic_string())
        << "\"><figcaption><b class=\"origin\">committed</b> " << esc(rel.generic_string()) << "</figcaption></figure>";
    }
  }

  void panel(const DashboardFunction& fn) {
    const std::string& id = fn.id;
    h << "<section class=\"panel\" id=\"" << dashboard_anchor(id) << "\" data-function=\"" << esc(id) << "\" data-file=\""
      << esc(fn.file) << "\" data-severity=\"" << fn.severity << "\">\n<h2><a href=\"#" << dashboard_anchor(id) << "\">"
      << esc(id) << "</a> <small>" << esc(fn.file) << "</small></h2>\n<div class=\"drivers\">\n";
    // One scale per function for every driver, so that two drivers compare by eye.
    std::vector<const HistoryFunction*> latest;
    double trend_top = 0;
    for (size_t di = 0; di < m.drivers.size(); ++di) {
      const DashboardCell& c = fn.cells[di];
      if (c.latest) latest.push_back(&*c.latest);
      for (const auto& [run, g] : c.trend) trend_top = std::max({trend_top, double(g.max_ulp), double(g.p999_ulp)});
      if (const auto b = m.drivers[di].against.baseline_max(id)) trend_top = std::max(trend_top, double(*b));
    }
    const HistogramScale hist_scale = histogram_scale(latest);
    const LogAxis trend_axis = log_axis(trend_top);
    for (size_t di = 0; di < m.drivers.size(); ++di) driver_part(fn, di, hist_scale, trend_axis);
    golden(fn);
    h << "</div>\n</section>\n";
  }
};

}  // namespace

fs::path render_dashboard(const DashboardModel& m, const fs::path& out_dir, const DashboardOptions& options) {
  std::ostringstream h;
  PageWriter page{m, out_dir, options, h, {}, {}, {}, {}, {}};
  page.sidecars = golden_sidecars(options.golden_dir, "shaderconf-golden-image");
  page.comparisons = golden_sidecars(options.golden_output_dir, "shaderconf-golden-comparison");
  page.current = golden_sidecars(options.current_golden_dir, "shaderconf-golden-image");
  for (const auto& sc : page.sidecars)
    for (const auto& v : sc.views) page.claimed.insert(v.file);

  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw Error("cannot create the dashboard directory " + out_dir.string() + ": " + ec.message());

  page.header();
  page.changes();
  page.summary();
  for (const auto& fn : m.functions) page.panel(fn);
  h << "<script>" << kPanelScript << "</script>\n</body></html>\n";
  const fs::path index = out_dir / "index.html";
  write_file_atomically(index, h.str());
  return index;
}

fs::path write_dashboard(const History& history, const fs::path& out_dir, const DashboardOptions& options) {
  return render_dashboard(dashboard_model(history, options), out_dir, options);
}

}  // namespace sc
