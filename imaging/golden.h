// Golden images: what people judge by eye (BRDF lobes over their 2D domains, the noise
// pattern, and for every function with a 2D domain or an interpretable 2D slice through one
// the ULP error of every pixel as a heatmap), stored in golden/images/ through OpenImageIO:
// EXR for the float data a test compares (one channel per component of the function's
// result), PNG views for people, and a JSON sidecar per image that says which function it
// shows, what the axes are, and the scale of each PNG (the legend: the dashboard draws it).
// A test compares a fresh render with the stored EXR per pixel, as idiff does: a pixel fails
// when one of its components moved by more than its tolerance, and the image fails when more
// pixels failed than its budget. A failure writes the actual image and a difference image
// beside the test output and names them. Only `shaderconf-golden --update` writes golden/;
// tests never do.
//
// Kept out of the harness library: OpenImageIO pulls in dozens of shared libraries that the
// device machine (no package archive) does not have, and `shaderconf run` needs none of them.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "harness/compile/compiler.h"
#include "harness/vulkan/context.h"
#include "harness/run/suite_runner.h"

namespace sc::golden {

// How the value PNG shows the function's result (the ULP heatmap is always the same ramp).
enum class ValueView {
  log_grey,     // component 0, log10 between the smallest positive value above 1e-6 of the peak and the peak
  linear_grey,  // component 0 on [0, 1]
  vector_rgb,   // components 0..2 of a vector in [-1, 1]^3 as (v + 1) / 2 (the normal-map convention)
};

// A 2D picture of a function under test: pixel (x, y) evaluates `function` at inputs(x, y).
// Row 0 is the top of the picture.
struct Rendered;
struct GoldenImage {
  std::string name;      // file stem: golden/images/<name>.exr, <name>.png, <name>_ulp.png, <name>.json
  std::string function;  // registry id
  int width = 256, height = 256;
  std::function<std::vector<float>(int x, int y)> inputs;
  std::string caption;   // what the axes are and what is held fixed, for the dashboard
  ValueView view = ValueView::log_grey;
  // Instead of `inputs`: a picture that runs its own kernels (the shadow scenes) and judges
  // each pixel itself.
  std::function<Rendered(Context&, Compiler&)> scene;
};
const std::vector<GoldenImage>& images();

struct Rendered {
  int width = 0, height = 0, channels = 1;
  std::vector<float> gpu;          // channels values per pixel: the function's result
  std::vector<double> reference;   // the reference value, likewise
  // Per pixel: the largest distance of a component from the reference, as the suite's
  // statistics count it (ULP; in ulp(abs_floor) below the function's abs_floor; on the
  // circle for the noise); NaN where unconstrained or non-finite.
  std::vector<double> ulp_error;
  // Per value (channels per pixel): the width of the component's allowed set in ULP, +inf
  // where unconstrained: two conformant drivers can be that far apart.
  std::vector<double> tolerance;
  // Values outside their allowed set: a render that is not conformant is no golden record
  // (shaderconf-golden refuses to write it, the test fails on it).
  size_t outside_allowed = 0;
};
Rendered render(Context& ctx, Compiler& compiler, const GoldenImage& g);

struct Comparison {
  size_t failed = 0, budget = 0, pixels = 0;
  double worst_ulps = 0;
  int worst_x = -1, worst_y = -1, worst_channel = 0;
  float worst_golden = 0, worst_actual = 0;
  bool passed() const { return failed <= budget; }
};
// Per pixel and component: |actual - golden| in ULP of the golden value against the pixel's
// tolerance (the width of the allowed set: two conformant results can be that far apart).
// Budget: 0.
Comparison compare(const std::vector<float>& golden, const Rendered& actual);

void write_exr(const std::filesystem::path& p, int w, int h, const std::vector<float>& data, int channels = 1);
// All channels, interleaved; *channels receives their number.
std::vector<float> read_exr(const std::filesystem::path& p, int* w, int* h, int* channels = nullptr);

// The scale a PNG view was drawn with: value lo is black, hi white (or the ramp's end).
struct ViewScale {
  double lo = 0, hi = 0;
  std::string mapping;  // "log10", "linear", "log(1 + ulp)", "(v + 1) / 2 per channel"
};
// A PNG for people: values mapped to grey by log scale (lobe) or linearly, or ULP errors to a
// colour ramp (black -> red -> yellow -> white on log(1 + e), magenta where not finite).
// `scale`, where given, is used instead of one from the values (two images on one scale).
ViewScale write_png_view(const std::filesystem::path& p, int w, int h, const std::vector<double>& values, bool heatmap,
                         bool linear = false, const ViewScale* scale = nullptr);
// The value view of a render as `view` says (on `scale` where given).
ViewScale write_value_view(const std::filesystem::path& p, const Rendered& r, ValueView view,
                           const ViewScale* scale = nullptr);

// <name>.json beside the images: format "shaderconf-golden-image", the function id, the
// caption, the files and the scales of both views (see harness/report/dashboard.h).
void write_sidecar(const std::filesystem::path& p, const GoldenImage& g, const Rendered& r, const ViewScale& value,
                   const ViewScale& ulp, const std::string& device);

std::filesystem::path golden_dir();  // <checkout>/golden/images

// A failed comparison, written for people and the dashboard where a CI artifact or
// `shaderconf dashboard --golden-output ROOT` finds it: in ROOT/<function>/,
//   <name>_expected.png, <name>_actual.png  the value views of the stored record and of the
//                                           fresh render, on one scale (the record's);
//   <name>_diff.png   per pixel the largest distance of a component between the two in ULP, on
//                     the heatmaps' ramp (log(1 + ulp) from 0 to the largest; magenta where one
//                     of the two is NaN), with the colour scale and its range drawn under the
//                     picture, so that the file alone says what a colour means;
//   <name>_actual.exr the fresh render's data;
//   <name>.json       the sidecar, "format": "shaderconf-golden-comparison": function, caption,
//                     summary (the failure message), the worst pixel and the three views with
//                     their scales, as the committed sidecars give theirs (the page's legends).
struct ComparisonFiles {
  std::filesystem::path dir, expected, actual, difference, data, sidecar;
};
ComparisonFiles comparison_files(const std::filesystem::path& root, const GoldenImage& g);

struct Checked {
  Comparison comparison;
  std::string message;    // on a failure: what moved, and where the files are
  ComparisonFiles files;  // written only on a failure
};
// A fresh render against the stored record (compare): on a failure writes the files above;
// on a pass removes those an earlier failure left, so that what lies there is this build's.
Checked check(const std::filesystem::path& root, const GoldenImage& g, const std::vector<float>& stored,
              const Rendered& actual);

}  // namespace sc::golden
