// shaderconf-golden: regenerates the golden images on purpose (tests never write golden/).
//   shaderconf-golden --update            rewrite golden/images/*.exr, their PNG views and JSON sidecars
//   shaderconf-golden --output DIR        write the current renders elsewhere, golden/ untouched
#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstring>

#include "harness/core/error.h"
#include "imaging/golden.h"

int main(int argc, char** argv) {
  CLI::App app{"shaderconf-golden: render the golden images (lobes and ULP-error heatmaps)"};
  bool update = false;
  std::string output;
  app.add_flag("--update", update, "rewrite golden/images/ with the current renders");
  app.add_option("--output", output, "write the renders to this directory instead");
  CLI11_PARSE(app, argc, argv);
  if (!update && output.empty()) {
    std::fprintf(stderr, "shaderconf-golden: say --update (rewrite golden/images/) or --output DIR\n");
    return 2;
  }
  const std::filesystem::path dir = update ? sc::golden::golden_dir() : std::filesystem::path(output);
  try {
    sc::Compiler compiler;
    const auto& info = sc::Context::shared().info();
    const std::string device = info.name + " (" + info.driver_name + " " + info.driver_info + ")";
    for (const auto& g : sc::golden::images()) {
      const auto r = sc::golden::render(sc::Context::shared(), compiler, g);
      if (r.outside_allowed)
        throw sc::Error(g.name + ": " + std::to_string(r.outside_allowed) +
                        " values outside their allowed set; a non-conformant render is no golden image");
      // An EXR whose pixels did not change is left alone: OpenImageIO stamps the time into the
      // file, and a regeneration must not rewrite every image's bytes for nothing.
      const auto exr = dir / (g.name + ".exr");
      bool same = false;
      if (std::filesystem::exists(exr)) {
        int w = 0, h = 0, ch = 0;
        const auto old = sc::golden::read_exr(exr, &w, &h, &ch);
        same = w == r.width && h == r.height && ch == r.channels && old.size() == r.gpu.size() &&
               std::memcmp(old.data(), r.gpu.data(), old.size() * sizeof(float)) == 0;
      }
      if (!same) sc::golden::write_exr(exr, r.width, r.height, r.gpu, r.channels);
      const auto value = sc::golden::write_value_view(dir / (g.name + ".png"), r, g.view);
      const auto ulp = sc::golden::write_png_view(dir / (g.name + "_ulp.png"), r.width, r.height, r.ulp_error, true);
      sc::golden::write_sidecar(dir / (g.name + ".json"), g, r, value, ulp, device);
      std::printf("%s: %s%s (%s); max %g ULP\n", g.name.c_str(), exr.c_str(), same ? " unchanged" : "",
                  g.caption.c_str(), ulp.hi);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shaderconf-golden: %s\n", e.what());
    sc::exit_process(2);
  }
  sc::exit_process(0);
}
