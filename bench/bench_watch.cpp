// `shaderconf watch` (issue 30): from a save of common/brdf.glsl to the first verdict of a BRDF
// function, measured from outside, as the user waits for it: the file written, the watch
// process's output read until its first verdict line. Beside it the floor of that line: the
// kernels of a quick verdict compiled and dispatched alone, in this process.
//
// Every save here is a new kernel to both caches, as a save that changes the maths is: the
// watch process runs with the SPIR-V cache off (SHADERCONF_CACHE_DIR=off) and Mesa's shader
// cache off (MESA_SHADER_CACHE_DISABLE), and the floor compiles with the cache off and makes
// each pipeline of a module no earlier one had.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "harness/compile/compiler.h"
#include "harness/registry/placement.h"
#include "harness/registry/registry.h"
#include "harness/run/watch.h"
#include "harness/run/watch_process.h"
#include "harness/vulkan/compute.h"
#include "harness/vulkan/context.h"

namespace {

using namespace sc;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string read_file(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Range 0: the validation layer off (as the other timings) or on (watch's default).
void BM_WatchSaveToFirstVerdict(benchmark::State& state) {
  const fs::path root = fs::temp_directory_path() / ("shaderconf-bench-watch-" + std::to_string(getpid()));
  fs::remove_all(root);
  fs::copy(fs::path(SHADERCONF_SOURCE_DIR) / "glsl", root, fs::copy_options::recursive);
  const fs::path brdf = root / "common" / "brdf.glsl";
  const std::string original = read_file(brdf);
  {
    std::vector<std::string> args{"watch", "--library-root", root.string(), "--color=never"};
    if (state.range(0) == 0) args.push_back("--no-validation");
    WatchProcess watch(SHADERCONF_TOOL, args, {{"SHADERCONF_CACHE_DIR", "off"}, {"MESA_SHADER_CACHE_DISABLE", "true"}});
    if (!watch.until("watching ", std::chrono::minutes(5)).found) {
      state.SkipWithError("watch did not start");
      return;
    }
    int k = 0;
    double total_ms = 0;
    for (auto _ : state) {
      // A save by write and close (IN_CLOSE_WRITE): a changed comment in D_GGX's body.
      std::string text = original;
      const size_t at = text.find("float a  = roughness * roughness;");
      text.insert(at, "// edit " + std::to_string(++k) + "\n    ");
      const auto t0 = Clock::now();
      {
        std::ofstream out(brdf, std::ios::trunc);
        out << text;
      }
      const std::string line = watch.until("quick ", std::chrono::seconds(30)).line;
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      if (line.empty() || line.find("common/brdf.glsl") == std::string::npos || line.find(": pass") == std::string::npos) {
        state.SkipWithError(("no passing quick verdict of a BRDF function: " + line).c_str());
        break;
      }
      state.SetIterationTime(ms * 1e-3);
      total_ms += ms;
      // The change's other verdicts, quick and full, untimed: the next save finds watch idle.
      state.PauseTiming();
      if (!watch.until("done ", std::chrono::minutes(2)).found) state.SkipWithError("the change did not finish");
      state.ResumeTiming();
    }
    state.counters["save_to_first_verdict_ms"] = total_ms / double(std::max<int64_t>(1, state.iterations()));
  }
  fs::remove_all(root);
}
BENCHMARK(BM_WatchSaveToFirstVerdict)->ArgName("validation")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)
    ->Iterations(10)->UseManualTime();

// The floor of a quick verdict of D_GGX: its kernel (range 0: the spec kernel, the quick
// verdict's one; 1: with the strict kernel too, which watch leaves to the full verdict because
// it costs as much again) compiled past the SPIR-V cache, their pipelines
// made from a module no earlier pipeline had (an OpModuleProcessed of the iteration's number
// before the first annotation: Mesa's cache is keyed by the module's bytes), one dispatch of
// the quick verdict's samples each. No placement, judge, derived reference or inotify.
void BM_WatchFloorCompileAndDispatch(benchmark::State& state) {
  // Mesa's cache off, as for the watch process above, where this benchmark makes the device
  // (--benchmark_filter=Watch); mesa_cache_off says whether it did.
  const bool fresh = !Context::shared_exists();
  if (fresh) setenv("MESA_SHADER_CACHE_DISABLE", "true", 1);
  state.counters["mesa_cache_off"] = fresh;
  Context& ctx = Context::shared({"", false});
  Compiler c({}, "off");
  const Placement placed = place(*Registry::global().find("D_GGX"), c);
  const FunctionUnderTest& f = placed.f;
  const HarnessBindings io = harness_bindings(f, c);
  const size_t n = WatchOptions{}.quick_samples;
  Buffer in = storage_buffer<float>(ctx, n * size_t(f.input_width()));
  Buffer out = storage_buffer<float>(ctx, n * size_t(f.output_width()));
  const uint32_t push[2] = {0, uint32_t(n)};
  c.compile(kernel_shader(f, false, io));  // glslang's tables, made once per process
  uint32_t k = 0;
  for (auto _ : state) {
    for (bool strict : {false, true}) {
      if (strict && state.range(0) == 0) continue;
      std::vector<uint32_t> spirv = c.compile(kernel_shader(f, strict, io));
      const std::string tag = "shaderconf floor " + std::to_string(++k);
      std::vector<uint32_t> words((tag.size() + 4) / 4, 0);
      std::memcpy(words.data(), tag.data(), tag.size());
      size_t at = 5;
      while (at < spirv.size() && (spirv[at] & 0xffff) != 71 /* OpDecorate */) at += spirv[at] >> 16;
      words.insert(words.begin(), uint32_t((words.size() + 1) << 16 | 330 /* OpModuleProcessed */));
      spirv.insert(spirv.begin() + long(at), words.begin(), words.end());
      ComputeKernel kernel(ctx, "D_GGX", spirv, {{io.in, &in, false, io.set}, {io.out, &out, false, io.set}}, 8);
      kernel.run(n, push_bytes(push));
    }
  }
}
BENCHMARK(BM_WatchFloorCompileAndDispatch)->ArgName("strict")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
