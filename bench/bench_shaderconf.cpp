// Throughput and start-up of the harness on this machine. Run by hand:
//   build/bench/bench_shaderconf [--benchmark_filter=...]
// items_per_second is samples per second. The figures to compare with are in
// ../shared/docs/lavapipe.md (dispatch alone 2.5-4.4e8/s; upload + dispatch + readback
// 3.4-5.5 ns/element at 2^24).
#include <benchmark/benchmark.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "bench/spawn_tool.h"
#include "harness/compile/compiler.h"
#include "harness/derive/derive.h"
#include "harness/vulkan/context.h"
#include "harness/judge/judge_lanes.h"
#include "harness/vulkan/compute.h"
#include "harness/registry/placement.h"
#include "harness/registry/registry.h"
#include "harness/report/schema.h"
#include "harness/run/suite_runner.h"
#include "reference/common/brdf.h"

namespace {

using namespace sc;

Context& ctx() { return Context::shared({"", false}); }  // no validation layer in timings
Compiler& compiler() {
  static Compiler c;
  return c;
}
// As the library places it (harness/registry/placement.h): a declaration names no file.
const FunctionUnderTest& d_ggx() {
  static const FunctionUnderTest f = place(*Registry::global().find("D_GGX"), compiler()).f;
  return f;
}

// n samples of D_GGX's domain: a sqrt(n) x sqrt(n) grid of unit_axis points.
Domain grid(size_t n) {
  const size_t side = size_t(std::lround(std::sqrt(double(n))));
  return Domain({scalar_factor(unit_axis(side)), scalar_factor(unit_axis(side))});
}

// The dispatch alone: inputs already in the buffer, outputs left there.
void BM_DispatchAlone(benchmark::State& state) {
  const size_t n = size_t(state.range(0));
  const auto spirv = compiler().compile({"kernel D_GGX", kernel_source(d_ggx()), Stage::compute, {}});
  Buffer in = storage_buffer<float>(ctx(), 2 * n), out = storage_buffer<float>(ctx(), n);
  grid(n).fill(0, n, in.as<float>());
  ComputeKernel k(ctx(), "D_GGX", spirv, {{0, &in, false, kHarnessSet}, {1, &out, false, kHarnessSet}}, 8);
  const uint32_t push[2] = {0, uint32_t(n)};
  k.run(n, push_bytes(push));  // the first dispatch compiles the pipeline
  for (auto _ : state) k.run(n, push_bytes(push));
  state.SetItemsProcessed(int64_t(state.iterations() * n));
}
BENCHMARK(BM_DispatchAlone)->Arg(1 << 20)->Arg(1 << 24)->Unit(benchmark::kMillisecond)->UseRealTime();

// End to end as the foundation issue defines it: inputs written, dispatch, readback, the
// reference value and the ULP comparison with statistics (no interval verdict).
void BM_EndToEndStatistics(benchmark::State& state) {
  const size_t n = size_t(state.range(0));
  const Domain d = grid(n);
  SuiteRunner runner(ctx(), compiler());
  const JudgeFn judge = stats_only<1, 1>([](auto x, auto r) { return ref::D_GGX(x, r); });
  double setup = 0, wait = 0, judged = 0;
  for (auto _ : state) {
    const FunctionResult r = runner.run(d_ggx(), d, judge);
    setup += r.setup_s; wait += r.dispatch_s; judged += r.judge_s;
  }
  state.counters["setup_s"] = setup / double(state.iterations());
  state.counters["wait_s"] = wait / double(state.iterations());
  state.counters["judge_s"] = judged / double(state.iterations());
  state.SetItemsProcessed(int64_t(state.iterations() * n));
}
BENCHMARK(BM_EndToEndStatistics)->Arg(1 << 20)->Arg(1 << 24)->Unit(benchmark::kMillisecond)->UseRealTime();

// End to end with the interval judge, as `shaderconf run` does it.
void BM_EndToEndJudged(benchmark::State& state) {
  const size_t n = size_t(state.range(0));
  const Domain d = grid(n);
  SuiteRunner runner(ctx(), compiler());
  double setup = 0, wait = 0, judged = 0;
  for (auto _ : state) {
    const FunctionResult r = runner.run(d_ggx(), d, d_ggx().kernel().judge);
    setup += r.setup_s; wait += r.dispatch_s; judged += r.judge_s;
  }
  // Where the time goes: inputs and outputs set, the waits for the device, the judge.
  state.counters["setup_s"] = setup / double(state.iterations());
  state.counters["wait_s"] = wait / double(state.iterations());
  state.counters["judge_s"] = judged / double(state.iterations());
  state.SetItemsProcessed(int64_t(state.iterations() * n));
}
BENCHMARK(BM_EndToEndJudged)->Arg(1 << 20)->Arg(1 << 24)->Unit(benchmark::kMillisecond)->UseRealTime();

// The judges alone, one thread, on lavapipe's own D_GGX values of a 2^22 grid (dispatched once):
// what the judge costs per value where the end-to-end runs mix it with the dispatch. The
// spec judge (reference value, statistics, the interval where the value is not the reference
// rounded to nearest) and the strict one (the float port against the strict kernel). And the
// spec judge on the reference rounded to nearest in place of every GPU value: the judge where
// no value needs its interval but the width subsample, the least that an inner bound settling
// values without their interval could cost; the difference is what the statistics that need
// every value's allowed set (the share of the set used, the values closest to its edge) cost.
enum class JudgeAloneValues { gpu, strict, nearest_reference };
void judge_alone(benchmark::State& state, JudgeAloneValues values) {
  const bool strict = values == JudgeAloneValues::strict;
  const size_t n = size_t(1) << 22;
  const FunctionUnderTest& f = d_ggx();
  const HarnessBindings io = harness_bindings(f, compiler());
  const auto spirv = compiler().compile(kernel_shader(f, strict, io));
  Buffer in = storage_buffer<float>(ctx(), 2 * n), out = storage_buffer<float>(ctx(), n);
  grid(n).fill(0, n, in.as<float>());
  ComputeKernel k(ctx(), "D_GGX", spirv, {{io.in, &in, false, io.set}, {io.out, &out, false, io.set}}, 8);
  const uint32_t push[2] = {0, uint32_t(n)};
  k.run(n, push_bytes(push));
  if (values == JudgeAloneValues::nearest_reference) {
    const float* x = in.as<float>().data();
    float* g = out.as<float>().data();
    const auto port = [](auto NdotH, auto r) { return ref::D_GGX(NdotH, r); };
    for (size_t i = 0; i < n; ++i)
      g[i] = nearest_float(double(detail::call<Real, 1, 1>(port, x + 2 * i, std::make_index_sequence<2>{})));
  }
  const JudgeFn& judge = strict ? f.kernel().strict : f.kernel().judge;
  uint64_t exact = 0;
  for (auto _ : state) {
    Judgement j;
    judge(in.as<float>().data(), out.as<float>().data(), 0, n, j);
    exact = j.stats.histogram().finite[0];
    benchmark::DoNotOptimize(j.values);
  }
  state.SetItemsProcessed(int64_t(state.iterations() * n));
  state.counters["exact_fraction"] = double(exact) / double(n);
  // The share of samples whose lanes evaluation leaves the mirrored path (judged again on the
  // scalar Interval, several times the cost of a lane).
  uint64_t slow = 0;
  lanes::run([&](auto level) {
    constexpr int L = decltype(level)::IntervalLanes::kLanes;
    const float* x = in.as<float>().data();
    for (size_t i = 0; i + L <= n; i += L) {
      const float* xs[L];
      for (int l = 0; l < L; ++l) xs[l] = x + 2 * (i + size_t(l));
      const auto r = detail::LanesJudge<decltype(level)::value>::Calls::template call_lanes<1, 1>(
          [](auto a, auto b) { return ref::D_GGX(a, b); }, xs, std::make_index_sequence<2>{});
      for (int l = 0; l < L; ++l) slow += r.is_slow(l);
    }
  });
  state.counters["slow_fraction"] = double(slow) / double(n);
}
void BM_JudgeAlone(benchmark::State& s) { judge_alone(s, JudgeAloneValues::gpu); }
void BM_StrictJudgeAlone(benchmark::State& s) { judge_alone(s, JudgeAloneValues::strict); }
void BM_JudgeAloneNearestReference(benchmark::State& s) { judge_alone(s, JudgeAloneValues::nearest_reference); }
BENCHMARK(BM_JudgeAlone)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StrictJudgeAlone)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_JudgeAloneNearestReference)->Unit(benchmark::kMillisecond);

// The reference alone, per sample, on one core, called as the judge calls it (judge.h:
// detail::call_inlined, the port inlined into the loop).
template <class T>
void BM_Reference(benchmark::State& state) {
  const Domain d = grid(1 << 16);
  std::vector<float> in(2 << 16);
  d.fill(0, 1 << 16, in);
  const auto port = [](auto NdotH, auto r) { return ref::D_GGX(NdotH, r); };
  for (auto _ : state)
    for (size_t i = 0; i < (1 << 16); ++i)
      benchmark::DoNotOptimize(detail::call_inlined<T, 1, 1>(port, &in[2 * i], std::make_index_sequence<2>{}));
  state.SetItemsProcessed(int64_t(state.iterations() << 16));
}
BENCHMARK(BM_Reference<float>)->Name("BM_Reference/D_GGX/float");
BENCHMARK(BM_Reference<long double>)->Name("BM_Reference/D_GGX/long_double");
BENCHMARK(BM_Reference<Interval>)->Name("BM_Reference/D_GGX/interval");

// The interval evaluation alone of each BRDF function over its own domain, as the judge
// calls it (no reference value, no verdict).
template <int... W, class F>
void interval_eval(benchmark::State& state, const char* id, F port) {
  const FunctionUnderTest& f = *Registry::global().find(id);
  const size_t n = 1 << 16, width = size_t(f.input_width());
  std::vector<float> in(n * width);
  f.kernel().domain().fill(0, n, in);
  for (auto _ : state)
    for (size_t i = 0; i < n; ++i)
      benchmark::DoNotOptimize(detail::call_inlined<Interval, W...>(port, &in[i * width], std::make_index_sequence<sizeof...(W)>{}));
  state.SetItemsProcessed(int64_t(state.iterations() * n));
}
// The same on IntervalLanes, kLanes samples per evaluation, as judge_lanes calls it (the
// judge of the BRDF functions): the cost per sample, at the lanes level the judges run at
// (lanes::level(): the CPU's, or SHADERCONF_LANES=v2|v3|v4).
template <int... W, class F>
void interval_eval_lanes(benchmark::State& state, const char* id, F port) {
  const FunctionUnderTest& f = *Registry::global().find(id);
  const size_t n = 1 << 16, width = size_t(f.input_width());
  std::vector<float> in(n * width);
  f.kernel().domain().fill(0, n, in);
  int lanes = 0;
  lanes::run([&](auto level) {
    constexpr int L = decltype(level)::IntervalLanes::kLanes;
    lanes = L;
    for (auto _ : state)
      for (size_t i = 0; i < n; i += L) {
        const float* x[L];
        for (int l = 0; l < L; ++l) x[l] = &in[(i + size_t(l)) * width];
        benchmark::DoNotOptimize(detail::LanesJudge<decltype(level)::value>::Calls::template call_lanes<W...>(
            port, x, std::make_index_sequence<sizeof...(W)>{}));
      }
  });
  state.SetItemsProcessed(int64_t(state.iterations() * n));
  state.counters["lanes"] = lanes;
}
constexpr auto d_ggx_port = [](auto x, auto r) { return ref::D_GGX(x, r); };
constexpr auto v_smith_port = [](auto v, auto l, auto r) { return ref::V_SmithGGX(v, l, r); };
constexpr auto f_schlick_port = [](auto v, auto F0) { return ref::F_Schlick(v, F0); };
constexpr auto fd_lambert_port = [](auto c) { return ref::Fd_Lambert(c); };
void BM_IntervalEval_D_GGX(benchmark::State& s) { interval_eval<1, 1>(s, "D_GGX", d_ggx_port); }
void BM_IntervalEval_V_SmithGGX(benchmark::State& s) { interval_eval<1, 1, 1>(s, "V_SmithGGX", v_smith_port); }
void BM_IntervalEval_F_Schlick(benchmark::State& s) { interval_eval<1, 3>(s, "F_Schlick", f_schlick_port); }
void BM_IntervalEval_Fd_Lambert(benchmark::State& s) { interval_eval<3>(s, "Fd_Lambert", fd_lambert_port); }
void BM_IntervalEvalLanes_D_GGX(benchmark::State& s) { interval_eval_lanes<1, 1>(s, "D_GGX", d_ggx_port); }
void BM_IntervalEvalLanes_V_SmithGGX(benchmark::State& s) {
  interval_eval_lanes<1, 1, 1>(s, "V_SmithGGX", v_smith_port);
}
void BM_IntervalEvalLanes_F_Schlick(benchmark::State& s) { interval_eval_lanes<1, 3>(s, "F_Schlick", f_schlick_port); }
void BM_IntervalEvalLanes_Fd_Lambert(benchmark::State& s) { interval_eval_lanes<3>(s, "Fd_Lambert", fd_lambert_port); }
BENCHMARK(BM_IntervalEval_D_GGX);
BENCHMARK(BM_IntervalEval_V_SmithGGX);
BENCHMARK(BM_IntervalEval_F_Schlick);
BENCHMARK(BM_IntervalEval_Fd_Lambert);
BENCHMARK(BM_IntervalEvalLanes_D_GGX);
BENCHMARK(BM_IntervalEvalLanes_V_SmithGGX);
BENCHMARK(BM_IntervalEvalLanes_F_Schlick);
BENCHMARK(BM_IntervalEvalLanes_Fd_Lambert);

// The derived reference (harness/derive, issue 27) of the same functions over the same
// samples: the sets computed from the SPIR-V of the generated kernel, through the batch
// evaluation (the lowered program on IntervalLanes, slow lanes on the scalar). Issue 27, 6
// asks for at most twice the port's interval judge per sample (BM_ReferenceInterval, and the
// interval evaluation alone above).
void derived_eval(benchmark::State& state, const char* id) {
  const Placement placed = place(*Registry::global().find(id), compiler());
  const FunctionUnderTest& f = placed.f;
  const HarnessBindings io = harness_bindings(f, compiler());
  std::vector<derive::UploadedBuffer> up;
  if (const auto& bound = f.kernel().bound)
    for (const BoundData& b : bound()) up.push_back({b.set, b.binding, b.uniform, b.bytes});
  const derive::Program p(compiler().compile(kernel_shader(f, false, io)), io, f.input_width(), f.output_width(),
                          &compiler().library_index(), up);
  if (!p.derivable()) {
    state.SkipWithError(p.not_derivable().c_str());
    return;
  }
  const size_t n = 1 << 16;
  std::vector<float> in(n * size_t(f.input_width()));
  f.kernel().domain().fill(0, n, in);
  std::vector<Interval> out(n * size_t(f.output_width()));
  for (auto _ : state) {
    benchmark::DoNotOptimize(p.evaluate(in.data(), n, out.data()));
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(int64_t(state.iterations() * n));
  state.counters["lanes"] = p.on_lanes() ? lanes::lane_count(lanes::level()) : p.lowered() ? 1 : 0;
}
BENCHMARK_CAPTURE(derived_eval, D_GGX, "D_GGX")->Name("BM_Derived/D_GGX");
BENCHMARK_CAPTURE(derived_eval, V_SmithGGX, "V_SmithGGX")->Name("BM_Derived/V_SmithGGX");
BENCHMARK_CAPTURE(derived_eval, F_Schlick, "F_Schlick")->Name("BM_Derived/F_Schlick");
BENCHMARK_CAPTURE(derived_eval, Fd_Lambert, "Fd_Lambert")->Name("BM_Derived/Fd_Lambert");

void BM_ReferenceInterval(benchmark::State& state, const char* id) {
  const FunctionUnderTest& f = *Registry::global().find(id);
  const GeneratedKernel& k = f.kernel();
  const Domain d = k.domain();
  const size_t n = 1 << 16;
  std::vector<float> in(n * size_t(f.input_width())), gpu(n * size_t(f.output_width()), -1.0f);
  d.fill(0, n, in);
  for (auto _ : state) {
    Judgement j;  // GPU values of -1 are never exact: every sample takes the interval path
    k.judge(in.data(), gpu.data(), 0, n, j);
    benchmark::DoNotOptimize(j.failed);
  }
  state.SetItemsProcessed(int64_t(state.iterations() * n));
}
BENCHMARK_CAPTURE(BM_ReferenceInterval, D_GGX, "D_GGX");

// The statistics judge alone (reference value, ULP distance, histogram), one thread, on GPU
// values of the float port (which, like lavapipe, differs from the reference in the last bits
// on part of the domain).
void BM_StatisticsJudge(benchmark::State& state) {
  const size_t n = 1 << 16;
  std::vector<float> in(2 * n), gpu(n);
  grid(n).fill(0, n, in);
  for (size_t i = 0; i < n; ++i) gpu[i] = ref::D_GGX<float>(in[2 * i], in[2 * i + 1]);
  const JudgeFn judge = stats_only<1, 1>([](auto x, auto r) { return ref::D_GGX(x, r); });
  for (auto _ : state) {
    Judgement j;
    judge(in.data(), gpu.data(), 0, n, j);
    benchmark::DoNotOptimize(j.values);
  }
  state.SetItemsProcessed(int64_t(state.iterations() * n));
}
BENCHMARK(BM_StatisticsJudge);

void BM_DomainFill(benchmark::State& state) {
  const size_t n = 1 << 20;
  const Domain d = grid(n);
  std::vector<float> in(2 * n);
  for (auto _ : state) d.fill(0, n, in);
  state.SetItemsProcessed(int64_t(state.iterations() * n));
}
BENCHMARK(BM_DomainFill);
BENCHMARK_CAPTURE(BM_ReferenceInterval, V_SmithGGX, "V_SmithGGX");
BENCHMARK_CAPTURE(BM_ReferenceInterval, F_Schlick, "F_Schlick");
BENCHMARK_CAPTURE(BM_ReferenceInterval, Fd_Lambert, "Fd_Lambert");

// A compile that misses the SPIR-V cache (glslang already warm in this process).
void BM_CompileUncached(benchmark::State& state) {
  Compiler c({}, "off");
  const ShaderSource s{"kernel D_GGX", kernel_source(d_ggx()), Stage::compute, {}};
  c.compile(s);
  for (auto _ : state) benchmark::DoNotOptimize(c.compile(s));
}
BENCHMARK(BM_CompileUncached)->Unit(benchmark::kMillisecond);

void BM_CompileCacheHit(benchmark::State& state) {
  const ShaderSource s{"kernel D_GGX", kernel_source(d_ggx()), Stage::compute, {}};
  compiler().compile(s);
  for (auto _ : state) benchmark::DoNotOptimize(compiler().compile(s));
}
BENCHMARK(BM_CompileCacheHit)->Unit(benchmark::kMicrosecond);

// Pipeline creation and the first dispatch (where lavapipe compiles with LLVM, or takes
// Mesa's on-disk shader cache).
void BM_PipelineAndFirstDispatch(benchmark::State& state) {
  const auto spirv = compiler().compile({"kernel D_GGX", kernel_source(d_ggx()), Stage::compute, {}});
  Buffer in = storage_buffer<float>(ctx(), 512), out = storage_buffer<float>(ctx(), 256);
  const uint32_t push[2] = {0, 256};
  for (auto _ : state) {
    ComputeKernel k(ctx(), "D_GGX", spirv, {{0, &in, false, kHarnessSet}, {1, &out, false, kHarnessSet}}, 8);
    k.run(256, push_bytes(push));
  }
}
BENCHMARK(BM_PipelineAndFirstDispatch)->Unit(benchmark::kMillisecond);

// A whole `shaderconf run --filter D_GGX` process: its own report of the time from process
// start to the first judged result (a full verdict of D_GGX on the sample rule's points), and the process wall time.
void BM_ProcessStartToFirstResult(benchmark::State& state) {
  const std::string out = "/tmp/shaderconf-bench-" + std::to_string(getpid()) + ".json";
  double startup = 0;
  for (auto _ : state) {
    bench::exit_status(bench::spawn_tool({{"run", "--filter", "D_GGX", "--output", out}}));
    std::ifstream f(out);
    startup += nlohmann::json::parse(f)["summary"]["startup_s"].get<double>();
  }
  state.counters["start_to_first_result_s"] = startup / double(state.iterations());
  std::remove(out.c_str());
}
BENCHMARK(BM_ProcessStartToFirstResult)->Unit(benchmark::kMillisecond)->Iterations(5)->UseRealTime();

// The floor under any first result: a process that makes a Vulkan instance and lists its
// devices (`shaderconf devices`) and does nothing else, its loader given lavapipe alone as
// `run` gives it, with the validation layer (range 1: enabled for the child through
// VK_INSTANCE_LAYERS) and without. Issue 17 asks for the first judged result within 0.1 s of
// process start with the layer on; this is what the loader, lavapipe's libraries (libLLVM's
// relocations, most of it) and the layer cost before a run can do anything.
void BM_ProcessVulkanInstanceFloor(benchmark::State& state) {
  const bool layer = state.range(0) != 0;
  for (auto _ : state) {
    const pid_t pid = bench::spawn_tool({{"devices"}, {}, -1, layer ? bench::Spawn::Layer::on : bench::Spawn::Layer::off});
    if (bench::exit_status(pid) != 0) state.SkipWithError("shaderconf devices failed");
  }
}
BENCHMARK(BM_ProcessVulkanInstanceFloor)->ArgName("validation")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)
    ->Iterations(10)->UseRealTime();

// The strict reader of results files (read_results_file: parse_json_strictly, then
// validate_results), as `gate`, `baseline update`, `history import` and `drivers` read them,
// on a results file of range(0) MB: the D_GGX record of the committed lavapipe results, real
// in shape and size, repeated under new ids, written as `run` writes it (dump(2)). bytes_per_
// second is MB/s of file; a reader linear in its input gives the same rate at 10 and 100 MB
// (issue 26: one quadratic in arrays of objects took 132 s for a 940k-function library). The
// first pass over 100 MB in a process also pays the first touch of the document's memory (the
// DOM takes about 7x the file): run it with --benchmark_repetitions=3 and read the spread.
void BM_ReadResultsFile(benchmark::State& state) {
  const size_t target = size_t(state.range(0)) << 20;
  nlohmann::json doc = sc::read_results_file(SHADERCONF_SOURCE_DIR "/golden/results/MESA_LLVMPIPE.json");
  nlohmann::json record;
  for (const auto& f : doc["functions"])
    if (f["id"] == "D_GGX") record = f;
  // As the record stands in the file: two levels deep, each of its lines indented 4 more.
  const size_t record_bytes = nlohmann::json({{"functions", {record}}}).dump(2).size();
  nlohmann::json fns = nlohmann::json::array(), ids = nlohmann::json::array();
  for (size_t i = 0; i * record_bytes < target; ++i) {
    record["id"] = "D_GGX_" + std::to_string(i);
    fns.push_back(record);
    ids.push_back(record["id"]);
  }
  doc["functions"] = std::move(fns);
  doc["selection"]["functions"] = std::move(ids);
  const size_t count = doc["functions"].size();
  doc["summary"]["functions"] = count;
  const std::string path = "/tmp/shaderconf-bench-results-" + std::to_string(getpid()) + ".json";
  const std::string text = doc.dump(2) + "\n";
  std::ofstream(path, std::ios::binary) << text;
  doc = nullptr;
  for (auto _ : state) benchmark::DoNotOptimize(sc::read_results_file(path));
  std::remove(path.c_str());
  state.SetBytesProcessed(int64_t(state.iterations() * text.size()));
  state.counters["functions"] = double(count);
  state.counters["file_MB"] = double(text.size()) / (1 << 20);
}
BENCHMARK(BM_ReadResultsFile)->Arg(10)->Arg(100)->Unit(benchmark::kMillisecond)->UseRealTime();

// The case of issue 26 with no record at all: n {} under a key no reader looks at, parsed by
// the strict parser alone (one million took 153 s; a million numbers 0.35 s).
void BM_ParseEmptyObjectsUnderAnIgnoredKey(benchmark::State& state) {
  const size_t n = size_t(state.range(0));
  std::string text = "{\"ignored\": [";
  for (size_t i = 0; i < n; ++i) text += i ? ",{}" : "{}";
  text += "]}";
  for (auto _ : state) benchmark::DoNotOptimize(sc::parse_json_strictly(text, "bench"));
  state.SetItemsProcessed(int64_t(state.iterations() * n));
  state.SetBytesProcessed(int64_t(state.iterations() * text.size()));
}
BENCHMARK(BM_ParseEmptyObjectsUnderAnIgnoredKey)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
