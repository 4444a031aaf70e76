// Golden images: what people judge by eye (BRDF lobes over their 2D domains, and the ULP error
// of every pixel as a heatmap), stored in golden/images/ through OpenImageIO: EXR for the float
// data a test compares, PNG views for people. A test compares a fresh render with the stored
// EXR per pixel, as idiff does: a pixel fails when it moved by more than its tolerance, and the
// image fails when more pixels failed than its budget. A failure writes the actual image and a
// difference image beside the test output and names them. Only `shaderconf-golden --update`
// writes golden/; tests never do.
//
// Kept out of the harness library: OpenImageIO pulls in dozens of shared libraries that the
// device machine (no package archive) does not have, and `shaderconf run` needs none of them.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "harness/suite.h"

namespace sc::golden {

// A 2D picture of a function under test: pixel (x, y) evaluates `function` at inputs(x, y).
struct GoldenImage {
  std::string name;      // file stem: golden/images/<name>.exr, <name>.png, <name>_ulp.png
  std::string function;  // registry id
  int width = 256, height = 256;
  std::function<std::vector<float>(int x, int y)> inputs;
  std::string caption;   // what the axes are, for the dashboard
  bool linear_view = false;  // PNG view on a linear scale (values in [0, 1]) instead of log10
};
const std::vector<GoldenImage>& images();

struct Rendered {
  int width = 0, height = 0;
  std::vector<float> gpu;          // one value per pixel (component 0 of the result)
  std::vector<double> reference;   // the reference value
  std::vector<double> ulp_error;   // |gpu - reference| in ULP; NaN where unconstrained
  std::vector<double> tolerance;   // width of the allowed set in ULP; +inf where unconstrained
};
Rendered render(SuiteRunner& runner, const GoldenImage& g);

struct Comparison {
  size_t failed = 0, budget = 0, pixels = 0;
  double worst_ulps = 0;
  int worst_x = -1, worst_y = -1;
  float worst_golden = 0, worst_actual = 0;
  bool passed() const { return failed <= budget; }
};
// Per pixel: |actual - golden| in ULP of the golden value against the pixel's tolerance (the
// width of the allowed set: two conformant results can be that far apart). Budget: 0.
Comparison compare(const std::vector<float>& golden, const Rendered& actual);

void write_exr(const std::filesystem::path& p, int w, int h, const std::vector<float>& data);
std::vector<float> read_exr(const std::filesystem::path& p, int* w, int* h);
// A PNG for people: values mapped to grey by log scale (lobe), or ULP errors to a colour ramp.
void write_png_view(const std::filesystem::path& p, int w, int h, const std::vector<double>& values, bool heatmap,
                    bool linear = false);

std::filesystem::path golden_dir();  // <checkout>/golden/images

}  // namespace sc::golden
