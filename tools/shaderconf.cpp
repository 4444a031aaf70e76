// shaderconf: the command-line tool.
//
//   shaderconf run [--output FILE] [--library-root DIR] [--device NAME] [--filter PATTERN]
//   shaderconf list [--filter PATTERN]
//   shaderconf devices
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <sstream>

#include "harness/compiler.h"
#include "harness/context.h"
#include "harness/error.h"
#include "harness/registry.h"
#include "harness/results.h"
#include "harness/suite.h"

namespace {

// Seconds since this process started (kernel start time; resolution one clock tick).
double seconds_since_process_start() {
  std::ifstream stat("/proc/self/stat");
  std::string s((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  const auto close = s.rfind(')');
  if (close == std::string::npos) return 0;
  std::istringstream rest(s.substr(close + 2));
  std::string field;
  for (int i = 3; i <= 22 && rest >> field; ++i) {
  }
  const double start = std::stod(field) / double(sysconf(_SC_CLK_TCK));
  timespec now{};
  clock_gettime(CLOCK_BOOTTIME, &now);
  return double(now.tv_sec) + double(now.tv_nsec) * 1e-9 - start;
}

std::string fmt(const char* f, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

std::string compact(uint64_t x) {
  if (x < 100000) return std::to_string(x);
  return fmt("%.3g", double(x));
}

// Columns: the distance from the reference (max, p99.9), the allowed set's width (median and
// p99, in ULP), how much of it the driver used (p99, percent of the way to the edge), the
// failures of the spec judge, the strict judge's verdict, and the overall verdict.
void print_header() {
  std::printf("%-16s %-18s %8s %8s %7s %13s %6s %8s %-7s %-7s %6s\n", "function", "file", "samples",
              "max ULP", "p99.9", "width p50/99", "used", "failed", "strict", "verdict", "time");
}

void print_row(const sc::FunctionResult& r) {
  const auto& j = r.judgement;
  const std::string width = compact(j.width.percentile(0.5)) + "/" + compact(j.width.percentile(0.99));
  const std::string used = std::to_string(j.usage.percentile(0.99)) + "%";
  std::printf("%-16s %-18s %8llu %8s %7s %13s %6s %8llu %-7s %-7s %5.2fs\n", r.id.c_str(), r.file.c_str(),
              (unsigned long long)r.samples, compact(j.stats.max_ulp()).c_str(),
              compact(j.stats.percentile(0.999)).c_str(), width.c_str(), used.c_str(),
              (unsigned long long)j.failed, r.strict_verdict.c_str(), r.verdict.c_str(), r.wall_s);
  std::fflush(stdout);
}

int run(const std::string& output, const std::string& library_root, const std::string& device,
        const std::string& filter, size_t max_samples, bool validation) {
  const auto t0 = std::chrono::steady_clock::now();
  sc::RunInfo info;
  info.started = sc::iso_time_now();
  const auto selected = sc::Registry::global().match(filter);
  if (selected.empty()) {
    std::fprintf(stderr, "shaderconf: no function matches '%s' (see `shaderconf list`)\n", filter.c_str());
    return 2;
  }
  sc::Context& ctx = sc::Context::shared({device, validation});
  sc::Compiler compiler(library_root);
  info.library_root = compiler.library_root().string();
  sc::SuiteOptions options;
  options.max_samples = max_samples;
  sc::SuiteRunner runner(ctx, compiler, options);

  std::printf("shaderconf run: %zu functions on %s (%s), library %s\n", selected.size(),
              ctx.info().name.c_str(), (ctx.info().driver_name + " " + ctx.info().driver_info).c_str(),
              info.library_root.c_str());
  print_header();
  const bool tty = isatty(fileno(stderr));
  std::vector<std::pair<const sc::FunctionUnderTest*, sc::FunctionResult>> results;
  int bad = 0;
  for (size_t i = 0; i < selected.size(); ++i) {
    const auto* f = selected[i];
    if (tty) std::fprintf(stderr, "[%zu/%zu] %s ...\r", i + 1, selected.size(), f->name().c_str());
    sc::FunctionResult r = runner.run(*f);
    if (i == 0) info.startup_s = seconds_since_process_start();
    if (tty) std::fprintf(stderr, "\033[K");
    for (const auto& m : ctx.take_validation_messages()) {
      r.verdict = "error";
      r.error += "validation layer: " + m + "\n";
    }
    print_row(r);
    if (!r.passed()) ++bad;
    results.emplace_back(f, std::move(r));
    if (ctx.poisoned()) break;  // a hung dispatch: the device cannot run anything else
  }
  info.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const auto& [f, r] : results)
    if (!r.passed()) std::printf("\nFAILED %s\n", r.report(*f).c_str());
  if (!results.empty() && results.front().second.strict_verdict == "skipped")
    std::printf("\nstrict judge skipped: %s\n", results.front().second.strict_note.c_str());
  std::printf("\n%zu functions, %zu passed, %d not; %.2f s (first result %.2f s after start)\n",
              results.size(), results.size() - size_t(bad), bad, info.wall_s, info.startup_s);
  if (!output.empty()) {
    sc::write_file_atomically(output, sc::results_document(info, ctx.info(), results).dump(2) + "\n");
    std::printf("results: %s\n", output.c_str());
  }
  return bad ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"shaderconf: conformance of the Himalaya common shader library on Vulkan drivers"};
  app.require_subcommand(1);

  std::string output, library_root, device, filter;
  size_t max_samples = 0;
  bool no_validation = false;
  auto* run_cmd = app.add_subcommand("run", "run every function under test, print the table, write the results file");
  run_cmd->add_option("--output,-o", output, "results file (JSON)");
  run_cmd->add_option("--library-root", library_root,
                      "judge another checkout of the library (default: this checkout's glsl/, or SHADERCONF_LIBRARY_ROOT)");
  run_cmd->add_option("--device", device,
                      "Vulkan device: name substring or index (default: SHADERCONF_DEVICE, then lavapipe)");
  run_cmd->add_option("--filter", filter, "comma-separated globs over function names and files, e.g. 'D_*,common/brdf.glsl'");
  run_cmd->add_option("--max-samples", max_samples, "judge only the first N samples of each domain (quick runs)");
  run_cmd->add_flag("--no-validation", no_validation, "do not load the validation layer");

  auto* list_cmd = app.add_subcommand("list", "list the functions under test");
  list_cmd->add_option("--filter", filter, "comma-separated globs");
  app.add_subcommand("devices", "list the Vulkan devices the loader sees");

  CLI11_PARSE(app, argc, argv);
  int rc = 0;
  try {
    if (*run_cmd) {
      rc = run(output, library_root, device, filter, max_samples, !no_validation);
    } else if (*list_cmd) {
      for (const auto* f : sc::Registry::global().match(filter))
        std::printf("%-16s %-22s %s\n", f->name().c_str(), f->file.c_str(), f->domain_note.c_str());
    } else {
      for (const auto& d : sc::Context::list_devices()) std::printf("%s\n", d.c_str());
    }
  } catch (const sc::NoDriverError& e) {
    std::fprintf(stderr, "shaderconf: %s\n", e.what());
    rc = 2;
  } catch (const sc::Error& e) {
    std::fprintf(stderr, "shaderconf: %s\n", e.what());
    rc = 2;
  }
  sc::exit_process(rc);
}
