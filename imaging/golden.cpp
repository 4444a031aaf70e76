#include "imaging/golden.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "harness/core/checkout.h"
#include "harness/core/error.h"
#include "imaging/shadow_images.h"
#include "harness/report/results.h"
#include "reference/numerics/ulp.h"


namespace sc::golden {

namespace fs = std::filesystem;

namespace {

float across(int x, int w) { return (float(x) + 0.5f) / float(w); }         // pixel centres of [0, 1], left to right
float upwards(int y, int h) { return 1.0f - (float(y) + 0.5f) / float(h); }  // bottom to top

// Octahedral map (Meyer et al. 2010, "On Floating-Point Normal Vectors"): (u, v) of [-1, 1]^2
// onto the unit sphere, the upper hemisphere inside the diamond |u| + |v| <= 1.
glm::dvec3 octahedral(double u, double v) {
  glm::dvec3 n(u, v, 1 - std::fabs(u) - std::fabs(v));
  if (n.z < 0) n = glm::dvec3((1 - std::fabs(v)) * (u < 0 ? -1 : 1), (1 - std::fabs(u)) * (v < 0 ? -1 : 1), n.z);
  return glm::normalize(n);
}

float code10(double unit) { return float(std::nearbyint((unit * 0.5 + 0.5) * 1023) / 1023); }

}  // namespace

// One image per function with a 2D domain or a 2D slice a reader can interpret. No heatmap,
// and why:
//   Fd_Lambert, encode_normal_r10g10b10a2: each output component depends on one input
//     component only (c / pi, n * 0.5 + 0.5): a 2D picture would be a 1D curve repeated.
//   pdf_cosine_hemisphere, select_cascade_*, shadow_distance_fade*: one scalar input.
//   linearize_depth_*: one scalar input; the camera is a GlobalUBO constant of each registered
//     function (six discrete cameras), not an axis a picture can sweep.
//   pcg_hash, sobol_sample: integer maths judged bit for bit on every value: the error is 0
//     by contract everywhere, and the value picture is white noise.
//   prepare_shadow_proj, blocker_search, blend_cascade_shadow: scene functions whose checks
//     (suite/scenes/shadow_scene.h) have no per-pixel value over an interpretable 2D picture yet:
//     the projection's gradients are constant per plane and cascade, the blocker search runs
//     at random receivers, the cascade blend is judged on the step between 48 draws. A
//     picture of each needs a scene of its own; not done yet. sample_shadow_pcf and
//     sample_shadow_pcss have theirs: the occluder scene below, with ULP heatmaps.
//   interleaved_gradient_noise_temporal: its golden record is the spatial pattern's; its
//     frame axis is judged on the circle by the suite, and a raw-float golden of it would be
//     compared in raw ULP near the wrap at 0, stricter than the circular width allows.
const std::vector<GoldenImage>& images() {
  // The lobes and the noise at 256 x 256; the heatmaps of the other 2D slices at 128 x 128,
  // enough to see where the error lives, small enough to keep the repository lean. Fixed
  // inputs are generic (no axis-aligned frame, no exact zero), so the rounding shows.
  static const std::vector<GoldenImage> list = {
      {"D_GGX_lobe", "D_GGX", 256, 256,
       [](int x, int y) { return std::vector<float>{across(x, 256), upwards(y, 256)}; },
       "D_GGX: NdotH along x (0 to 1), roughness up y (0 to 1)"},
      {"V_SmithGGX_lobe", "V_SmithGGX", 256, 256,
       [](int x, int y) { return std::vector<float>{across(x, 256), upwards(y, 256), 0.5f}; },
       "V_SmithGGX at roughness 0.5: NdotV along x, NdotL up y"},
      // The noise people judge by eye: no visible structure, no banding, at pixel centres of
      // a 256 x 256 corner of the screen.
      {"interleaved_gradient_noise", "interleaved_gradient_noise", 256, 256,
       [](int x, int y) { return std::vector<float>{x + 0.5f, y + 0.5f}; },
       "interleaved_gradient_noise at the pixel centres of a 256 x 256 screen corner", ValueView::linear_grey},
      {"F_Schlick_heatmap", "F_Schlick", 128, 128,
       [](int x, int y) {
         const float f0 = upwards(y, 128);
         return std::vector<float>{across(x, 128), f0, f0, f0};
       },
       "F_Schlick: VdotH along x (0 to 1), F0 = (f, f, f) up y (0 to 1); all three channels", ValueView::linear_grey},
      {"pdf_ggx_vndf_heatmap", "pdf_ggx_vndf", 128, 128,
       [](int x, int y) { return std::vector<float>{across(x, 128), 0.7f, 0.8f, upwards(y, 128)}; },
       "pdf_ggx_vndf at NdotV 0.7, VdotH 0.8: NdotH along x (0 to 1), roughness up y (0 to 1)"},
      {"mis_power_heuristic_heatmap", "mis_power_heuristic", 128, 128,
       [](int x, int y) {
         return std::vector<float>{float(std::pow(10.0, -4 + 8 * double(across(x, 128)))),
                                   float(std::pow(10.0, -4 + 8 * double(upwards(y, 128))))};
       },
       "mis_power_heuristic: pdf_a along x, pdf_b up y, both log-spaced over 1e-4 to 1e4", ValueView::linear_grey},
      {"rotate_y_heatmap", "rotate_y", 128, 128,
       [](int x, int y) {
         const double yaw = -M_PI + 2 * M_PI * double(across(x, 128)), phi = -M_PI + 2 * M_PI * double(upwards(y, 128));
         return std::vector<float>{float(0.8 * std::cos(phi)), 0.6f, float(0.8 * std::sin(phi)),
                                   float(std::sin(yaw)), float(std::cos(yaw))};
       },
       "rotate_y: yaw along x (-pi to pi, s and c its float sine and cosine), d = (0.8 cos phi, 0.6, 0.8 sin phi) "
       "with phi up y (-pi to pi); error absolute in ulp(1) (abs_floor 1)",
       ValueView::vector_rgb},
      {"get_shading_normal_heatmap", "get_shading_normal", 128, 128,
       [](int x, int y) {
         return std::vector<float>{0.26726124f, 0.53452248f, 0.80178373f,  // normalize(1, 2, 3)
                                   0.8f, -0.1f, -0.2f, 1.0f,               // non-unit, not orthogonal to N
                                   across(x, 128), upwards(y, 128), 1.0f};
       },
       "get_shading_normal: BC5 texel r along x, g up y (0 to 1; outside the inscribed disk z clamps to 0), "
       "N = normalize(1, 2, 3), tangent (0.8, -0.1, -0.2, +1), normal_scale 1; error absolute in ulp(1)",
       ValueView::vector_rgb},
      {"decode_normal_r10g10b10a2_heatmap", "decode_normal_r10g10b10a2", 128, 128,
       [](int x, int y) {
         const glm::dvec3 n = octahedral(2 * double(across(x, 128)) - 1, 2 * double(upwards(y, 128)) - 1);
         return std::vector<float>{code10(n.x), code10(n.y), code10(n.z), 1.0f};
       },
       "decode_normal_r10g10b10a2 over the sphere: octahedral u along x, v up y (upper hemisphere inside the "
       "diamond), each normal encoded to the nearest 10-bit codes; error absolute in ulp(1)",
       ValueView::vector_rgb},
      {"sample_cosine_hemisphere_heatmap", "sample_cosine_hemisphere", 128, 128,
       [](int x, int y) { return std::vector<float>{across(x, 128), upwards(y, 128)}; },
       "sample_cosine_hemisphere: xi.x along x, xi.y up y (0 to 1); error absolute in ulp(1)", ValueView::vector_rgb},
      {"sample_ggx_vndf_heatmap", "sample_ggx_vndf", 128, 128,
       [](int x, int y) { return std::vector<float>{0.5f, 0.0f, 0.8660254f, 0.5f, across(x, 128), upwards(y, 128)}; },
       "sample_ggx_vndf at Ve 30 degrees from the normal, roughness 0.5: xi.x along x, xi.y up y; error "
       "absolute in ulp(1)",
       ValueView::vector_rgb},
      {"russian_roulette_heatmap", "russian_roulette", 128, 128,
       [](int x, int y) { return std::vector<float>{across(x, 128), upwards(y, 128), 0.25f, 2.0f, 0.5f}; },
       "russian_roulette at bounce 2, rand_val 0.5: throughput.r along x, throughput.g up y (0 to 1), "
       "throughput.b 0.25; channels (survival probability, survive)",
       ValueView::linear_grey},
      // The occluder scene of suite/scenes/shadow_scene.h from above, one pixel per shadow-map texel.
      {"sample_shadow_pcf_occluder_r1", "sample_shadow_pcf", 128, 128, nullptr,
       "sample_shadow_pcf, radius 1, of the occluder scene from above: texels 48-175 along x, 64-191 down y of "
       "the 256-texel map (a box at depth 0.6, a bar at 0.8 over a receiver at 0.4); error absolute in ulp(1)",
       ValueView::linear_grey, [](Context& c, Compiler& k) { return shadow_pcf_image(c, k, 1); }},
      {"sample_shadow_pcf_occluder_r3", "sample_shadow_pcf", 128, 128, nullptr,
       "sample_shadow_pcf, radius 3, of the occluder scene from above: texels 48-175 along x, 64-191 down y of "
       "the 256-texel map (a box at depth 0.6, a bar at 0.8 over a receiver at 0.4); error absolute in ulp(1)",
       ValueView::linear_grey, [](Context& c, Compiler& k) { return shadow_pcf_image(c, k, 3); }},
      {"sample_shadow_pcss_occluder", "sample_shadow_pcss", 128, 128, nullptr,
       "sample_shadow_pcss of the same window (search radius 0.03 UV, penumbra (blocker - receiver) / 8 UV: "
       "6.4 texels under the box, 12.8 under the bar), rotated per pixel by the noise of gl_FragCoord; error "
       "absolute in ulp(1) from the middle of the allowed range; magenta: unconstrained",
       ValueView::linear_grey, [](Context& c, Compiler& k) { return shadow_pcss_image(c, k); }},
  };
  return list;
}

fs::path golden_dir() { return current_checkout() / "golden" / "images"; }

Rendered render(Context& ctx, Compiler& compiler, const GoldenImage& g) {
  if (g.scene) return g.scene(ctx, compiler);
  SuiteRunner runner(ctx, compiler);
  const FunctionUnderTest* f = Registry::global().find(g.function);
  if (!f) throw Error("golden image " + g.name + ": no function " + g.function);
  const int win = f->input_width(), wout = f->output_width();
  std::vector<float> in;
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      const auto v = g.inputs(x, y);
      if (int(v.size()) != win)
        throw Error("golden image " + g.name + ": " + std::to_string(v.size()) + " inputs per pixel, " + g.function +
                    " takes " + std::to_string(win));
      in.insert(in.end(), v.begin(), v.end());
    }
  const auto out = runner.evaluate(*f, in);
  Rendered r;
  r.width = g.width;
  r.height = g.height;
  r.channels = wout;
  const size_t n = size_t(g.width) * g.height;
  r.gpu.assign(out.begin(), out.begin() + long(n * size_t(wout)));
  r.reference.resize(n * size_t(wout));
  for (size_t i = 0; i < n; ++i) {
    // The pixel's distance and allowed set through the same judge the suite uses, one sample
    // at a time: sample 0 is always in the width subsample, so every pixel gets its width.
    Judgement j;
    j.abs_floor = f->abs_floor;
    std::vector<AllowedFloats> allowed;
    j.allowed_log = &allowed;
    f->kernel().judge(&in[i * size_t(win)], &out[i * size_t(wout)], 0, 1, j);
    std::vector<Real> reference(static_cast<size_t>(wout));
    f->kernel().values(&in[i * size_t(win)], reference.data());
    for (int c = 0; c < wout; ++c) r.reference[i * size_t(wout) + size_t(c)] = double(reference[size_t(c)]);
    r.outside_allowed += j.failed;
    const bool unconstrained = j.unconstrained > 0, nonfinite = j.stats.nonfinite() > 0;
    r.ulp_error.push_back(unconstrained || nonfinite ? NAN : double(j.stats.max_ulp()));
    for (int c = 0; c < wout; ++c) {
      double t;
      if (allowed.size() == size_t(wout))  // one allowed set per component: its own width
        t = allowed[size_t(c)].any ? INFINITY
            : std::isfinite(allowed[size_t(c)].first) && std::isfinite(allowed[size_t(c)].last)
                ? double(ulp_distance(allowed[size_t(c)].first, allowed[size_t(c)].last))
                : INFINITY;
      else  // a judge that measures no per-component width: the widest of the sample's
        t = unconstrained ? INFINITY : double(j.width.count() ? j.width.max_ulp() : 0);
      r.tolerance.push_back(t);
    }
  }
  return r;
}

Comparison compare(const std::vector<float>& golden, const Rendered& a) {
  Comparison c;
  c.pixels = size_t(a.width) * size_t(a.height);
  if (golden.size() != a.gpu.size()) {
    c.failed = c.pixels;
    return c;
  }
  const size_t ch = size_t(a.channels);
  for (size_t i = 0; i < c.pixels; ++i) {
    bool failed = false;
    for (size_t k = 0; k < ch; ++k) {
      const float g = golden[i * ch + k], v = a.gpu[i * ch + k];
      double d;
      if (std::isnan(g) || std::isnan(v)) d = (std::isnan(g) && std::isnan(v)) ? 0 : INFINITY;
      else d = double(ulp_distance(g, v));
      if (d <= a.tolerance[i * ch + k]) continue;
      failed = true;
      if (d > c.worst_ulps || c.worst_x < 0) {
        c.worst_ulps = d;
        c.worst_x = int(i % size_t(a.width));
        c.worst_y = int(i / size_t(a.width));
        c.worst_channel = int(k);
        c.worst_golden = g;
        c.worst_actual = v;
      }
    }
    c.failed += failed;
  }
  return c;
}

void write_exr(const fs::path& p, int w, int h, const std::vector<float>& data, int channels) {
  fs::create_directories(p.parent_path());
  auto out = OIIO::ImageOutput::create(p.string());
  if (!out) throw Error("cannot create " + p.string() + ": " + OIIO::geterror());
  OIIO::ImageSpec spec(w, h, channels, OIIO::TypeDesc::FLOAT);
  if (channels > 1) {  // name them after the result's components, not R, G, B
    spec.channelnames.clear();
    for (int c = 0; c < channels; ++c) spec.channelnames.push_back(std::string(1, "xyzw"[c % 4]));
  }
  spec.attribute("compression", "zip");
  if (!out->open(p.string(), spec) || !out->write_image(OIIO::TypeDesc::FLOAT, data.data()) || !out->close())
    throw Error("cannot write " + p.string() + ": " + out->geterror());
}

std::vector<float> read_exr(const fs::path& p, int* w, int* h, int* channels) {
  auto in = OIIO::ImageInput::open(p.string());
  if (!in) throw Error("cannot read golden image " + p.string() + ": " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  *w = spec.width;
  *h = spec.height;
  if (channels) *channels = spec.nchannels;
  std::vector<float> data(size_t(spec.width) * spec.height * size_t(spec.nchannels));
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, data.data()))
    throw Error("cannot read " + p.string() + ": " + in->geterror());
  return data;
}

namespace {

void write_rgb_png(const fs::path& p, int w, int h, const std::vector<unsigned char>& rgb) {
  fs::create_directories(p.parent_path());
  auto out = OIIO::ImageOutput::create(p.string());
  if (!out) throw Error("cannot create " + p.string());
  OIIO::ImageSpec spec(w, h, 3, OIIO::TypeDesc::UINT8);
  if (!out->open(p.string(), spec) || !out->write_image(OIIO::TypeDesc::UINT8, rgb.data()) || !out->close())
    throw Error("cannot write " + p.string() + ": " + out->geterror());
}

// The heatmaps' ramp at t in [0, 1]: black -> red -> yellow -> white.
void heat_rgb(double t, unsigned char* px) {
  px[0] = (unsigned char)(255 * std::clamp(3 * t, 0.0, 1.0));
  px[1] = (unsigned char)(255 * std::clamp(3 * t - 1, 0.0, 1.0));
  px[2] = (unsigned char)(255 * std::clamp(3 * t - 2, 0.0, 1.0));
}

// A 5x7 font of the characters a legend needs, so that a difference PNG says its own range
// without a font file on the machine (OpenImageIO's text needs FreeType and a font).
const char* glyph(char c) {
  switch (c) {
    case '0': return " ### #   ##  ### # ###  ##   # ### ";
    case '1': return "  #   ##    #    #    #    #   ### ";
    case '2': return " ### #   #    #   #   #   #   #####";
    case '3': return "#####   #   #     #     ##   # ### ";
    case '4': return "   #   ##  # # #  # #####   #    # ";
    case '5': return "######    ####     #    ##   # ### ";
    case '6': return "  ##  #   #    #### #   ##   # ### ";
    case '7': return "#####    #   #   #   #    #    #   ";
    case '8': return " ### #   ##   # ### #   ##   # ### ";
    case '9': return " ### #   ##   # ####    #   #  ##  ";
    case '.': return "                          ##   ##  ";
    case 'e': return "           ### #   #######     ### ";
    case '+': return "       #    #  #####  #    #       ";
    case '-': return "               #####               ";
    case 'U': return "#   ##   ##   ##   ##   ##   # ### ";
    case 'L': return "#    #    #    #    #    #    #####";
    case 'P': return "#### #   ##   ##### #    #    #    ";
    case 'l': return " ##    #    #    #    #    #   ### ";
    case 'o': return "           ### #   ##   ##   # ### ";
    case 'g': return "      #####   ##   # ####    # ### ";
    case 'u': return "          #   ##   ##   ##  ## ## #";
    case 'p': return "          #### #   ##### #    #    ";
    case '(': return "   #   #   #    #    #     #     # ";
    case ')': return " #     #     #    #    #   #   #   ";
    default: return nullptr;  // a space
  }
}

// Draws `text` with its top-left corner at (x, y), each font pixel `s` x `s` image pixels.
void draw_text(std::vector<unsigned char>& rgb, int w, int h, int x, int y, const std::string& text, int s) {
  for (char c : text) {
    if (const char* g = glyph(c))
      for (int gy = 0; gy < 7; ++gy)
        for (int gx = 0; gx < 5; ++gx)
          if (g[gy * 5 + gx] == '#')
            for (int dy = 0; dy < s; ++dy)
              for (int dx = 0; dx < s; ++dx) {
                const int px = x + gx * s + dx, py = y + gy * s + dy;
                if (px >= 0 && px < w && py >= 0 && py < h) std::fill_n(&rgb[3 * (size_t(py) * w + px)], 3, 0);
              }
    x += 6 * s;
  }
}

std::string range_label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, v < 1e6 ? "%.0f" : "%.3g", v);
  return buf;
}

// What every sidecar starts with: what it is, and which image of which function it describes
// (the dashboard attributes it by "function").
nlohmann::json sidecar_head(const char* format, const GoldenImage& g) {
  return {{"format", format}, {"version", 1}, {"name", g.name}, {"function", g.function}, {"caption", g.caption}};
}

std::string hex_of(float x) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08x", std::bit_cast<uint32_t>(x));
  return buf;
}

}  // namespace

ViewScale write_png_view(const fs::path& p, int w, int h, const std::vector<double>& values, bool heatmap,
                         bool linear, const ViewScale* scale) {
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
  if (scale) {
    bottom = scale->lo;
    top = scale->hi;
  }
  for (size_t i = 0; i < values.size(); ++i) {
    const double v = values[i];
    unsigned char* px = &rgb[3 * i];
    if (!std::isfinite(v)) {  // unconstrained or non-finite: magenta
      px[0] = 255; px[1] = 0; px[2] = 255;
      continue;
    }
    const double t = heatmap  ? (top > 0 ? std::log1p(std::max(v, 0.0)) / std::log1p(top) : 0)
                     : linear ? std::clamp(v, 0.0, 1.0)
                              : (v <= bottom || top <= bottom ? 0 : std::min(1.0, std::log(v / bottom) / std::log(top / bottom)));
    if (heatmap) heat_rgb(std::min(t, 1.0), px);
    else px[0] = px[1] = px[2] = (unsigned char)(255 * t);
  }
  write_rgb_png(p, w, h, rgb);
  if (heatmap) return {0, top, "log(1 + ulp)"};
  if (linear) return {0, 1, "linear"};
  return {bottom, top, "log10"};
}

ViewScale write_value_view(const fs::path& p, const Rendered& r, ValueView view, const ViewScale* scale) {
  const size_t n = size_t(r.width) * size_t(r.height), ch = size_t(r.channels);
  if (view == ValueView::vector_rgb && ch >= 3) {
    std::vector<unsigned char> rgb(n * 3);
    for (size_t i = 0; i < n; ++i)
      for (size_t k = 0; k < 3; ++k) {
        const double v = r.gpu[i * ch + k];
        rgb[3 * i + k] = std::isfinite(v) ? (unsigned char)std::lround(255 * std::clamp((v + 1) / 2, 0.0, 1.0)) : 255;
      }
    write_rgb_png(p, r.width, r.height, rgb);
    return {-1, 1, "(v + 1) / 2 per channel, x y z as r g b"};
  }
  std::vector<double> first(n);
  for (size_t i = 0; i < n; ++i) first[i] = r.gpu[i * ch];
  return write_png_view(p, r.width, r.height, first, false, view == ValueView::linear_grey, scale);
}

void write_sidecar(const fs::path& p, const GoldenImage& g, const Rendered& r, const ViewScale& value,
                   const ViewScale& ulp, const std::string& device) {
  size_t unconstrained = 0;
  double median_tolerance = 0;
  {
    std::vector<double> t;
    for (size_t i = 0; i < r.tolerance.size(); ++i) {
      if (std::isinf(r.tolerance[i])) ++unconstrained;
      else t.push_back(r.tolerance[i]);
    }
    if (!t.empty()) {
      std::nth_element(t.begin(), t.begin() + long(t.size() / 2), t.end());
      median_tolerance = t[t.size() / 2];
    }
  }
  nlohmann::json j = sidecar_head("shaderconf-golden-image", g);
  j.update({
      {"width", r.width},
      {"height", r.height},
      {"channels", r.channels},
      {"rendered_on", device},
      {"data", g.name + ".exr"},
      {"views",
       {{{"file", g.name + ".png"}, {"kind", "value"}, {"mapping", value.mapping}, {"lo", value.lo}, {"hi", value.hi}},
        {{"file", g.name + "_ulp.png"},
         {"kind", "ulp"},
         {"mapping", ulp.mapping},
         {"lo", ulp.lo},
         {"hi", ulp.hi},
         {"ramp", "black, red, yellow, white; magenta: unconstrained or non-finite"}}}},
      {"comparison",
       {{"tolerance", "per pixel and component: the width of its allowed set, in ULP"},
        {"median_tolerance_ulp", median_tolerance},
        {"unconstrained_values", unconstrained},
        {"budget", 0}}},
  });
  fs::create_directories(p.parent_path());
  write_file_atomically(p, j.dump(2) + "\n");
}

}  // namespace sc::golden

namespace sc::golden {

ComparisonFiles comparison_files(const fs::path& root, const GoldenImage& g) {
  const fs::path dir = root / g.function;
  return {dir, dir / (g.name + "_expected.png"), dir / (g.name + "_actual.png"), dir / (g.name + "_diff.png"),
          dir / (g.name + "_actual.exr"), dir / (g.name + ".json")};
}

namespace {

// The difference PNG: the picture, then under it the colour bar over the same log(1 + ulp)
// mapping, its range ("0" and "<top> ULP") and the mapping in the font above. At least 160 pixels wide,
// so that the legend fits under a small picture.
void write_difference_png(const fs::path& p, int w, int h, const std::vector<double>& ulps, double top) {
  const int s = w >= 256 ? 2 : 1, W = std::max(w, 160), bar = 10 * s, H = h + 6 + bar + 3 + 2 * 7 * s + 3 * s + 4;
  std::vector<unsigned char> rgb(size_t(W) * H * 3, 255);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double v = ulps[size_t(y) * w + x];
      unsigned char* px = &rgb[3 * (size_t(y) * W + x)];
      if (!std::isfinite(v)) {
        px[0] = 255; px[1] = 0; px[2] = 255;
      } else {
        heat_rgb(top > 0 ? std::log1p(std::max(v, 0.0)) / std::log1p(top) : 0, px);
      }
    }
  const int bar_y = h + 6;
  for (int y = bar_y; y < bar_y + bar; ++y)
    for (int x = 0; x < W; ++x) heat_rgb(double(x) / double(W - 1), &rgb[3 * (size_t(y) * W + x)]);
  const int text_y = bar_y + bar + 3;
  draw_text(rgb, W, H, 0, text_y, "0", s);
  const std::string hi = range_label(top) + " ULP";
  draw_text(rgb, W, H, W - int(hi.size()) * 6 * s + s, text_y, hi, s);
  draw_text(rgb, W, H, 0, text_y + 10 * s, "log(1+ulp)", s);  // the mapping, a line below
  write_rgb_png(p, W, H, rgb);
}

}  // namespace

Checked check(const fs::path& root, const GoldenImage& g, const std::vector<float>& stored, const Rendered& actual) {
  Checked r;
  r.comparison = compare(stored, actual);
  const ComparisonFiles f = comparison_files(root, g);
  std::error_code ec;
  for (const auto& p : {f.expected, f.actual, f.difference, f.data, f.sidecar}) fs::remove(p, ec);
  if (r.comparison.passed()) return r;
  r.files = f;
  const Comparison& c = r.comparison;
  const int w = actual.width, h = actual.height, ch = actual.channels;
  Rendered expected = actual;
  expected.gpu = stored;
  const ViewScale value = write_value_view(f.expected, expected, g.view);
  write_value_view(f.actual, actual, g.view, &value);
  // Per pixel the largest distance over its components (inf where one of the two is NaN).
  std::vector<double> diff(size_t(w) * size_t(h), 0.0);
  double top = 0;
  for (size_t i = 0; i < stored.size() && i < actual.gpu.size(); ++i) {
    const float a = stored[i], b = actual.gpu[i];
    const double d = std::isnan(a) || std::isnan(b) ? (std::isnan(a) && std::isnan(b) ? 0.0 : INFINITY)
                     : std::isfinite(a) && std::isfinite(b) ? double(ulp_distance(a, b))
                                                           : (a == b ? 0.0 : INFINITY);
    double& px = diff[i / size_t(ch)];
    px = std::max(px, d);
    if (std::isfinite(d)) top = std::max(top, d);
  }
  write_difference_png(f.difference, w, h, diff, top);
  write_exr(f.data, w, h, actual.gpu, ch);
  const size_t worst = (size_t(std::max(c.worst_y, 0)) * size_t(w) + size_t(std::max(c.worst_x, 0))) * size_t(ch) +
                       size_t(c.worst_channel);
  const double tolerance = worst < actual.tolerance.size() ? actual.tolerance[worst] : 0;
  std::ostringstream summary;
  summary << c.failed << " of " << c.pixels << " pixels moved beyond their tolerance (budget " << c.budget
          << "); worst at pixel (" << c.worst_x << ", " << c.worst_y << ") component " << c.worst_channel << ": golden "
          << c.worst_golden << " (" << hex_of(c.worst_golden) << "), now " << c.worst_actual << " ("
          << hex_of(c.worst_actual) << "), " << c.worst_ulps << " ULP apart, tolerance " << tolerance << " ULP";
  nlohmann::json j = sidecar_head("shaderconf-golden-comparison", g);
  j.update({
      {"summary", summary.str()},
      {"failed", c.failed},
      {"pixels", c.pixels},
      {"budget", c.budget},
      {"worst", {{"x", c.worst_x}, {"y", c.worst_y}, {"component", c.worst_channel}, {"golden", hex_of(c.worst_golden)},
                 {"actual", hex_of(c.worst_actual)}, {"ulps", c.worst_ulps}, {"tolerance_ulp", tolerance}}},
      {"data", f.data.filename().string()},
      {"views",
       {{{"file", f.expected.filename().string()}, {"kind", "expected"}, {"mapping", value.mapping}, {"lo", value.lo},
         {"hi", value.hi}},
        {{"file", f.actual.filename().string()}, {"kind", "actual"}, {"mapping", value.mapping}, {"lo", value.lo},
         {"hi", value.hi}},
        {{"file", f.difference.filename().string()},
         {"kind", "difference"},
         {"mapping", "log(1 + ulp), the largest of a pixel's components"},
         {"lo", 0},
         {"hi", top},
         {"ramp", "black, red, yellow, white; magenta: NaN in one of the two"}}}},
  });
  write_file_atomically(f.sidecar, j.dump(2) + "\n");
  r.message = g.name + " (" + g.caption + "): " + summary.str() + "\n  expected: " + f.expected.string() +
              "\n  actual: " + f.actual.string() + " (data " + f.data.string() + ")\n  difference: " +
              f.difference.string() + "\n  sidecar: " + f.sidecar.string();
  return r;
}

}  // namespace sc::golden
