// shaderconf watch: the library root watched, each save's affected functions re-judged and
// their verdicts printed as they come (harness/run/watch.h has the logic and the rules).
#include <chrono>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>

#include "harness/core/error.h"
#include "harness/registry/derived_declarations.h"
#include "harness/registry/registry.h"
#include "harness/report/affected.h"
#include "harness/run/watch.h"
#include "harness/vulkan/context.h"
#include "tools/commands.h"

namespace sc::tool {
namespace {

struct WatchCommandOptions {
  std::string library_root, device, filter;
  std::vector<std::string> include_dirs;
  WatchOptions watch;
  bool validation = true;
  bool quick_only = false;
  bool timings = false;
};

// The first lines of a message: a compile error's file:line and what glslang said of it.
std::string head_of(const std::string& text, int lines) {
  size_t at = 0;
  for (int k = 0; k < lines && at != std::string::npos; ++k) at = text.find('\n', at ? at + 1 : 0);
  return text.substr(0, at);
}

// One line per verdict: the phase, the function, its file, then run's columns in short (samples,
// max ULP, values outside the allowed set, strict, code, verdict) and the time since the save.
// An error (a compile error) gives its message instead, indented after its line.
void print_verdict(const WatchVerdict& v, int id_width, bool timings, double selected_s) {
  const FunctionResult& r = v.result;
  const TerminalStyle& style = terminal_style();
  const char* phase = v.phase == WatchVerdict::quick ? "quick" : "full";
  const double ms = v.since_save_s * 1e3;
  if (r.verdict == Verdict::error || r.not_judged()) {
    std::string message = head_of(r.error, 2);
    for (size_t at = message.find('\n'); at != std::string::npos; at = message.find('\n', at + 1)) message.insert(at + 1, "    ");
    std::printf("%-5s %-*s %s %s %.0f ms\n    %s\n", phase, id_width, r.id.c_str(), r.file.c_str(),
                style.verdict(to_string(r.verdict)).c_str(), ms, message.c_str());
  } else {
    const auto& j = r.spec_verdict || !r.derived.verdict ? r.judgement : r.derived.gpu;
    const char* code = r.derived.port == Verdict::fail ? "port!" : to_string(r.derived.verdict);
    // The quick verdict has no strict judge (harness/run/watch.h): its column is the full line's.
    const std::string strict = v.phase == WatchVerdict::quick ? "" : ", strict " + style.verdict(to_string(r.strict_verdict));
    std::printf("%-5s %-*s %s %llu samples, max %.0f ULP, %llu outside%s, code %s: %s %.0f ms\n", phase, id_width,
                r.id.c_str(), r.file.c_str(), (unsigned long long)r.samples, double(j.stats.max_ulp()),
                (unsigned long long)j.failed, strict.c_str(), style.verdict(code).c_str(),
                style.verdict(to_string(r.verdict)).c_str(), ms);
  }
  if (timings)
    std::printf("    selected %.1f ms after the save; compile %.1f ms, set-up (buffers, pipelines) %.1f, dispatch %.1f, "
                "judge %.1f\n",
                selected_s * 1e3, r.compile_s * 1e3, r.setup_s * 1e3, r.dispatch_s * 1e3, r.judge_s * 1e3);
  std::fflush(stdout);
}

int watch_main(const WatchCommandOptions& o) {
  WatchOptions options = o.watch;
  options.library_root = o.library_root;
  options.include_dirs = as_paths(o.include_dirs);
  options.full = !o.quick_only;
  if (options.derived_samples == 0) options.quick_derived_samples = 0;
  // The functions `run` judges: the declared ones and those declared from the library's code
  // when watch starts (a function added later is judged after a restart).
  static DerivedDeclarations from_code;
  static Registry code;
  std::vector<const FunctionUnderTest*> functions;
  {
    Compiler compiler(options.library_root, {}, options.include_dirs);
    if (options.derived_samples > 0) from_code = declarations_from_code(compiler, Registry::global().functions());
    for (const auto& f : from_code.functions) code.add(f);
    check_filter(o.filter, compiler, &code);
    for (const Registry* r : {static_cast<const Registry*>(&Registry::global()), static_cast<const Registry*>(&code)})
      for (const auto* f : r->match(o.filter, compiler)) functions.push_back(f);
  }
  int id_width = 8;
  for (const auto* f : functions) id_width = std::max(id_width, int(f->name().size()));

  Context& ctx = Context::shared({o.device, o.validation});
  const AffectedFn affected = [&functions](const Compiler& compiler) -> AffectedSelection {
    return [graph = include_graph(compiler, functions), root = compiler.library_root()](const std::vector<std::string>& paths) {
      std::vector<ChangedPath> changed;
      for (const auto& p : paths) changed.push_back({ChangedPath::library, p, {}, (root / p).generic_string()});
      return affected_by(graph, changed).ids;
    };
  };
  WatchSession session(ctx, functions, affected, options);
  LibraryWatcher watcher(session.library_root(), options);
  std::printf("shaderconf watch: %s on %s (%s), library %s; each save: a quick verdict of %zu samples%s (start-up %.2f s)\n",
              count_of(functions.size(), "function").c_str(), ctx.info().name.c_str(),
              (ctx.info().driver_name + " " + ctx.info().driver_info).c_str(), session.library_root().c_str(),
              options.quick_samples,
              options.full ? (options.full_samples ? ", then " + std::to_string(options.full_samples) + " samples"
                                                   : std::string(", then the whole domain"))
                                 .c_str()
                           : "",
              session.startup_s());
  std::printf("watching %s (Ctrl-C ends; nothing watch judges is recorded, the gate and CI run on their own)\n",
              session.library_root().c_str());
  std::fflush(stdout);

  WatchSink sink;
  double selected_s = 0;
  sink.change = [&selected_s](const WatchChange& c) {
    selected_s = c.selected_s;
    std::string files;
    for (const auto& p : c.paths) files += (files.empty() ? "" : ", ") + p;
    std::printf("saved %s: %s affected\n", files.c_str(), count_of(c.ids.size(), "function").c_str());
    std::fflush(stdout);
  };
  // Per change: the last verdict of each function (its full one where it ran), for the line
  // that ends the change.
  std::map<std::string, Verdict> last;
  sink.verdict = [id_width, &last, &o, &selected_s](const WatchVerdict& v) {
    print_verdict(v, id_width, o.timings, selected_s);
    last[v.result.id] = v.result.verdict;
  };
  sink.note = [](const std::string& text) {
    std::printf("%s\n", text.c_str());
    std::fflush(stdout);
  };
  for (;;) {
    const auto change = watcher.next(-1);
    if (!change) continue;
    last.clear();
    session.judge(change->paths, sink, [&] { return watcher.pending(); }, change->at);
    size_t passed = 0;
    for (const auto& [id, verdict] : last) passed += verdict == Verdict::pass;
    std::printf("done in %.2f s: %s, %zu passed, %zu not\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - change->at).count(),
                count_of(last.size(), "function").c_str(), passed, last.size() - passed);
    std::fflush(stdout);
  }
}

}  // namespace

Command add_watch_command(CLI::App& app) {
  auto o = std::make_shared<WatchCommandOptions>();
  auto* cmd = app.add_subcommand(
      "watch",
      "watch the library root and re-judge the functions each save affects, printing a quick verdict then a full "
      "one per function (Linux; a development aid: nothing it keeps is trusted by `run`, `gate` or `ci`, which stay "
      "one-shot processes, and it writes no results or history)");
  add_color_option(cmd);
  cmd->add_option("--library-root", o->library_root,
                  "root of the library to watch (default: SHADERCONF_LIBRARY_ROOT, then the glsl/ of the checkout you stand in)")
      ->check(non_empty());
  add_include_dir_option(cmd, o->include_dirs);
  cmd->add_option("--device", o->device, "Vulkan device: name substring or index (default: SHADERCONF_DEVICE, then lavapipe)")
      ->check(non_empty());
  cmd->add_option("--filter", o->filter, "watch only these functions: comma-separated globs over names and files")
      ->check(non_empty());
  const uint64_t most = uint64_t(std::numeric_limits<int64_t>::max());
  cmd->add_option("--quick-samples", o->watch.quick_samples,
                  "samples of each function's first verdict, spread evenly over its domain (default 4096)")
      ->check(positive_count(most));
  cmd->add_option("--max-samples", o->watch.full_samples,
                  "samples of each function's second (full) verdict, spread evenly (default: the whole domain, as `run`)")
      ->check(positive_count(most));
  cmd->add_option("--derived-samples", o->watch.derived_samples,
                  "samples of the full verdict judged by the sets derived from the code as well (0: not at all)")
      ->check(count_from(0, most));
  cmd->add_flag("--quick-only", o->quick_only, "the quick verdicts alone, no full run after them");
  cmd->add_flag("--timings", o->timings, "print under each verdict where its time went (selection, compile, set-up, dispatch, judge)");
  cmd->add_flag("--no-validation", [o](int64_t) { o->validation = false; }, "do not load the validation layer");
  return {cmd, [o] { return watch_main(*o); }};
}

}  // namespace sc::tool
