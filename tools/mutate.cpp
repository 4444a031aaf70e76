// shaderconf mutate: the suite's power, measured by the suite itself. Small wrong changes of
// every function body of the library (harness/mutate/mutate.h) are applied one at a time to a scratch
// copy of it, and each is judged by the functions under test that can observe it (the mutated
// function and every function under test whose kernel reaches it through calls), in one
// process on one device. A mutant is
//   killed      a function that passes on the library fails, errs or times out on the mutant;
//   survived    every observer still passes: the judges let a wrong change through;
//   equivalent  every observer's kernel optimises to the original's SPIR-V (provably the same
//               computation), or a reviewed decision in the equivalence file says so;
//   stillborn   it does not compile (not a change a library could ship);
//   unjudged    no function under test that reaches it passes on the unmutated library, so
//               none can tell it from the library (those functions are listed as not judging);
//   unobserved  no function under test reaches the mutated function (a coverage gap).
// The score is killed / (killed + survived), and undefined where that is 0 / 0: a row, a file
// or a library of which nothing was judged has no score, and fails --min-score, rather than
// the 100 % of a judge that was never asked.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <sstream>

#include "harness/report/affected.h"
#include "harness/compile/compiler.h"
#include "harness/vulkan/context.h"
#include "harness/core/error.h"
#include "harness/report/junit.h"
#include "harness/mutate/mutate.h"
#include "harness/mutate/scratch.h"
#include "harness/registry/registry.h"
#include "harness/report/results.h"
#include "harness/report/schema.h"
#include "harness/run/suite_runner.h"
#include "tools/commands.h"

namespace sc::tool {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct MutateOptions {
  std::string library_root, filter, shard, output, junit, equivalent, device;
  std::vector<std::string> include_dirs;
  uint64_t seed = 1;
  size_t max = 0, max_samples = 0;
  double min_score = -1;
  bool validation = true;
  // "port": a mutant is killed by a function under test that fails on it (its port's judges
  // and the derived reference). "derived": by the derived reference alone, the gate of a tree
  // with no ports: the mutant's GPU values against the sets derived from the unmutated code
  // (the differential judge, harness/run/suite_runner.h), on kDerivedSamples samples of each
  // function unless --max-samples says otherwise.
  std::string reference = "port";
};

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw Error("cannot read " + p.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out) throw Error("cannot write " + p.string());
}

struct Outcome {
  std::string outcome;  // killed, survived, equivalent, stillborn, unjudged
  std::string by;       // the function under test that killed it
  std::string detail;   // how: its verdict and numbers, or the compile error's first line
  double seconds = 0;
};

std::string first_line(const std::string& s) { return s.substr(0, s.find('\n')); }

// Reviewed decisions: survivors a person showed to be equivalent, by key, with the argument.
std::map<std::string, std::string> read_equivalent(const fs::path& p) {
  std::map<std::string, std::string> out;
  if (p.empty()) return out;
  const json doc = read_json_file(p);
  if (!doc.is_object() || doc.value("format", "") != "shaderconf-equivalent-mutants" || !doc.contains("mutants") ||
      !doc["mutants"].is_array())
    throw Error(p.string() + ": not a shaderconf-equivalent-mutants file (\"format\", \"mutants\")");
  for (const auto& m : doc["mutants"]) {
    if (!m.is_object() || !m.contains("key") || !m["key"].is_string() || !m.contains("why") || !m["why"].is_string())
      throw Error(p.string() + ": each mutant needs a \"key\" and the argument \"why\" it is equivalent");
    out[m["key"].get<std::string>()] = m["why"].get<std::string>();
  }
  return out;
}

// K/N: this run takes the mutants whose index is K-1 modulo N. Digits only on either side of
// the slash (a stream would read "-4" as 2^64 - 4); nullopt for anything else.
std::optional<std::pair<size_t, size_t>> parse_shard(const std::string& s) {
  const size_t slash = s.find('/');
  if (slash == std::string::npos) return std::nullopt;
  auto number = [](const std::string& t) -> std::optional<size_t> {
    size_t v = 0;
    if (t.empty() || t.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || end != t.data() + t.size()) return std::nullopt;
    return v;
  };
  const auto k = number(s.substr(0, slash)), n = number(s.substr(slash + 1));
  if (!k || !n || *k == 0 || *k > *n) return std::nullopt;
  return std::pair{*k - 1, *n};
}

struct Tally {
  size_t mutants = 0, killed = 0, survived = 0, equivalent = 0, stillborn = 0, unjudged = 0;
  void add(const std::string& outcome) {
    ++mutants;
    if (outcome == "killed") ++killed;
    else if (outcome == "survived") ++survived;
    else if (outcome == "equivalent") ++equivalent;
    else if (outcome == "unjudged") ++unjudged;
    else ++stillborn;
  }
  // killed / (killed + survived); none when nothing was judged.
  std::optional<double> score() const {
    if (!killed && !survived) return std::nullopt;
    return double(killed) / double(killed + survived);
  }
  // For a tally without a score: "nothing judged: 3 unjudged (...), 1 equivalent".
  std::string nothing_judged() const {
    std::string parts;
    auto part = [&](size_t n, const std::string& what) {
      if (n) parts += (parts.empty() ? "" : ", ") + std::to_string(n) + " " + what;
    };
    part(unjudged, "unjudged (no function under test reaching it passes on the unmutated library)");
    part(equivalent, "equivalent");
    part(stillborn, "stillborn");
    return "nothing judged: " + (parts.empty() ? std::string("no mutant ran") : parts);
  }
  // "66.7%", or "undefined (nothing judged: ...)".
  std::string score_text() const {
    char buf[32];
    if (const auto s = score()) std::snprintf(buf, sizeof buf, "%.1f%%", 100 * *s);
    return score() ? std::string(buf) : "undefined (" + nothing_judged() + ")";
  }
  json to_json() const {
    json j = {{"mutants", mutants}, {"killed", killed}, {"survived", survived}, {"equivalent", equivalent},
              {"stillborn", stillborn}, {"unjudged", unjudged}, {"score", nullptr}};
    if (const auto s = score()) j["score"] = *s;
    else j["nothing_judged"] = nothing_judged();
    return j;
  }
};

// Why a function under test did not pass: the first line of its error, or its numbers.
std::string failure_detail(const FunctionResult& r) {
  return r.verdict == Verdict::error ? first_line(r.error)
                                     : std::to_string(r.judgement.failed) + " of " + std::to_string(r.judgement.values) +
                                           " values outside the allowed set (strict judge: " +
                                           std::string(to_string(r.strict_verdict)) + ")";
}

int run_mutate(const MutateOptions& o) {
  const auto t0 = Clock::now();
  // The options' values were checked as they were parsed (add_mutate_command); the filter's
  // patterns are checked here, before any work.
  const auto [shard_k, shard_n] = o.shard.empty() ? std::pair<size_t, size_t>{0, 1} : *parse_shard(o.shard);
  check_filter(o.filter);
  const Compiler pristine(o.library_root, {}, as_paths(o.include_dirs));  // resolves the root as `run` does
  const fs::path library = pristine.library_root();
  fs::path equivalent_file = o.equivalent;
  // The committed decisions of the checkout whose glsl/ this is (this project's layout).
  if (const fs::path checkout = checkout_dir(); equivalent_file.empty() &&
      fs::weakly_canonical(library) == fs::weakly_canonical(checkout / "glsl") &&
      fs::exists(checkout / "golden/mutants/equivalent.json"))
    equivalent_file = checkout / "golden/mutants/equivalent.json";
  const auto reviewed = read_equivalent(equivalent_file);

  // The copies of runs that ended without removing theirs and whose janitor went with them (a
  // container killed whole) go first, as results' temporary files of dead writers do.
  std::error_code tmp_ec;
  if (const fs::path tmp = fs::temp_directory_path(tmp_ec); !tmp_ec)
    for (const auto& d : remove_stale_scratch(tmp))
      std::printf("note: removed %s, the scratch copy of a mutate run that no longer runs\n", d.c_str());
  const ScratchLibrary scratch(library, pristine.library_config());
  // Every library file, its functions and their mutants.
  std::vector<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(scratch.library()))
    if (e.is_regular_file() && e.path().extension() == ".glsl")
      files.push_back(e.path().lexically_relative(scratch.library()).generic_string());
  std::sort(files.begin(), files.end());
  std::map<std::string, std::string> original;
  std::vector<GlslFunction> defined;
  std::vector<Mutant> all;
  size_t library_mutants = 0;
  for (const auto& f : files) {
    original[f] = read_text(scratch.library() / f);
    for (auto& fn : glsl_functions(glsl_tokens(original[f]), f)) defined.push_back(std::move(fn));
    for (auto& m : mutants_of(original[f], f)) all.push_back(std::move(m));
  }
  const CallGraph graph = call_graph(defined);
  library_mutants = all.size();

  // Who observes what: a function under test observes every library function its kernel
  // reaches (its own, what its `call` and preamble name, and what those call).
  std::vector<const FunctionUnderTest*> selected = Registry::global().match(o.filter);
  if (selected.empty()) throw Error("no function under test matches '" + o.filter + "'");
  const bool derived_only = o.reference == "derived";
  // --reference derived: the generated kernels' declarations without their ports (a scene's
  // kernels are not derived). Kept for the run: the observers point at them.
  static std::vector<FunctionUnderTest> portless;
  if (derived_only) {
    portless.reserve(selected.size());
    for (const auto* f : selected) {
      if (f->scene || f->contract) continue;
      FunctionUnderTest g = *f;
      g.judge = g.strict = nullptr;
      g.prepare = g.prepare_strict = nullptr;
      g.values = nullptr;
      portless.push_back(std::move(g));
    }
    selected.clear();
    for (const auto& g : portless) selected.push_back(&g);
    if (selected.empty()) throw Error("no generated kernel matches '" + o.filter + "': --reference derived judges no scene");
  }
  std::map<std::string, std::vector<const FunctionUnderTest*>> observers;
  for (const auto* f : selected) {
    for (const auto& g : graph.reachable(f->kernel_roots())) observers[g].push_back(f);
  }
  std::map<std::string, size_t> unobserved;  // function -> mutants no selected test reaches
  std::vector<Mutant> candidates;
  for (auto& m : all) {
    if (observers.count(m.function)) candidates.push_back(std::move(m));
    else if (o.filter == "*") ++unobserved[m.file + " " + m.function];
  }
  std::vector<Mutant> chosen;
  for (size_t i = 0; i < candidates.size(); ++i)
    if (i % shard_n == shard_k) chosen.push_back(candidates[i]);
  if (o.max && chosen.size() > o.max) {
    std::mt19937_64 rng(o.seed);
    std::shuffle(chosen.begin(), chosen.end(), rng);
    chosen.resize(o.max);
    std::stable_sort(chosen.begin(), chosen.end(), [&](const Mutant& a, const Mutant& b) {
      return a.file != b.file ? a.file < b.file : a.offset < b.offset;
    });
  }

  // The unmutated library: each observer must pass on it to kill anything, and its time sets
  // its limit on the mutants (10 times its own time, at least 2 s: a mutant that loops until
  // lavapipe's 65,535-iteration cut takes hundreds of times longer, while run-to-run noise
  // on a loaded machine stays within a factor of 3).
  std::set<const FunctionUnderTest*> needed;
  for (const auto& m : chosen)
    for (const auto* f : observers[m.function]) needed.insert(f);
  std::printf("shaderconf mutate: %zu of %zu mutants (%zu functions under test observe them), library %s\n",
              chosen.size(), candidates.size(), needed.size(), library.c_str());
  if (const auto& left = scratch.skipped(); !left.empty()) {
    std::string names;
    for (size_t i = 0; i < left.size() && i < 5; ++i) names += (i ? ", " : "") + left[i];
    if (left.size() > 5) names += ", ...";
    std::printf("note: the scratch copy leaves out %zu entries that are no regular file or directory (links to "
                "directories, broken or looping links, pipes, devices: %s): a kernel that includes a file through one "
                "does not compile on the copy\n",
                left.size(), names.c_str());
  }
  std::fflush(stdout);

  // The mutants run in a worker process, which reports each outcome on a pipe as it is
  // known. A mutant of an index, a loop bound or a pointer can make lavapipe's compiled shader
  // access memory outside its buffers (robustBufferAccess covers descriptors, not buffer
  // device addresses) and take the process down; the parent then records that mutant as
  // killed (a test run would have crashed), restores its file and starts a new worker at the
  // next mutant. The parent itself never touches Vulkan, so forking it is safe.
  auto worker = [&](size_t first, int fd) -> int {
    FILE* report = fdopen(fd, "w");
    auto send = [&](const std::vector<std::string>& fields) {
      std::string line;
      for (const auto& f : fields) {
        std::string clean = f;
        for (char& c : clean)
          if (c == '\t' || c == '\n' || c == '\r') c = ' ';
        line += (line.empty() ? "" : "\t") + clean;
      }
      std::fprintf(report, "%s\n", line.c_str());
      std::fflush(report);
    };
    Context* ctx = &Context::shared({.device = o.device, .validation = o.validation, .robust_buffer_access = true});
    const DeviceInfo& d = ctx->info();
    send({"D", json{{"device", d.name}, {"driver_name", d.driver_name}, {"driver_info", d.driver_info},
                    {"driver_version", d.driver_version}, {"driver_id", d.driver_id},
                    {"api_version", d.api_version}}.dump()});
    Compiler compiler(scratch.library(), scratch.dir() / "spirv-cache", as_paths(o.include_dirs));
    SuiteOptions options;
    options.max_samples = o.max_samples;
    // --reference derived: the unmutated library's code is the reference.
    std::optional<Compiler> unmutated;
    if (derived_only) {
      unmutated.emplace(library, scratch.dir() / "spirv-cache-unmutated", as_paths(o.include_dirs));
      options.against = &*unmutated;
      options.against_rev = "the unmutated library";
      if (!options.max_samples) options.max_samples = kDerivedSamples;
    }
    // What kills: a failure, or (derived) values outside the unmutated code's sets.
    const auto fails = [&](const FunctionResult& r) {
      return !r.passed() || (derived_only && r.against.verdict == Verdict::fail);
    };
    auto runner = std::make_unique<SuiteRunner>(*ctx, compiler, options);
    auto renew_after_timeout = [&] {
      if (!ctx->poisoned()) return;
      runner.reset();
      ctx = &Context::renew_shared();
      runner = std::make_unique<SuiteRunner>(*ctx, compiler, options);
    };
    std::set<const FunctionUnderTest*> judging = needed;
    std::map<const FunctionUnderTest*, double> limit;
    std::map<const FunctionUnderTest*, std::vector<uint32_t>> optimized;
    for (const auto* f : selected) {
      if (!judging.count(f)) continue;
      runner->options().timeout_s = 0;
      FunctionResult r = runner->run(*f);
      ctx->take_validation_messages();
      if (derived_only && r.passed() && r.against.verdict != Verdict::pass) {
        r.verdict = Verdict::skipped;  // not judged by the unmutated code's sets: it cannot kill
        r.error = "the derived reference does not judge it: " + r.against.note;
      }
      if (fails(r)) {
        send({"B", f->name(), std::string(to_string(r.verdict)), failure_detail(r)});
        judging.erase(f);
        renew_after_timeout();
        continue;
      }
      limit[f] = std::max(2.0, 10 * r.wall_s);
      if (!f->scene)
        optimized[f] = optimized_for_comparison(compiler.compile(kernel_shader(*f)));
    }
    const bool tty = isatty(fileno(stderr));
    for (size_t i = first; i < chosen.size(); ++i) {
      const Mutant& m = chosen[i];
      Outcome out;
      const auto tm = Clock::now();
      if (tty) std::fprintf(stderr, "[%zu/%zu] %s\033[K\r", i + 1, chosen.size(), m.describe().c_str());
      send({"S", std::to_string(i)});  // started: the parent knows which mutant a crash belongs to
      std::vector<const FunctionUnderTest*> obs;
      for (const auto* f : observers[m.function])
        if (judging.count(f)) obs.push_back(f);
      write_text(scratch.library() / m.file, apply_mutant(original[m.file], m));
      try {
        // Compile every observer's kernel first: a mutant that does not compile is stillborn,
        // and one whose every kernel optimises to the original's is equivalent.
        bool same = !obs.empty();
        for (const auto* f : obs) {
          // A scene function's kernel_source stands for its includes; its code runs in its
          // own kernels, fragment ones among them, so the stand-in compiles in the fragment
          // stage, where derivatives exist. Only generated kernels can prove equivalence.
          ShaderSource kernel = kernel_shader(*f);
          if (f->scene) kernel.stage = Stage::fragment;
          const auto words = compiler.compile(kernel);
          same = same && !f->scene && optimized_for_comparison(words) == optimized[f];
        }
        if (obs.empty()) {
          out = {"unjudged", "", "no function under test that reaches it passes on the unmutated library", 0};
        } else if (same) {
          out = {"equivalent", "", "every observer's optimised SPIR-V equals the original's", 0};
        } else {
          out.outcome = "survived";
          for (const auto* f : obs) {
            runner->options().timeout_s = limit[f];
            FunctionResult r = runner->run(*f);
            for (const auto& msg : ctx->take_validation_messages()) {
              r.verdict = Verdict::error;
              r.error += "validation layer: " + msg + "\n";
            }
            renew_after_timeout();
            if (!fails(r)) continue;
            out.outcome = "killed";
            out.by = f->name();
            out.detail = r.passed() ? r.against.note + ": " + std::to_string(r.against.gpu.failed) + " of " +
                                          std::to_string(r.against.gpu.values) + " values outside its sets"
                                    : failure_detail(r);
            break;
          }
          if (out.outcome == "survived") {
            std::ostringstream dd;
            for (const auto* f : obs) dd << (dd.tellp() ? "; " : "") << f->name();
            out.detail = "observed by " + dd.str();
          }
        }
      } catch (const CompileError& e) {
        out = {"stillborn", "", first_line(e.what()), 0};
      }
      write_text(scratch.library() / m.file, original[m.file]);
      send({"M", std::to_string(i), out.outcome, out.by, out.detail, std::to_string(seconds_since(tm))});
    }
    if (tty) std::fprintf(stderr, "\033[K");
    send({"E"});
    std::fclose(report);
    return 0;
  };

  std::vector<Outcome> outcomes(chosen.size());
  std::vector<bool> done(chosen.size(), false);
  std::map<std::string, std::pair<std::string, std::string>> broken;  // function under test -> verdict, why
  json driver = json::object();
  size_t next = 0, crashes = 0;
  while (next < chosen.size() || driver.empty()) {
    int fds[2];
    if (pipe(fds) != 0) throw Error("mutate: pipe() failed");
    std::fflush(stdout);
    std::fflush(stderr);
    const pid_t pid = fork();
    if (pid < 0) throw Error("mutate: fork() failed");
    if (pid == 0) {
      scratch.in_forked_child();
      close(fds[0]);
      int rc = 2;
      try {
        rc = worker(next, fds[1]);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "shaderconf mutate: %s\n", e.what());
      }
      exit_process(rc);
    }
    close(fds[1]);
    FILE* in = fdopen(fds[0], "r");
    bool ended = false;
    long running = -1;
    char* line = nullptr;
    size_t cap = 0;
    for (ssize_t n; (n = getline(&line, &cap, in)) > 0;) {
      std::vector<std::string> f;
      std::istringstream ls(std::string(line, size_t(n) - (line[n - 1] == '\n')));
      for (std::string x; std::getline(ls, x, '\t');) f.push_back(x);
      if (f.empty()) continue;
      if (f[0] == "D") driver = json::parse(f.at(1));
      else if (f[0] == "B" && f.size() == 4) broken[f[1]] = {f[2], f[3]};
      else if (f[0] == "S") running = std::stol(f.at(1));
      else if (f[0] == "E") ended = true;
      else if (f[0] == "M" && f.size() == 6) {
        const size_t i = std::stoul(f[1]);
        outcomes[i] = {f[2], f[3], f[4], std::stod(f[5])};
        done[i] = true;
        running = -1;
        next = i + 1;
        if (outcomes[i].outcome == "survived") {
          if (const auto it = reviewed.find(chosen[i].key); it != reviewed.end())
            outcomes[i] = {"equivalent", "", "reviewed: " + it->second, outcomes[i].seconds};
          else
            std::printf("SURVIVED %s (%s)\n", chosen[i].describe().c_str(), outcomes[i].detail.c_str());
          std::fflush(stdout);
        }
      }
    }
    std::free(line);
    std::fclose(in);
    int status = 0;
    waitpid(pid, &status, 0);
    if (ended) break;
    if (running < 0) {
      // Died before it started a mutant (or between two): its set-up failed; no worker can do better.
      throw Error(std::string("mutate: the worker process ended before the mutants ran (") +
                  (WIFSIGNALED(status) ? "signal " + std::to_string(WTERMSIG(status)) : "exit " + std::to_string(WEXITSTATUS(status))) +
                  ")");
    }
    const size_t i = size_t(running);
    ++crashes;
    outcomes[i] = {"killed", "(crash)",
                   std::string("the process died running it (") +
                       (WIFSIGNALED(status) ? "signal " + std::to_string(WTERMSIG(status)) : "exit " + std::to_string(WEXITSTATUS(status))) +
                       "): a run of the suite on this library would crash",
                   0};
    done[i] = true;
    write_text(scratch.library() / chosen[i].file, original[chosen[i].file]);
    next = i + 1;
  }
  for (const auto& [name, why] : broken)
    std::printf("note: %s does not pass on the unmutated library (%s: %s): it judges no mutant\n", name.c_str(),
                why.first.c_str(), why.second.c_str());
  if (crashes) std::printf("note: %zu mutants crashed the worker process (counted as killed)\n", crashes);

  // Scores per function, per file and for the library.
  std::map<std::pair<std::string, std::string>, Tally> per_function;
  std::map<std::string, Tally> per_file;
  Tally total;
  for (size_t i = 0; i < chosen.size(); ++i) {
    per_function[{chosen[i].file, chosen[i].function}].add(outcomes[i].outcome);
    per_file[chosen[i].file].add(outcomes[i].outcome);
    total.add(outcomes[i].outcome);
  }
  const double wall = seconds_since(t0);
  // Why the library as a whole has no score, where it has none.
  const std::string total_why =
      !chosen.empty()           ? total.nothing_judged()
      : library_mutants == 0    ? "nothing judged: the library has no function body to mutate"
      : candidates.empty()      ? "nothing judged: no selected function under test reaches a mutant of the library"
                                : "nothing judged: no mutant chosen";
  const std::string total_score = total.score() ? total.score_text() : "undefined (" + total_why + ")";
  std::printf("\n%-22s %-26s %7s %6s %8s %10s %9s %8s %7s\n", "file", "function", "mutants", "killed", "survived",
              "equivalent", "stillborn", "unjudged", "score");
  for (const auto& [key, t] : per_function)
    std::printf("%-22s %-26s %7zu %6zu %8zu %10zu %9zu %8zu %7s\n", key.first.c_str(), key.second.c_str(), t.mutants,
                t.killed, t.survived, t.equivalent, t.stillborn, t.unjudged, t.score() ? t.score_text().c_str() : "-");
  std::printf("\nper file:\n");
  for (const auto& [file, t] : per_file)
    std::printf("  %-22s %5zu killed of %5zu judged: %s\n", file.c_str(), t.killed, t.killed + t.survived,
                t.score_text().c_str());
  if (!unobserved.empty()) {
    std::printf("\nnot observed by any function under test (no mutant run):\n");
    for (const auto& [fn, n] : unobserved) std::printf("  %s (%zu mutants)\n", fn.c_str(), n);
  }
  const std::string judged = total.score() ? std::to_string(total.killed) + " killed of " +
                                                   std::to_string(total.killed + total.survived) +
                                                   " non-equivalent mutants (" + total_score + ")"
                                             : total_score;
  std::printf("\nmutation score: %s; %zu equivalent, %zu stillborn, %zu unjudged; %.1f s, %.2f mutants/s\n",
              judged.c_str(), total.equivalent, total.stillborn, total.unjudged, wall,
              wall > 0 ? double(chosen.size()) / wall : 0.0);
  // The functions under test that judged nothing, with their files.
  std::map<std::string, const FunctionUnderTest*> by_name;
  for (const auto* f : selected) by_name[f->name()] = f;
  json not_judging = json::array();
  for (const auto& [name, why] : broken)
    not_judging.push_back({{"function", name}, {"file", by_name.count(name) ? by_name[name]->file : ""},
                           {"verdict", why.first}, {"why", why.second}});

  if (!o.output.empty()) {
    json mutants = json::array(), functions = json::array(), file_scores = json::object();
    for (size_t i = 0; i < chosen.size(); ++i) {
      const Mutant& m = chosen[i];
      mutants.push_back({{"key", m.key}, {"file", m.file}, {"line", m.line}, {"function", m.function}, {"op", m.op},
                         {"before", m.before}, {"after", m.after}, {"outcome", outcomes[i].outcome},
                         {"by", outcomes[i].by}, {"detail", outcomes[i].detail}, {"seconds", outcomes[i].seconds}});
    }
    for (const auto& [key, t] : per_function) {
      json j = t.to_json();
      j["file"] = key.first;
      j["function"] = key.second;
      functions.push_back(j);
    }
    for (const auto& [file, t] : per_file) file_scores[file] = t.to_json();
    json summary = total.to_json();
    if (!total.score()) summary["nothing_judged"] = total_why;
    json un = json::object();
    for (const auto& [fn, n] : unobserved) un[fn] = n;
    const GitInfo git = git_info(library);
    // Version 2: a score is null where nothing was judged (with "nothing_judged", why), the
    // outcome "unjudged", and not_judging's entries are objects with the verdict and why.
    json doc = {{"format", "shaderconf-mutation"},
                {"version", 2},
                {"created", iso_time_now()},
                {"library_root", library.string()},
                {"driver", driver},
                {"git", {{"commit", git.commit}, {"branch", git.branch}, {"dirty", git.dirty}}},
                {"selection",
                 {{"filter", o.filter}, {"seed", o.seed}, {"max", o.max}, {"shard", o.shard.empty() ? "1/1" : o.shard},
                  {"max_samples", o.max_samples}, {"reference", o.reference}, {"candidates", candidates.size()}}},
                {"summary", summary},
                {"wall_s", wall},
                {"functions", functions},
                {"files", file_scores},
                {"unobserved", un},
                {"not_judging", not_judging},
                {"mutants", mutants}};
    make_utf8(doc);  // paths, the branch and compile errors are the user's bytes (schema.h, utf8_text)
    write_file_atomically(o.output, doc.dump(2) + "\n");
    std::printf("results: %s\n", o.output.c_str());
  }
  if (!o.junit.empty()) {
    std::vector<JUnitCase> cases;
    for (size_t i = 0; i < chosen.size(); ++i) {
      const Outcome& r = outcomes[i];
      const std::string outcome = r.outcome == "killed" ? "pass" : r.outcome == "survived" ? "fail" : "skipped";
      cases.push_back({junit_classname(chosen[i].file), chosen[i].key, r.seconds, outcome,
                       r.outcome + ": " + chosen[i].describe() + (r.detail.empty() ? "" : " (" + r.detail + ")"),
                       r.outcome == "survived" ? "the judges let this wrong change through: " + r.detail : "",
                       chosen[i].file, chosen[i].line});
    }
    // What judged nothing is an error of the run, not a pass: each function under test that
    // fails on the unmutated library, and a library of which no mutant was judged.
    for (const auto& [name, why] : broken) {
      const std::string file = by_name.count(name) ? by_name[name]->file : "";
      cases.push_back({junit_classname(file), name, 0, "not-judged",
                       name + " does not pass on the unmutated library (" + why.first + "): it judges no mutant",
                       why.second, file, 0});
    }
    if (!total.score())
      cases.push_back({"shaderconf.mutate", "mutation score", 0, "not-judged", "the mutation score is undefined: " + total_why,
                       total_why, "", 0});
    write_file_atomically(o.junit, junit_xml("shaderconf mutate", cases, iso_time_now()));
    std::printf("junit: %s\n", o.junit.c_str());
  }
  if (o.min_score < 0) return 0;
  // A floor is met only by what was judged: a function under test that judged nothing fails it
  // (its mutants' score would otherwise stand on the other functions alone), and so does a
  // library of which nothing was judged (0 of 0 is no score).
  int rc = 0;
  if (!broken.empty()) {
    std::string names;
    for (const auto& [name, why] : broken) names += (names.empty() ? "" : ", ") + name + " (" + why.first + ")";
    std::printf("the floor of %.1f%% is not met: functions under test that do not pass on the unmutated library judge no "
                "mutant: %s\n",
                o.min_score, names.c_str());
    rc = 1;
  }
  if (!total.score()) {
    std::printf("the floor of %.1f%% is not met: the mutation score is undefined (%s)\n", o.min_score, total_why.c_str());
    rc = 1;
  } else if (*total.score() * 100 < o.min_score) {
    std::printf("mutation score %.1f%% is below the floor of %.1f%%\n", 100 * *total.score(), o.min_score);
    rc = 1;
  }
  return rc;
}

}  // namespace

Command add_mutate_command(CLI::App& app) {
  auto o = std::make_shared<MutateOptions>();
  o->filter = "*";
  auto* cmd = app.add_subcommand("mutate", "small wrong changes of every function body, each judged by the suite: its mutation score");
  cmd->add_option("--library-root", o->library_root, "the library to mutate (default: as `run`)")->check(non_empty());
  add_include_dir_option(cmd, o->include_dirs);
  cmd->add_option("--filter", o->filter, "only the mutants these functions under test observe (globs, as `run`)")
      ->check(non_empty());
  cmd->add_option("--seed", o->seed, "seed of the sample that --max draws (default 1)");
  cmd->add_option("--max", o->max, "at most N mutants, drawn at random with the seed (default: all)")
      ->check(positive_count(uint64_t(std::numeric_limits<int64_t>::max())));
  cmd->add_option("--shard", o->shard, "K/N: the K-th of N interleaved parts of the mutants (a CI matrix)")
      ->check(CLI::Validator(
          [](std::string& s) {
            return parse_shard(s) ? std::string() : "'" + s + "' is not K/N with whole numbers 1 <= K <= N";
          },
          "K/N", "SHARD"));
  cmd->add_option("--max-samples", o->max_samples, "judge N samples of each domain, spread evenly over it")
      ->check(positive_count(uint64_t(std::numeric_limits<int64_t>::max())));
  cmd->add_option("--output,-o", o->output, "results file (JSON, format shaderconf-mutation)")->check(writable_output());
  cmd->add_option("--junit", o->junit, "JUnit XML: one testcase per mutant (a survivor fails)")->check(writable_output());
  cmd->add_option("--equivalent", o->equivalent,
                  "reviewed equivalent mutants (default: golden/mutants/equivalent.json for this checkout's glsl/)")
      ->check(non_empty());
  cmd->add_option("--min-score", o->min_score,
                  "exit 1 when the score (percent) is below this floor, or undefined (nothing judged)")
      ->check(CLI::Validator(
          [](std::string& s) {
            // Plain decimals only: CLI::Range lets "nan" through (no comparison with it fails).
            const std::string why = "'" + s + "' is not a percentage from 0 to 100";
            if (s.empty() || s.find_first_not_of("0123456789.eE+-") != std::string::npos) return why;
            char* end = nullptr;
            const double v = std::strtod(s.c_str(), &end);
            return *end || !std::isfinite(v) || v < 0 || v > 100 ? why : std::string();
          },
          "PERCENT", "PERCENT"));
  cmd->add_option("--device", o->device, "Vulkan device: name substring or index (as `run`)")->check(non_empty());
  cmd->add_option("--reference", o->reference,
                  "what kills a mutant: 'port' (the ports' judges and the derived reference, default) or 'derived' "
                  "(the sets derived from the unmutated code alone: the power of a tree with no ports)")
      ->check(CLI::IsMember({"port", "derived"}));
  cmd->add_flag("--no-validation", [o](int64_t) { o->validation = false; }, "do not load the validation layer");
  return {cmd, [o]() -> int { return run_mutate(*o); }};
}

}  // namespace sc::tool
