#include "harness/mutate/campaign.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <charconv>
#include <cstdio>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include "harness/compile/compiler.h"
#include "harness/core/error.h"
#include "harness/mutate/judging.h"
#include "harness/mutate/scratch.h"
#include "harness/registry/placement.h"
#include "harness/registry/registry.h"
#include "harness/vulkan/context.h"

namespace sc {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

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

std::string first_line(const std::string& s) { return s.substr(0, s.find('\n')); }

std::string status_text(int status) {
  return WIFSIGNALED(status) ? "signal " + std::to_string(WTERMSIG(status)) : "exit " + std::to_string(WEXITSTATUS(status));
}

// The library's mutants and who observes them, chosen for this shard and --max.
struct Selection {
  std::map<std::string, std::string> original;  // file -> text
  std::vector<const FunctionUnderTest*> selected;
  std::map<std::string, std::vector<const FunctionUnderTest*>> observers;  // library function -> tests
  std::set<const FunctionUnderTest*> needed;
};

// --reference derived: the generated kernels' declarations without their ports (a scene's
// kernels are not derived). Kept for the process: the observers point at them.
std::vector<const FunctionUnderTest*> portless(const std::vector<const FunctionUnderTest*>& selected) {
  static std::vector<FunctionUnderTest> kept;
  kept.clear();
  kept.reserve(selected.size());
  for (const auto* f : selected) {
    if (!f->generated()) continue;
    FunctionUnderTest g = *f;
    GeneratedKernel& k = *g.generated();
    k.judge = k.strict = nullptr;
    k.prepare = k.prepare_strict = nullptr;
    k.values = nullptr;
    kept.push_back(std::move(g));
  }
  std::vector<const FunctionUnderTest*> out;
  for (const auto& g : kept) out.push_back(&g);
  return out;
}

Selection select(const CampaignOptions& o, const fs::path& library, CampaignResult& r) {
  Selection s;
  std::vector<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(library))
    if (e.is_regular_file() && e.path().extension() == ".glsl")
      files.push_back(e.path().lexically_relative(library).generic_string());
  std::sort(files.begin(), files.end());
  std::vector<GlslFunction> defined;
  std::vector<Mutant> all;
  for (const auto& f : files) {
    s.original[f] = read_text(library / f);
    for (auto& fn : glsl_functions(glsl_tokens(s.original[f]), f)) defined.push_back(std::move(fn));
    for (auto& m : mutants_of(s.original[f], f)) all.push_back(std::move(m));
  }
  const CallGraph graph = call_graph(defined);
  r.library_mutants = all.size();
  // A function under test observes every library function its kernel reaches (its own, what
  // its `call` and preamble name, and what those call).
  s.selected = Registry::global().match(o.filter, Compiler(library, "off", o.include_dirs));
  if (s.selected.empty()) throw Error("no function under test matches '" + o.filter + "'");
  if (o.derived_only) {
    s.selected = portless(s.selected);
    if (s.selected.empty()) throw Error("no generated kernel matches '" + o.filter + "': --reference derived judges no scene");
  }
  for (const auto* f : s.selected)
    for (const auto& g : graph.reachable(f->kernel_roots())) s.observers[g].push_back(f);
  std::vector<Mutant> candidates;
  for (auto& m : all) {
    if (s.observers.count(m.function)) candidates.push_back(std::move(m));
    else if (o.filter == "*") ++r.unobserved[m.file + " " + m.function];
  }
  r.candidates = candidates.size();
  for (size_t i = 0; i < candidates.size(); ++i)
    if (i % o.shard_n == o.shard_k) r.chosen.push_back(candidates[i]);
  if (o.max && r.chosen.size() > o.max) {
    std::mt19937_64 rng(o.seed);
    std::shuffle(r.chosen.begin(), r.chosen.end(), rng);
    r.chosen.resize(o.max);
    std::stable_sort(r.chosen.begin(), r.chosen.end(), [&](const Mutant& a, const Mutant& b) {
      return a.file != b.file ? a.file < b.file : a.offset < b.offset;
    });
  }
  for (const auto& m : r.chosen)
    for (const auto* f : s.observers[m.function]) s.needed.insert(f);
  return s;
}

// One line of the worker's report: tab-separated fields, tabs and newlines in them blanked.
void send(FILE* report, const std::vector<std::string>& fields) {
  std::string line;
  for (const auto& f : fields) {
    std::string clean = f;
    for (char& c : clean)
      if (c == '\t' || c == '\n' || c == '\r') c = ' ';
    line += (line.empty() ? "" : "\t") + clean;
  }
  std::fprintf(report, "%s\n", line.c_str());
  std::fflush(report);
}

// The worker process: the mutants from `first` on, each outcome reported on `fd` as it is known.
int worker(const CampaignOptions& o, const CampaignEvents& events, const ScratchLibrary& scratch, const Selection& s,
           const std::vector<Mutant>& chosen, size_t first, int fd) {
  FILE* report = fdopen(fd, "w");
  Compiler compiler(scratch.library(), scratch.dir() / "spirv-cache", o.include_dirs);
  std::optional<Compiler> unmutated;
  if (o.derived_only) unmutated.emplace(o.library_root, scratch.dir() / "spirv-cache-unmutated", o.include_dirs);
  MutantJudge judge(compiler, o, unmutated ? &*unmutated : nullptr);
  const DeviceInfo& d = judge.device();
  send(report, {"D", json{{"device", d.name}, {"driver_name", d.driver_name}, {"driver_info", d.driver_info},
                          {"driver_version", d.driver_version}, {"driver_id", d.driver_id}, {"api_version", d.api_version}}
                         .dump()});
  for (const auto* f : s.selected)
    if (s.needed.count(f))
      if (const auto why = judge.admit(f)) send(report, {"B", f->name(), why->first, why->second});
  for (size_t i = first; i < chosen.size(); ++i) {
    const Mutant& m = chosen[i];
    const auto tm = Clock::now();
    if (events.started) events.started(i, m);
    send(report, {"S", std::to_string(i)});  // started: the parent knows which mutant a crash belongs to
    std::vector<const FunctionUnderTest*> obs;
    for (const auto* f : s.observers.at(m.function))
      if (judge.judges(f)) obs.push_back(f);
    Outcome out;
    try {
      out = judge.judge(obs, [&] { write_text(scratch.library() / m.file, apply_mutant(s.original.at(m.file), m)); });
    } catch (const CompileError& e) {
      out = {"stillborn", "", first_line(e.what()), 0};
    }
    write_text(scratch.library() / m.file, s.original.at(m.file));
    send(report, {"M", std::to_string(i), out.outcome, out.by, out.detail, std::to_string(seconds_since(tm))});
  }
  send(report, {"E"});
  std::fclose(report);
  return 0;
}

}  // namespace

CampaignResult run_campaign(const CampaignOptions& o, const CampaignEvents& events) {
  const auto t0 = Clock::now();
  if (o.shard_n == 0 || o.shard_k >= o.shard_n) throw Error("mutate: a shard K/N needs 1 <= K <= N");
  const Compiler pristine(o.library_root, {}, o.include_dirs);  // resolves the root as `run` does
  CampaignResult r;
  r.library = pristine.library_root();
  CampaignOptions opt = o;
  opt.library_root = r.library;
  if (const fs::path committed = o.checkout / "golden/mutants/equivalent.json";
      opt.equivalent.empty() && !o.checkout.empty() && fs::exists(committed) &&
      fs::weakly_canonical(r.library) == fs::weakly_canonical(o.checkout / "glsl"))
    opt.equivalent = committed;
  const auto reviewed = read_equivalent(opt.equivalent);
  auto note = [&](const std::string& line) {
    if (events.note) events.note(line);
  };
  // The copies of runs that ended without removing theirs and whose janitor went with them (a
  // container killed whole) go first, as results' temporary files of dead writers do.
  std::error_code tmp_ec;
  if (const fs::path tmp = fs::temp_directory_path(tmp_ec); !tmp_ec)
    for (const auto& d : remove_stale_scratch(tmp))
      note("removed " + d.string() + ", the scratch copy of a mutate run that no longer runs");
  const ScratchLibrary scratch(r.library, pristine.library_config());
  const Selection s = select(opt, scratch.library(), r);
  if (events.selected) events.selected(r, s.needed.size());
  if (const auto& left = scratch.skipped(); !left.empty()) {
    std::string names;
    for (size_t i = 0; i < left.size() && i < 5; ++i) names += (i ? ", " : "") + left[i];
    if (left.size() > 5) names += ", ...";
    note("the scratch copy leaves out " + std::to_string(left.size()) +
         " entries that are no regular file or directory (links to directories, broken or looping links, pipes, "
         "devices: " + names + "): a kernel that includes a file through one does not compile on the copy");
  }

  // The mutants run in a worker process, which reports each outcome on a pipe as it is
  // known. A mutant of an index, a loop bound or a pointer can make lavapipe's compiled shader
  // access memory outside its buffers (robustBufferAccess covers descriptors, not buffer
  // device addresses) and take the process down; the parent then records that mutant as
  // killed (a test run would have crashed), restores its file and starts a new worker at the
  // next mutant. The parent itself never touches Vulkan, so forking it is safe.
  // A child forked from a process that holds a device inherits it, and Vulkan objects do not
  // survive fork(): its every run fails, and every mutant would read as unjudged rather than
  // the campaign as impossible (a test binary that made a device in an earlier test did).
  if (Context::shared_exists())
    throw Error("mutate: this process already holds a Vulkan device, which a forked worker cannot use: run the "
                "campaign from a process that has made none");
  r.outcomes.resize(r.chosen.size());
  std::map<std::string, std::pair<std::string, std::string>> broken;  // function under test -> verdict, why
  size_t next = 0;
  while (next < r.chosen.size() || r.driver.empty()) {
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
        rc = worker(opt, events, scratch, s, r.chosen, next, fds[1]);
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
      if (f[0] == "D") r.driver = json::parse(f.at(1));
      else if (f[0] == "B" && f.size() == 4) broken[f[1]] = {f[2], f[3]};
      else if (f[0] == "S") running = std::stol(f.at(1));
      else if (f[0] == "E") ended = true;
      else if (f[0] == "M" && f.size() == 6) {
        const size_t i = std::stoul(f[1]);
        r.outcomes[i] = {f[2], f[3], f[4], std::stod(f[5])};
        running = -1;
        next = i + 1;
        if (r.outcomes[i].outcome != "survived") continue;
        if (const auto it = reviewed.find(r.chosen[i].key); it != reviewed.end())
          r.outcomes[i] = {"equivalent", "", "reviewed: " + it->second, r.outcomes[i].seconds};
        else if (events.survived)
          events.survived(r.chosen[i], r.outcomes[i]);
      }
    }
    std::free(line);
    std::fclose(in);
    int status = 0;
    waitpid(pid, &status, 0);
    if (ended) break;
    // Died before it started a mutant (or between two): its set-up failed; no worker can do better.
    if (running < 0)
      throw Error("mutate: the worker process ended before the mutants ran (" + status_text(status) + ")");
    const size_t i = size_t(running);
    ++r.crashes;
    r.outcomes[i] = {"killed", "(crash)",
                     "the process died running it (" + status_text(status) + "): a run of the suite on this library would crash",
                     0};
    write_text(scratch.library() / r.chosen[i].file, s.original.at(r.chosen[i].file));
    next = i + 1;
  }
  std::map<std::string, const FunctionUnderTest*> by_name;
  for (const auto* f : s.selected) by_name[f->name()] = f;
  for (const auto& [name, why] : broken)
    r.not_judging.push_back({name, by_name.count(name) ? placed_file(*by_name[name], pristine) : "", why.first, why.second});
  r.wall_s = seconds_since(t0);
  return r;
}

std::optional<std::pair<size_t, size_t>> parse_shard(const std::string& s) {
  const size_t slash = s.find('/');
  if (slash == std::string::npos) return std::nullopt;
  // Digits only: a stream would read "-4" as 2^64 - 4.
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

std::map<std::string, std::string> read_equivalent(const fs::path& p) {
  std::map<std::string, std::string> out;
  if (p.empty()) return out;
  std::error_code ec;
  if (fs::is_directory(p, ec)) throw Error("cannot read " + p.string() + ": it is a directory");
  json doc;
  try {
    doc = json::parse(read_text(p));
  } catch (const json::exception& e) {
    throw Error(p.string() + " is not JSON: " + e.what());
  }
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

}  // namespace sc
