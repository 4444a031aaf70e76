#include "harness/golden/golden.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>

#include "harness/error.h"
#include "harness/ulp.h"

#ifndef SHADERCONF_SOURCE_DIR
#define SHADERCONF_SOURCE_DIR "."
#endif

namespace sc::golden {

namespace fs = std::filesystem;

const std::vector<GoldenImage>& images() {
  // Pixel centres of [0, 1]^2; y grows downwards in the file, roughness upwards in the picture.
  static const std::vector<GoldenImage> list = {
      {"D_GGX_lobe", "D_GGX", 256, 256,
       [](int x, int y) { return std::vector<float>{(x + 0.5f) / 256, 1.0f - (y + 0.5f) / 256}; },
       "D_GGX: NdotH along x (0 to 1), roughness up y (0 to 1)"},
      {"V_SmithGGX_lobe", "V_SmithGGX", 256, 256,
       [](int x, int y) { return std::vector<float>{(x + 0.5f) / 256, 1.0f - (y + 0.5f) / 256, 0.5f}; },
       "V_SmithGGX at roughness 0.5: NdotV along x, NdotL up y"},
      // The noise people judge by eye: no visible structure, no banding, at pixel centres of
      // a 256 x 256 corner of the screen.
      {"interleaved_gradient_noise", "interleaved_gradient_noise", 256, 256,
       [](int x, int y) { return std::vector<float>{x + 0.5f, y + 0.5f}; },
       "interleaved_gradient_noise at the pixel centres of a 256 x 256 screen corner", true},
  };
  return list;
}

fs::path golden_dir() { return fs::path(SHADERCONF_SOURCE_DIR) / "golden" / "images"; }

Rendered render(SuiteRunner& runner, const GoldenImage& g) {
  const FunctionUnderTest* f = Registry::global().find(g.function);
  if (!f) throw Error("golden image " + g.name + ": no function " + g.function);
  std::vector<float> in;
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      const auto v = g.inputs(x, y);
      in.insert(in.end(), v.begin(), v.end());
    }
  const auto out = runner.evaluate(*f, in);
  Rendered r;
  r.width = g.width;
  r.height = g.height;
  const size_t n = size_t(g.width) * g.height;
  const int win = f->input_width(), wout = f->output_width();
  for (size_t i = 0; i < n; ++i) {
    const float gpu = out[i * size_t(wout)];
    // The pixel's reference and allowed set, through the same judge the suite uses.
    Judgement j;
    f->judge(&in[i * size_t(win)], &out[i * size_t(wout)], 0, 1, j);
    std::vector<double> ref(static_cast<size_t>(wout), 0.0);
    f->values(&in[i * size_t(win)], ref.data());
    r.gpu.push_back(gpu);
    r.reference.push_back(ref[0]);
    const bool unconstrained = j.unconstrained > 0;
    const float rf = nearest_float(ref[0]);
    r.ulp_error.push_back(unconstrained || !std::isfinite(gpu) || !std::isfinite(rf) ? NAN : double(ulp_distance(gpu, rf)));
    r.tolerance.push_back(unconstrained ? INFINITY : double(j.width.count() ? j.width.max_ulp() : 0));
  }
  return r;
}

Comparison compare(const std::vector<float>& golden, const Rendered& a) {
  Comparison c;
  c.pixels = a.gpu.size();
  if (golden.size() != a.gpu.size()) {
    c.failed = c.pixels;
    return c;
  }
  for (size_t i = 0; i < c.pixels; ++i) {
    const float g = golden[i], v = a.gpu[i];
    double d;
    if (std::isnan(g) || std::isnan(v)) d = (std::isnan(g) && std::isnan(v)) ? 0 : INFINITY;
    else d = double(ulp_distance(g, v));
    if (d > a.tolerance[i]) {
      ++c.failed;
      if (d > c.worst_ulps || c.worst_x < 0) {
        c.worst_ulps = d;
        c.worst_x = int(i % size_t(a.width));
        c.worst_y = int(i / size_t(a.width));
        c.worst_golden = g;
        c.worst_actual = v;
      }
    }
  }
  return c;
}

void write_exr(const fs::path& p, int w, int h, const std::vector<float>& data) {
  fs::create_directories(p.parent_path());
  auto out = OIIO::ImageOutput::create(p.string());
  if (!out) throw Error("cannot create " + p.string() + ": " + OIIO::geterror());
  OIIO::ImageSpec spec(w, h, 1, OIIO::TypeDesc::FLOAT);
  spec.attribute("compression", "zip");
  if (!out->open(p.string(), spec) || !out->write_image(OIIO::TypeDesc::FLOAT, data.data()) || !out->close())
    throw Error("cannot write " + p.string() + ": " + out->geterror());
}

std::vector<float> read_exr(const fs::path& p, int* w, int* h) {
  auto in = OIIO::ImageInput::open(p.string());
  if (!in) throw Error("cannot read golden image " + p.string() + ": " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  *w = spec.width;
  *h = spec.height;
  std::vector<float> data(size_t(spec.width) * spec.height * size_t(spec.nchannels));
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, data.data()))
    throw Error("cannot read " + p.string() + ": " + in->geterror());
  if (spec.nchannels != 1) {  // keep channel 0
    std::vector<float> one(size_t(spec.width) * spec.height);
    for (size_t i = 0; i < one.size(); ++i) one[i] = data[i * size_t(spec.nchannels)];
    return one;
  }
  return data;
}

void write_png_view(const fs::path& p, int w, int h, const std::vector<double>& values, bool heatmap,
                    bool linear) {
  fs::create_directories(p.parent_path());
  std::vector<unsigned char> rgb(size_t(w) * h * 3);
  // Heatmaps (ULP errors) on log(1 + e) from 0; lobes on log10 between the smallest positive
  // value above a millionth of the peak and the peak, so a lobe spanning decades shows.
  double top = 0;
  for (double v : values)
    if (std::isfinite(v)) top = std::max(top, v);
  double bottom = top * 1e-6;
  if (!heatmap)
    for (double v : values)
      if (std::isfinite(v) && v > top * 1e-6) bottom = std::min(bottom == top * 1e-6 ? v : bottom, v);
  for (size_t i = 0; i < values.size(); ++i) {
    const double v = values[i];
    unsigned char* px = &rgb[3 * i];
    if (!std::isfinite(v)) {  // unconstrained or non-finite: magenta
      px[0] = 255; px[1] = 0; px[2] = 255;
      continue;
    }
    const double t = heatmap  ? (top > 0 ? std::log1p(std::max(v, 0.0)) / std::log1p(top) : 0)
                     : linear ? std::clamp(v, 0.0, 1.0)
                              : (v <= bottom || top <= bottom ? 0 : std::log(v / bottom) / std::log(top / bottom));
    if (heatmap) {  // black -> red -> yellow -> white
      px[0] = (unsigned char)(255 * std::clamp(3 * t, 0.0, 1.0));
      px[1] = (unsigned char)(255 * std::clamp(3 * t - 1, 0.0, 1.0));
      px[2] = (unsigned char)(255 * std::clamp(3 * t - 2, 0.0, 1.0));
    } else {
      px[0] = px[1] = px[2] = (unsigned char)(255 * t);
    }
  }
  auto out = OIIO::ImageOutput::create(p.string());
  if (!out) throw Error("cannot create " + p.string());
  OIIO::ImageSpec spec(w, h, 3, OIIO::TypeDesc::UINT8);
  if (!out->open(p.string(), spec) || !out->write_image(OIIO::TypeDesc::UINT8, rgb.data()) || !out->close())
    throw Error("cannot write " + p.string() + ": " + out->geterror());
}

}  // namespace sc::golden
