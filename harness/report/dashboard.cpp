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
#include "harness/report/results.h"
#include "harness/report/schema.h"

namespace sc {

namespace fs = std::filesystem;

namespace {

std::string esc(const std::string& s) {
  std::string out;
  // The page is UTF-8; a golden file's name or a recorded path may not be (schema.h, utf8_text).
  for (char c : utf8_text(s)) {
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
};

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
    GoldenSidecar s{j.value("name", ""), j.value("function", ""), j.value("caption", ""), j.value("summary", ""), {}};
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
table.summary{border-collapse:collapse;margin-bottom:1.5em} .summary td,.summary th{border:1px solid #ccc;padding:2px 8px;text-align:right}
.summary td:first-child,.summary th:first-child{text-align:left}
.panel{background:#fff;border:1px solid #ddd;border-radius:6px;padding:1em;margin:0 0 1.2em}
.panel:target{outline:3px solid #e8a33d}
.findings{font-size:.9em;margin:.3em 0;padding-left:1.2em;overflow-wrap:anywhere}
.drivers{display:flex;flex-wrap:wrap;gap:1.2em}
.driver{border-left:3px solid #9ab;padding-left:.8em;flex:0 1 450px;min-width:0} .driver:target{outline:3px solid #e8a33d}
code{font-size:.92em;overflow-wrap:anywhere}
section.changes{background:#fff;border:1px solid #ddd;border-left:4px solid #b3261e;border-radius:6px;padding:.6em 1em;margin:0 0 1.2em}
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
.golden img{max-width:320px;border:1px solid #ccc;margin-right:.5em;image-rendering:pixelated} .none{color:#777;font-style:italic}
.golden figure{display:inline-block;vertical-align:top;margin:0 1em .8em 0;max-width:340px} .golden .set{margin-bottom:.6em}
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
nlohmann::json latest_results(const nlohmann::json& latest_document, const std::vector<const nlohmann::json*>& records) {
  nlohmann::json doc = latest_document, fns = nlohmann::json::array(), ids = nlohmann::json::array();
  for (const auto* r : records) {
    fns.push_back(*r);
    ids.push_back((*r)["id"]);
  }
  doc["functions"] = std::move(fns);
  doc["selection"] = {{"functions", std::move(ids)}};
  return doc;
}

// One driver against its baseline, by the gate's comparison (harness/report/gate.h).
struct BaselineComparison {
  std::string problem;  // why nothing was compared; empty when it was
  std::optional<GateReport> report;
  nlohmann::json baseline;
  std::vector<std::string> worse, better, added, missing;  // ids in the gate's order
  std::map<std::string, std::string> change;              // id -> "worse", "better", "new"

  std::optional<uint64_t> baseline_max(const std::string& id) const {
    if (!baseline.is_object() || !baseline["functions"].contains(id)) return std::nullopt;
    const auto& st = baseline["functions"][id].value("stats", nlohmann::json::object());
    return st.contains("max_ulp") ? std::optional<uint64_t>(st["max_ulp"].get<uint64_t>()) : std::nullopt;
  }
};

BaselineComparison compare_with_baseline(const fs::path& dir, const std::string& driver, const nlohmann::json& latest) {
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
    c.baseline = read_baseline_file(path);
    c.report = gate(c.baseline, latest, path.string(), "the latest results of " + driver);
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
std::string changes_html(const std::string& driver, const std::string& title, const BaselineComparison& c) {
  std::ostringstream s;
  s << "<div class=\"driver-changes\" data-driver=\"" << esc(driver) << "\"><h3>" << esc(title) << "</h3>\n";
  if (!c.report) {
    s << "<p class=\"none\" data-not-compared=\"" << esc(driver) << "\">" << esc(c.problem) << "</p></div>\n";
    return s.str();
  }
  const GateReport& rep = *c.report;
  s << "<p class=\"against\">against <code>" << esc(rep.baseline_display) << "</code>";
  if (c.baseline.contains("from_results") && c.baseline["from_results"].contains("git"))
    s << " (recorded at " << esc(c.baseline["from_results"]["git"].value("commit", "").substr(0, 7)) << ")";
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
  for (auto it = runs.rbegin(); it != runs.rend(); ++it)
    for (const auto* f : by_run[it->id])
      if (file_of.emplace(f->id, f->file).second) ids.push_back(f->id);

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
  // The results documents, read once each and only those that hold a latest result: the
  // worst inputs and findings are in them, not in the rows.
  std::map<int64_t, nlohmann::json> documents;
  auto document_of = [&](int64_t run) -> const nlohmann::json& {
    auto it = documents.find(run);
    if (it == documents.end()) it = documents.emplace(run, history.document(run)).first;
    return it->second;
  };
  auto record_of = [&](const HistoryFunction* f) -> const nlohmann::json* {
    const nlohmann::json& doc = document_of(f->run_id);
    if (!doc.is_object() || !doc.contains("functions") || !doc["functions"].is_array()) return nullptr;
    for (const auto& r : doc["functions"])
      if (r.is_object() && r.value("id", "") == f->id) return &r;
    return nullptr;
  };

  // Each driver's latest result of every function against its baseline.
  std::map<std::string, BaselineComparison> against;
  for (const auto& d : drivers) {
    std::vector<const nlohmann::json*> records;
    for (const auto& id : ids)
      if (const HistoryFunction* f = latest_of(d, id))
        if (const nlohmann::json* r = record_of(f)) records.push_back(r);
    against[d] = compare_with_baseline(options.baseline_dir, d, latest_results(document_of(runs_of[d].back()->id), records));
  }

  const std::vector<GoldenSidecar> sidecars = golden_sidecars(options.golden_dir, "shaderconf-golden-image");
  const std::vector<GoldenSidecar> comparisons =
      golden_sidecars(options.golden_output_dir, "shaderconf-golden-comparison");
  std::set<fs::path> claimed;
  for (const auto& sc : sidecars)
    for (const auto& v : sc.views) claimed.insert(v.file);

  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw Error("cannot create the dashboard directory " + out_dir.string() + ": " + ec.message());

  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"><title>" << esc(options.title)
    << "</title>\n<script>" << kErrorCapture << "</script>\n<style>" << kStyle << "</style></head>\n<body>\n<h1>"
    << esc(options.title) << "</h1>\n<p>" << runs.size() << " recorded runs on " << drivers.size() << " drivers; "
    << (left_out ? std::to_string(left_out) + " runs of uncommitted trees left out (--committed-only); " : std::string())
    << ids.size() << " functions. Generated " << esc(iso_time_now()) << " by <code>shaderconf dashboard</code>"
    << " from <code>" << esc(history.path().string()) << "</code>.</p>\n";
  if (runs.empty()) h << "<p class=\"none\">The history is empty: run <code>shaderconf run</code> first.</p>\n";

  // First what changed: a person who opens the page after a red CI run starts here.
  h << "<section class=\"changes\" id=\"changes\"><h2>Changed since the baseline</h2>\n";
  if (drivers.empty()) h << "<p class=\"none\">No run recorded: nothing to compare.</p>\n";
  for (const auto& d : drivers) h << changes_html(d, driver_title(d), against[d]);
  h << "</section>\n";

  // Summary: every function, its change, latest verdict and errors per driver, linked to its
  // panel; sortable by every column (data-v is the key the page's script sorts by).
  static const std::map<std::string, int> kChangeRank = {{"worse", 0}, {"better", 1}, {"new", 2}};
  static const std::map<std::string, int> kVerdictRank = {{"error", 0}, {"flaky", 1}, {"fail", 2}, {"missing", 3},
                                                           {"skipped", 4}, {"pass", 5}};
  h << "<table class=\"summary\"><thead><tr><th></th>";
  for (const auto& d : drivers) h << "<th colspan=\"4\">" << esc(driver_title(d)) << "</th>";
  h << "</tr><tr><th class=\"sortable\" data-col=\"0\" title=\"click to sort\">function</th>";
  for (size_t i = 0; i < drivers.size(); ++i) {
    int col = int(1 + 4 * i);
    for (const char* name : {"change", "verdict", "max ULP", "p99.9"})
      h << "<th class=\"sortable\" data-col=\"" << col++ << "\" title=\"click to sort\">" << name << "</th>";
  }
  h << "</tr></thead><tbody>\n";
  for (const auto& id : ids) {
    h << "<tr data-function=\"" << esc(id) << "\"><td data-v=\"" << esc(id) << "\"><a href=\"#" << dashboard_anchor(id)
      << "\">" << esc(id) << "</a></td>";
    for (const auto& d : drivers) {
      const BaselineComparison& c = against[d];
      const auto ch = c.change.find(id);
      const std::string change = ch != c.change.end() ? ch->second : "";
      h << "<td class=\"change-" << (change.empty() ? "none" : change) << "\" data-v=\""
        << (change.empty() ? (c.report ? 3 : 4) : kChangeRank.at(change)) << "\">"
        << (change.empty() ? (c.report ? "" : "no baseline") : change) << "</td>";
      const HistoryFunction* f = latest_of(d, id);
      if (!f) {
        h << "<td class=\"none\" data-v=\"9\">not run</td><td data-v=\"-1\"></td><td data-v=\"-1\"></td>";
        continue;
      }
      const std::string v = f->flaky ? "flaky" : f->verdict;
      const auto rank = kVerdictRank.find(v);
      h << "<td class=\"" << esc(v) << "\" data-v=\"" << (rank != kVerdictRank.end() ? rank->second : 6) << "\">" << esc(v)
        << "</td><td data-v=\"" << f->max_ulp << "\">" << compact(f->max_ulp) << "</td><td data-v=\"" << f->p999_ulp
        << "\">" << compact(f->p999_ulp) << "</td>";
    }
    h << "</tr>\n";
  }
  h << "</tbody></table>\n<input id=\"filter\" type=\"search\" placeholder=\"filter functions\">\n";

  auto copy_in = [&](const fs::path& root, const fs::path& rel, const fs::path& into) {
    const fs::path dst = out_dir / into / rel;
    fs::create_directories(dst.parent_path(), ec);
    fs::copy_file(root / rel, dst, fs::copy_options::overwrite_existing, ec);
    if (ec) throw Error("cannot copy the image " + (root / rel).string() + ": " + ec.message());
    return (into / rel).generic_string();
  };
  auto figure = [&](const fs::path& root, const fs::path& into, const GoldenView& v, const std::string& caption) {
    return "<figure><img src=\"" + esc(copy_in(root, v.file, into)) + "\" alt=\"" + esc(v.file.generic_string()) +
           "\"><figcaption>" + esc(caption) + ": " + esc(v.file.filename().string()) + legend_html(v) +
           "</figcaption></figure>";
  };
  // This build's failed comparison of a golden image: expected, actual, difference.
  auto comparison_html = [&](const GoldenSidecar& c) {
    std::string out = "<div class=\"comparison\" data-comparison=\"" + esc(c.name) +
                      "\"><p class=\"fail\">This build's comparison failed: " + esc(c.summary) + "</p>";
    for (const auto& v : c.views)
      out += figure(options.golden_output_dir, "this-run", v,
                    v.kind == "expected" ? "expected (committed)" : v.kind == "actual" ? "actual (this build)" : "difference");
    return out + "</div>";
  };

  for (const auto& id : ids) {
    h << "<section class=\"panel\" id=\"" << dashboard_anchor(id) << "\" data-function=\"" << esc(id) << "\" data-file=\""
      << esc(file_of[id]) << "\">\n<h2><a href=\"#" << dashboard_anchor(id) << "\">" << esc(id) << "</a> <small>"
      << esc(file_of[id]) << "</small></h2>\n<div class=\"drivers\">\n";
    // One scale per function for every driver, so that two drivers compare by eye.
    std::vector<const HistoryFunction*> latest;
    std::map<std::string, std::vector<TrendPoint>> points;
    double trend_top = 0;
    for (const auto& d : drivers) {
      if (const HistoryFunction* f = latest_of(d, id)) latest.push_back(f);
      for (const auto* r : runs_of[d])
        for (const auto* g : by_run[r->id])
          if (g->id == id) {
            points[d].push_back({r, g});
            trend_top = std::max({trend_top, double(g->max_ulp), double(g->p999_ulp)});
          }
      if (const auto b = against[d].baseline_max(id)) trend_top = std::max(trend_top, double(*b));
    }
    const HistogramScale hist_scale = histogram_scale(latest);
    const LogAxis trend_axis = log_axis(trend_top);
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
      const auto ch = against[d].change.find(id);
      h << "<p><span class=\"" << esc(v) << "\">" << esc(v) << "</span>"
        << (ch != against[d].change.end() ? " (" + ch->second + " than the baseline)" : std::string()) << ", " << f->samples
        << " samples, " << f->values << " values; max " << f->max_ulp << " ULP, p99.9 " << f->p999_ulp << ", mean "
        << fmt(f->mean_ulp) << "; non-finite mismatches " << f->nonfinite << "; " << f->failed << " failed</p>\n";
      // What the record found beside its statistics (a contract row's differences, a driver's
      // measured BC4 palette): its findings in the results document.
      const nlohmann::json* record = record_of(f);
      if (record && record->contains("findings") && (*record)["findings"].is_array() && !(*record)["findings"].empty()) {
        h << "<ul class=\"findings\">";
        for (const auto& x : (*record)["findings"])
          if (x.is_string()) h << "<li>" << esc(x.get<std::string>()) << "</li>";
        h << "</ul>\n";
      }
      h << "<h3>Histogram of the latest result</h3>\n" << histogram_svg(*f, d, hist_scale) << "\n";
      // The worst inputs of that result, as the terminal and the gate's comment quote them.
      const std::vector<GateSample> worst = record ? worst_samples(*record, 3) : std::vector<GateSample>{};
      h << "<div class=\"worst\" data-worst=\"" << worst.size() << "\">";
      if (worst.empty()) {
        h << "<p class=\"none\">no worst input recorded: no value failed or differed from the reference</p>";
      } else {
        h << "<h4>Worst inputs of the latest result (" << esc(sample_kind(worst.front().source)) << ")</h4><ol>";
        for (const auto& w : worst) h << "<li>" << sample_html(id, w) << "</li>";
        h << "</ol>";
      }
      h << "</div>\n<h3>Max and p99.9 over the history</h3>\n"
        << trend_svg(id, d, points[d], trend_axis, against[d].baseline_max(id)) << "\n</div>\n";
    }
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
    for (const auto* sc : sets) {
      h << "<div class=\"set\" data-golden=\"" << esc(sc->name) << "\"><p>" << esc(sc->caption) << "</p>";
      for (const auto& v : sc->views)
        h << figure(options.golden_dir, "golden", v, v.kind == "ulp" ? "ULP error per pixel" : "value");
      // Beside the committed image, this build's, where its comparison failed.
      for (const auto* c : failed)
        if (c->name == sc->name && placed.insert(c).second) h << comparison_html(*c);
      h << "</div>";
    }
    for (const auto* c : failed)
      if (!placed.count(c))
        h << "<div class=\"set\" data-golden=\"" << esc(c->name) << "\"><p>" << esc(c->caption) << "</p>"
          << comparison_html(*c) << "</div>";
    for (const auto& rel : images) {
      const std::string src = copy_in(options.golden_dir, rel, "golden");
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
