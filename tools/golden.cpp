// shaderconf-golden: regenerates the golden images on purpose (tests never write golden/).
//   shaderconf-golden --update            rewrite golden/images/*.exr and their PNG views
//   shaderconf-golden --output DIR        write the current renders elsewhere, golden/ untouched
#include <CLI/CLI.hpp>
#include <cstdio>

#include "harness/golden/golden.h"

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
    sc::SuiteRunner runner(sc::Context::shared(), compiler);
    for (const auto& g : sc::golden::images()) {
      const auto r = sc::golden::render(runner, g);
      sc::golden::write_exr(dir / (g.name + ".exr"), r.width, r.height, r.gpu);
      sc::golden::write_png_view(dir / (g.name + ".png"), r.width, r.height,
                                 std::vector<double>(r.gpu.begin(), r.gpu.end()), false, g.linear_view);
      sc::golden::write_png_view(dir / (g.name + "_ulp.png"), r.width, r.height, r.ulp_error, true);
      std::printf("%s: %s (%s)\n", g.name.c_str(), (dir / (g.name + ".exr")).c_str(), g.caption.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shaderconf-golden: %s\n", e.what());
    sc::exit_process(2);
  }
  sc::exit_process(0);
}
