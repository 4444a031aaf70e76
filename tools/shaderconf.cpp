// shaderconf: the command-line tool.
//
//   shaderconf run [--output FILE] [--library-root DIR] [--device NAME] [--filter PATTERN]
//   shaderconf list [--filter PATTERN]
//   shaderconf devices
//   shaderconf gate | baseline update | affected | history | dashboard   (tools/commands.h)
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>

#include "harness/affected.h"
#include "harness/compiler.h"
#include "harness/context.h"
#include "harness/error.h"
#include "harness/gate.h"
#include "harness/history.h"
#include "harness/junit.h"
#include "harness/kernel.h"
#include "harness/mutate.h"
#include "harness/registry.h"
#include "harness/results.h"
#include "harness/suite.h"
#include "tools/commands.h"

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

int id_width = 16;  // widened to the longest function id of the run

// Columns: the distance from the reference (max, p99.9), the allowed set's width (median and
// p99, in ULP), how much of it the driver used (p99, percent of the way to the edge), the
// failures of the spec judge, the strict judge's verdict, and the overall verdict.
void print_header() {
  std::printf("%-*s %-20s %8s %8s %7s %13s %6s %8s %-7s %-7s %6s\n", id_width, "function", "file", "samples",
              "max ULP", "p99.9", "width p50/99", "used", "failed", "strict", "verdict", "time");
}

void print_row(const sc::FunctionResult& r) {
  const auto& j = r.judgement;
  const std::string width = compact(j.width.percentile(0.5)) + "/" + compact(j.width.percentile(0.99));
  const std::string used = std::to_string(j.usage.percentile(0.99)) + "%";
  std::printf("%-*s %-20s %8llu %8s %7s %13s %6s %8llu %-7s %-7s %5.2fs\n", id_width, r.id.c_str(), r.file.c_str(),
              (unsigned long long)r.samples, compact(j.stats.max_ulp()).c_str(),
              compact(j.stats.percentile(0.999)).c_str(), width.c_str(), used.c_str(),
              (unsigned long long)j.failed, r.strict_verdict.c_str(), r.verdict.c_str(), r.wall_s);
  std::fflush(stdout);
}

// The worst of repeated results of one function: error, then fail, then pass; among equals the
// larger max error (the same order as sc::merge_repeats, which merges their records).
size_t worst_of(const std::vector<sc::FunctionResult>& reps) {
  auto rank = [](const sc::FunctionResult& r) { return r.verdict == "pass" ? 0 : r.verdict == "fail" ? 1 : 2; };
  size_t w = 0;
  for (size_t k = 1; k < reps.size(); ++k)
    if (rank(reps[k]) > rank(reps[w]) ||
        (rank(reps[k]) == rank(reps[w]) && reps[k].judgement.stats.max_ulp() > reps[w].judgement.stats.max_ulp()))
      w = k;
  return w;
}

namespace fs = std::filesystem;

// Whether writing `a` could replace the file `b` (or `b` is `a`'s file): the same file now
// (hard or symbolic links), or the same path once relative parts and symbolic links of the
// directories are resolved (neither need exist yet).
bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (fs::equivalent(a, b, ec)) return true;
  const fs::path ca = fs::weakly_canonical(fs::absolute(a, ec), ec);
  const fs::path cb = fs::weakly_canonical(fs::absolute(b, ec), ec);
  return ca == cb || fs::absolute(a, ec).lexically_normal() == cb;
}

// The filter's patterns must each select something: a typo beside good patterns would
// otherwise run (and pass) fewer functions than asked for.
void check_filter(const std::string& filter) {
  const auto missing = sc::Registry::global().unmatched(filter);
  if (!missing.empty())
    throw sc::Error("--filter pattern '" + missing.front() + "' matches no function under test (see `shaderconf list`)");
}

// Everything a run is given, checked before anything runs: a usage error is exit 2 and one
// line, never a run that judges something else than what was asked.
void check_run_options(const sc::tool::RunOptions& o) {
  sc::time_limit_seconds();  // SHADERCONF_TIMEOUT_S: the kernel's own rule, checked before the run
  check_filter(o.filter);
  const fs::path history = sc::history_path(o.history, sc::tool::default_history());
  if (history.empty()) return;
  // The results file written over the history would replace every recorded run with JSON
  // (and the next open refuse it); its -wal and -shm hold the latest runs.
  for (const auto& [what, out] : {std::pair{"--output", o.output}, std::pair{"--junit", o.junit}})
    for (const char* suffix : {"", "-wal", "-shm", "-journal"})
      if (!out.empty() && same_file(out, history.string() + suffix))
        throw sc::Error(std::string(what) + " " + out + " is the history database " + history.string() + suffix +
                        ": give another file for the results (or --history elsewhere)");
}

}  // namespace

int sc::tool::run_suite(const RunOptions& o, nlohmann::json* doc_out) {
  check_run_options(o);
  const auto t0 = std::chrono::steady_clock::now();
  sc::RunInfo info;
  info.started = sc::iso_time_now();
  std::vector<const sc::FunctionUnderTest*> selected;
  for (const auto* f : sc::Registry::global().match(o.filter))
    if (!o.only || std::find(o.only_ids.begin(), o.only_ids.end(), f->name()) != o.only_ids.end()) selected.push_back(f);
  if (selected.empty()) {
    std::fprintf(stderr, "shaderconf: no function matches '%s' (see `shaderconf list`)\n", o.filter.c_str());
    return 2;
  }
  const int repeat = std::max(1, o.repeat);
  sc::Context* ctx = &sc::Context::shared({o.device, o.validation});
  sc::Compiler compiler(o.library_root, {}, sc::tool::as_paths(o.include_dirs));
  info.library_root = compiler.library_root().string();
  sc::SuiteOptions options;
  options.max_samples = o.max_samples;
  auto runner = std::make_unique<sc::SuiteRunner>(*ctx, compiler, options);

  std::printf("shaderconf run: %zu functions on %s (%s), library %s%s\n", selected.size(),
              ctx->info().name.c_str(), (ctx->info().driver_name + " " + ctx->info().driver_info).c_str(),
              info.library_root.c_str(), repeat > 1 ? (", each run " + std::to_string(repeat) + " times").c_str() : "");
  for (const auto* f : selected) id_width = std::max(id_width, int(f->name().size()));
  print_header();
  const bool tty = isatty(fileno(stderr));
  std::vector<std::pair<const sc::FunctionUnderTest*, sc::FunctionResult>> results;
  std::vector<std::vector<sc::FunctionResult>> repeats;
  std::vector<std::string> flaky;
  int bad = 0;
  std::string no_device;  // set when a hung device could not be replaced
  for (size_t i = 0; i < selected.size(); ++i) {
    const auto* f = selected[i];
    std::vector<sc::FunctionResult> reps;
    if (!runner) {  // every function is still listed, with why it did not run
      sc::FunctionResult r;
      r.id = f->name();
      r.function = f->function;
      r.file = f->file;
      r.device = ctx->info();
      r.verdict = "error";
      r.error = no_device;
      print_row(r);
      reps.push_back(std::move(r));
    }
    for (int k = 0; k < repeat && runner; ++k) {
      if (tty) std::fprintf(stderr, "[%zu/%zu] %s ...\r", i + 1, selected.size(), f->name().c_str());
      sc::FunctionResult r = runner->run(*f);
      if (i == 0 && k == 0) info.startup_s = seconds_since_process_start();
      if (tty) std::fprintf(stderr, "\033[K");
      for (const auto& m : ctx->take_validation_messages()) {
        r.verdict = "error";
        r.error += "validation layer: " + m + "\n";
      }
      print_row(r);
      reps.push_back(std::move(r));
      if (ctx->poisoned()) {
        // A hung dispatch: that device is lost to this process. The rest of the suite runs on
        // a new one (the hung one keeps a core busy until the process ends); the runner's
        // buffers belong to the old device and are abandoned with it.
        std::fprintf(stderr, "shaderconf: %s timed out; the device is replaced for the rest of the run\n",
                     f->name().c_str());
        runner.reset();
        try {
          ctx = &sc::Context::renew_shared();
          runner = std::make_unique<sc::SuiteRunner>(*ctx, compiler, options);
        } catch (const sc::Error& e) {
          no_device = std::string("not run: the device was replaced after ") + f->name() +
                      " timed out, and a new one could not be made: " + e.what();
        }
        break;  // no repeat of a function that hangs: its verdict is already "error"
      }
    }
    bool differs = false;
    for (const auto& r : reps) differs = differs || r.verdict != reps.front().verdict;
    if (differs) flaky.push_back(f->name());
    sc::FunctionResult r = reps[worst_of(reps)];
    if (!r.passed() || differs) ++bad;
    results.emplace_back(f, std::move(r));
    repeats.push_back(std::move(reps));
  }
  info.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const auto& [f, r] : results)
    if (!r.passed()) std::printf("\nFAILED %s\n", r.report(*f).c_str());
  for (const auto& id : flaky)
    std::printf("\nFLAKY %s: its verdict differs between %d identical runs (never counted as a pass)\n", id.c_str(), repeat);
  if (!results.empty() && results.front().second.strict_verdict == "skipped")
    std::printf("\nstrict judge skipped: %s\n", results.front().second.strict_note.c_str());
  std::printf("\n%zu functions, %zu passed, %d not; %.2f s (first result %.2f s after start)\n",
              results.size(), results.size() - size_t(bad), bad, info.wall_s, info.startup_s);

  nlohmann::json doc = sc::results_document(info, ctx->info(), results);
  // Added keys (the results file's keys only grow): what was selected, so that the gate can
  // tell a function that disappeared from one that was not asked for; the commit; repeats.
  nlohmann::json ids = nlohmann::json::array();
  for (const auto* f : selected) ids.push_back(f->name());
  doc["selection"] = {{"filter", o.filter}, {"functions", ids}, {"max_samples", o.max_samples}};
  const sc::GitInfo git = sc::git_info(compiler.library_root());
  doc["git"] = {{"commit", git.commit}, {"branch", git.branch}, {"dirty", git.dirty}};
  doc["repeat"] = repeat;
  doc["summary"]["flaky"] = flaky.size();
  if (repeat > 1)
    for (size_t i = 0; i < repeats.size(); ++i) {
      std::vector<nlohmann::json> records;
      for (const auto& r : repeats[i]) records.push_back(sc::to_json(r, *results[i].first));
      doc["functions"][i] = sc::merge_repeats(records);
    }
  if (!o.output.empty()) {
    sc::write_file_atomically(o.output, doc.dump(2) + "\n");
    std::printf("results: %s\n", o.output.c_str());
  }
  if (!o.junit.empty()) {
    // One suite named after the driver (two drivers' reports in one CI view do not collide),
    // file and line for annotations, flaky as a failure of its own type, and every registered
    // function that this run did not select as skipped (harness/junit.h).
    const std::string key = sc::driver_key(doc);
    sc::JUnitSuite suite{"shaderconf " + key, info.started, {}};
    suite.properties = {{"driver", key},
                        {"driver_name", ctx->info().driver_name},
                        {"driver_info", ctx->info().driver_info},
                        {"device", ctx->info().name},
                        {"commit", git.commit},
                        {"dirty", git.dirty ? "true" : "false"},
                        {"library_root", info.library_root},
                        {"filter", o.filter}};
    // The line of each definition, by the tokenizer mutate uses (comments and preprocessor
    // lines skipped); read once per file.
    std::map<std::string, std::map<std::string, int>> lines;
    const auto where = [&](const sc::FunctionUnderTest& f) -> std::pair<std::string, int> {
      const fs::path path = compiler.library_root() / f.file;
      auto [it, fresh] = lines.try_emplace(f.file);
      if (fresh) {
        std::ifstream in(path, std::ios::binary);
        std::stringstream text;
        text << in.rdbuf();
        for (const auto& g : sc::glsl_functions(sc::glsl_tokens(text.str()), f.file))
          it->second.try_emplace(g.name, g.line);  // the first definition of an overloaded name
      }
      const auto l = it->second.find(f.function);
      return {sc::repository_relative(path, f.file), l == it->second.end() ? 0 : l->second};
    };
    std::vector<sc::JUnitCase> cases;
    for (size_t i = 0; i < results.size(); ++i) {
      const auto& [f, r] = results[i];
      const bool is_flaky = std::find(flaky.begin(), flaky.end(), f->name()) != flaky.end();
      const auto [file, line] = where(*f);
      sc::JUnitCase c{sc::junit_classname(r.file), r.id, r.wall_s, is_flaky ? "flaky" : r.verdict, "", "", file, line};
      if (is_flaky) {
        c.message = "flaky: the verdict differs between " + std::to_string(repeat) + " identical runs";
        for (const auto& rep : repeats[i]) c.details += rep.verdict + "\n";
      } else if (!r.passed()) {
        c.message = r.verdict == "error" ? r.error : std::to_string(r.judgement.failed) + " values outside the allowed set";
        c.details = r.report(*f);
      }
      cases.push_back(std::move(c));
    }
    for (const auto& f : sc::Registry::global().functions()) {
      if (std::find(selected.begin(), selected.end(), &f) != selected.end()) continue;
      const auto [file, line] = where(f);
      cases.push_back({sc::junit_classname(f.file), f.name(), 0, "skipped",
                       o.only ? "not run: not selected by this run (--filter '" + o.filter + "', --since)"
                              : "not run: not selected by --filter '" + o.filter + "'",
                       "", file, line});
    }
    sc::write_file_atomically(o.junit, sc::junit_xml(suite, cases));
    std::printf("junit: %s\n", o.junit.c_str());
  }
  const auto history = sc::history_path(o.history, default_history());
  if (!history.empty()) {
    // The history is a record, not the result: a database that cannot be written is reported
    // and the run's status stands.
    try {
      sc::History h(history);
      const auto rec = h.record(doc, "run");
      std::printf("history: %s (run %lld)\n", history.c_str(), (long long)rec.run_id);
    } catch (const sc::Error& e) {
      std::fprintf(stderr, "shaderconf: not recorded in the history: %s\n", e.what());
    }
  }
  if (doc_out) *doc_out = std::move(doc);
  return bad ? 1 : 0;
}

CLI::Validator sc::tool::positive_count(uint64_t max) {
  return CLI::Validator(
      [max](std::string& s) -> std::string {
        const std::string why = "'" + s + "' is not a count: give a whole number from 1 to " + std::to_string(max);
        if (s.empty() || s.size() > 20 || s.find_first_not_of("0123456789") != std::string::npos) return why;
        errno = 0;
        const unsigned long long v = std::strtoull(s.c_str(), nullptr, 10);
        return errno == ERANGE || v == 0 || v > max ? why : std::string();
      },
      "N>0", "COUNT");
}

CLI::Validator sc::tool::non_empty() {
  return CLI::Validator(
      [](std::string& s) { return s.empty() ? std::string("an empty value: leave the option out for the default") : std::string(); },
      "", "NONEMPTY");
}

void sc::tool::add_include_dir_option(CLI::App* cmd, std::vector<std::string>& dirs) {
  cmd->add_option("--include-dir", dirs,
                  "include directory searched after the library root, for #include \"x\" and <x> (repeatable; default: "
                  "SHADERCONF_INCLUDE_PATH)")
      ->allow_extra_args(false)  // one directory per --include-dir: what follows is not swallowed
      ->check(sc::tool::non_empty())
      ->check(CLI::ExistingDirectory);
}

std::vector<std::filesystem::path> sc::tool::as_paths(const std::vector<std::string>& dirs) {
  return {dirs.begin(), dirs.end()};
}

void sc::tool::add_run_options(CLI::App* cmd, RunOptions& o) {
  cmd->add_option("--library-root", o.library_root,
                  "judge another checkout of the library (default: this checkout's glsl/, or SHADERCONF_LIBRARY_ROOT)")
      ->check(sc::tool::non_empty());
  add_include_dir_option(cmd, o.include_dirs);
  cmd->add_option("--device", o.device, "Vulkan device: name substring or index (default: SHADERCONF_DEVICE, then lavapipe)")
      ->check(sc::tool::non_empty());
  cmd->add_option("--filter", o.filter, "comma-separated globs over function names and files, e.g. 'D_*,common/brdf.glsl'")
      ->check(sc::tool::non_empty());
  cmd->add_option("--max-samples", o.max_samples, "judge only the first N samples of each domain (quick runs; N >= 1)")
      ->check(positive_count(uint64_t(std::numeric_limits<int64_t>::max())));
  cmd->add_flag("--no-validation", [&o](int64_t) { o.validation = false; }, "do not load the validation layer");
  cmd->add_option("--junit", o.junit, "also write JUnit XML, one testcase per function")->check(sc::tool::non_empty());
  cmd->add_option("--history", o.history,
                  "run history database (default: SHADERCONF_HISTORY, then <build>/history.sqlite; 'off': none)")
      ->check(sc::tool::non_empty());
  cmd->add_option("--repeat", o.repeat, "run each function N times; a verdict that differs is reported as flaky")
      ->check(positive_count(1000));
}

std::filesystem::path sc::tool::source_dir() { return SHADERCONF_SOURCE_DIR; }
std::filesystem::path sc::tool::default_history() {
  return std::filesystem::path(SHADERCONF_BINARY_DIR) / "history.sqlite";
}

nlohmann::json sc::tool::read_json_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw sc::Error("cannot read " + path.string() + ": it is a directory");
  std::ifstream in(path);
  if (!in) throw sc::Error("cannot read " + path.string() + ": " + std::strerror(errno));
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw sc::Error(path.string() + " is not JSON: " + e.what());
  }
}

namespace {

// One line on stderr, whatever the message holds.
void print_error(const std::string& what) {
  std::string line = what;
  while (!line.empty() && line.back() == '\n') line.pop_back();
  std::replace(line.begin(), line.end(), '\n', ' ');
  std::fprintf(stderr, "shaderconf: %s\n", line.c_str());
}

int run_main(int argc, char** argv) {
  CLI::App app{"shaderconf: conformance of the Himalaya common shader library on Vulkan drivers"};
  app.require_subcommand(1);

  sc::tool::RunOptions run_options;
  std::string filter;
  auto* run_cmd = app.add_subcommand("run", "run every function under test, print the table, write the results file");
  run_cmd->add_option("--output,-o", run_options.output, "results file (JSON)")->check(sc::tool::non_empty());
  sc::tool::add_run_options(run_cmd, run_options);

  auto* list_cmd = app.add_subcommand("list", "list the functions under test");
  list_cmd->add_option("--filter", filter, "comma-separated globs")->check(sc::tool::non_empty());
  app.add_subcommand("devices", "list the Vulkan devices the loader sees");

  std::vector<sc::tool::Command> commands;
  for (auto add : {sc::tool::add_gate_commands, sc::tool::add_history_commands, sc::tool::add_dashboard_commands,
                    sc::tool::add_mutate_commands})
    for (auto& c : add(app)) commands.push_back(std::move(c));

  // Not CLI11_PARSE: it exits with CLI11's own codes (105 and up) where a usage error is 2.
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == int(CLI::ExitCodes::Success)) return app.exit(e);  // --help
    print_error(e.what() + std::string(" (see --help)"));
    return 2;
  }
  const auto chosen = std::find_if(commands.begin(), commands.end(), [](const auto& c) { return bool(*c.app); });
  if (*run_cmd) return sc::tool::run_suite(run_options, nullptr);
  if (chosen != commands.end()) return chosen->run();
  if (*list_cmd) {
    check_filter(filter);
    for (const auto* f : sc::Registry::global().match(filter))
      std::printf("%-16s %-22s %s\n", f->name().c_str(), f->file.c_str(), f->domain_note.c_str());
    return 0;
  }
  for (const auto& d : sc::Context::list_devices()) std::printf("%s\n", d.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  sc::remove_temporary_files_on_signal();
  int rc = 2;
  // Every error is exit 2 and a message, never an abort: sc::Error is the harness's own,
  // anything else (nlohmann's type errors, std::bad_alloc, filesystem errors) is a bug to
  // report but still not a core dump.
  try {
    rc = run_main(argc, argv);
  } catch (const sc::Error& e) {
    std::fprintf(stderr, "shaderconf: %s\n", e.what());
  } catch (const std::exception& e) {
    print_error(e.what());
  } catch (...) {
    print_error("an unknown exception");
  }
  sc::exit_process(rc);
}
