#include "harness/report/affected.h"

#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <sstream>
#include <utility>

#include "harness/core/error.h"
#include "harness/registry/placement.h"
#include "harness/core/warnings.h"

namespace sc {

namespace fs = std::filesystem;

namespace {

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Runs git in `dir`; stdout, and the exit status in *rc.
// A git command started (through a shell), its output read by git_output. `nice`: at the
// lowest priority (coreutils' nice, which every system with a shell has).
FILE* start_git(const fs::path& dir, const std::string& args, bool nice = false) {
  const std::string cmd =
      std::string(nice ? "exec nice -n 19 " : "") + "git -C " + shell_quote(dir.string()) + " " + args + " 2>/dev/null";
  // "e": the pipe is not inherited by the git processes started after this one.
  return popen(cmd.c_str(), "re");
}

// Its whole output, and its exit status in *rc (-1 where it could not start or died).
std::string git_output(FILE* p, int* rc) {
  if (!p) {
    *rc = -1;
    return {};
  }
  std::string out;
  char buf[4096];
  for (size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  const int status = pclose(p);
  *rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

std::string git(const fs::path& dir, const std::string& args, int* rc) { return git_output(start_git(dir, args), rc); }

std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);)
    if (!l.empty()) out.push_back(l);
  return out;
}

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return s;
}

bool starts_with(const std::string& s, const std::string& p) { return s.compare(0, p.size(), p) == 0; }

std::string stem_of(const std::string& path) { return fs::path(path).stem().string(); }

// ctest regexes: escape what is not a word character.
std::string regex_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (!std::isalnum((unsigned char)c) && c != '_') out += '\\';
    out += c;
  }
  return out;
}

}  // namespace

std::vector<KernelIncludes> include_graph(const Compiler& compiler, const std::vector<const FunctionUnderTest*>& functions) {
  std::vector<KernelIncludes> out;
  for (const auto* f : functions) {
    // The placement the runner judges (the file the library defines it in, that file's
    // prerequisites). A function the library lacks has no file there and includes nothing:
    // a change can only affect it by defining it, which the graph of the changed tree shows.
    const Placement p = place(*f, compiler);
    if (p.kind != Placement::judged) {
      out.push_back({f->name(), {}, {}});
      continue;
    }
    out.push_back({f->name(), p.f.file, compiler.includes_of(kernel_source(p.f))});
  }
  return out;
}

ChangedPath classify_repo_path(const std::string& p, const std::string& library_prefix) {
  if (!library_prefix.empty() && starts_with(p, library_prefix + "/"))
    return {ChangedPath::library, p.substr(library_prefix.size() + 1), {}};
  if (library_prefix.empty() && fs::path(p).extension() == ".glsl") return {ChangedPath::library, p, {}};
  const fs::path path(p);
  const std::string dir = path.parent_path().string(), name = path.filename().string();
  if (name == "CMakeLists.txt") return {ChangedPath::harness, p, {}};
  // Companions of a library file, by its stem: its port (reference/common/brdf.h mirrors
  // common/brdf.glsl), its suite file (suite/brdf.cpp) and its test (tests/test_brdf.cpp).
  // Everything else of reference/ (the numerics, texture sampling), the suite's scenes and the
  // golden-image code judge more than one file: the harness.
  if (dir == "reference/common" || dir == "reference/rt" || dir == "suite" || dir == "tests") {
    std::string stem = path.stem().string();
    const bool test = dir == "tests" && starts_with(stem, "test_");
    if (test) stem = stem.substr(5);
    if (dir == "tests" && !test) {
      // gpu_test.* and main.cpp run every library test; other files there are not kernels.
      if (starts_with(name, "gpu_test.") || name == "main.cpp") return {ChangedPath::harness, p, {}};
      return {ChangedPath::other, p, {}};
    }
    return {ChangedPath::companion, p, stem};
  }
  if (starts_with(p, "harness/") || starts_with(p, "reference/") || starts_with(p, "suite/") || starts_with(p, "imaging/") ||
      starts_with(p, "tools/generators/") || starts_with(p, "cmake/"))
    return {ChangedPath::harness, p, {}};
  return {ChangedPath::other, p, {}};
}

Affected affected_by(const std::vector<KernelIncludes>& graph, const std::vector<ChangedPath>& changed) {
  std::set<std::string> hit;
  Affected a;
  auto in_graph = [&](const std::string& name) {
    for (const auto& k : graph)
      if (std::find(k.includes.begin(), k.includes.end(), name) != k.includes.end()) return true;
    return false;
  };
  for (const auto& given : changed) {
    ChangedPath c = given;
    // A file of an include directory is in the graph by its absolute path.
    if (!c.absolute.empty() && !(c.kind == ChangedPath::library && in_graph(c.path)) && in_graph(c.absolute))
      c = {ChangedPath::library, c.absolute, {}, c.absolute};
    std::vector<std::string> ids;
    switch (c.kind) {
      case ChangedPath::library:
        for (const auto& k : graph)
          if (std::find(k.includes.begin(), k.includes.end(), c.path) != k.includes.end()) ids.push_back(k.id);
        break;
      case ChangedPath::companion: {
        // A companion without a library file of its stem (reference/numerics/interval.h) belongs to
        // the harness: every function's judgement may rest on it.
        bool any_file = false;
        for (const auto& k : graph)
          if (stem_of(k.file) == c.stem) {
            any_file = true;
            ids.push_back(k.id);
          }
        if (!any_file && !starts_with(c.path, "tests/")) {
          a.all = true;
          for (const auto& k : graph) ids.push_back(k.id);
          a.reasons.push_back(c.path + ": shared by the judge of every function: all");
          for (const auto& id : ids) hit.insert(id);
          continue;
        }
        break;
      }
      case ChangedPath::harness:
        a.all = true;
        for (const auto& k : graph) ids.push_back(k.id);
        a.reasons.push_back(c.path + ": part of the harness, which judges every function: all");
        for (const auto& id : ids) hit.insert(id);
        continue;
      case ChangedPath::other:
        a.reasons.push_back(c.path + ": in no kernel");
        continue;
    }
    std::string why = c.path + ": ";
    if (ids.empty()) why += "included by no kernel";
    for (size_t i = 0; i < ids.size(); ++i) why += (i ? " " : "") + ids[i];
    a.reasons.push_back(why);
    for (const auto& id : ids) hit.insert(id);
  }
  for (const auto& k : graph) {
    if (!hit.count(k.id)) continue;
    a.ids.push_back(k.id);
    if (k.file.empty()) continue;  // hit as the harness's, defined nowhere: no file, no label
    if (std::find(a.files.begin(), a.files.end(), k.file) == a.files.end()) a.files.push_back(k.file);
    const std::string label = stem_of(k.file);
    if (std::find(a.labels.begin(), a.labels.end(), label) == a.labels.end()) a.labels.push_back(label);
  }
  return a;
}

std::string Affected::filter() const {
  std::string s;
  for (const auto& id : ids) s += (s.empty() ? "" : ",") + id;
  return s;
}

SC_GCC12_FALSE_POSITIVES_BEGIN
std::string Affected::ctest_regex() const {
  if (ids.empty()) return {};
  // Registry tests are <Suite>.<id>; property tests of a function start with its name and an
  // underscore (BrdfProperty.D_GGX_integrates_to_one_over_the_hemisphere).
  std::string s = "\\.(";
  for (size_t i = 0; i < ids.size(); ++i) s += (i ? "|" : "") + regex_escape(ids[i]);
  return s + ")(_|$)";
}
SC_GCC12_FALSE_POSITIVES_END

SC_GCC12_FALSE_POSITIVES_BEGIN
std::string Affected::label_regex() const {
  if (labels.empty()) return {};
  std::string s = "^(";
  for (size_t i = 0; i < labels.size(); ++i) s += (i ? "|" : "") + regex_escape(labels[i]);
  return s + ")$";
}
SC_GCC12_FALSE_POSITIVES_END

namespace {

// The repository top and the library root relative to it ("glsl"; "" when the library root is
// the top itself).
std::pair<fs::path, std::string> repo_of(const fs::path& library_root) {
  int rc = 0;
  const std::string top = trim(git(library_root, "rev-parse --show-toplevel", &rc));
  if (rc != 0 || top.empty())
    throw Error("the library root " + library_root.string() + " is not in a git checkout: cannot tell what changed");
  const fs::path rel = fs::relative(fs::weakly_canonical(library_root), fs::weakly_canonical(top));
  return {fs::path(top), rel == "." ? std::string() : rel.generic_string()};
}

}  // namespace

RevisionTree::RevisionTree(const std::string& rev, const fs::path& library_root) : rev_(rev) {
  const auto [top, prefix] = repo_of(library_root);
  int rc = 0;
  git(top, "rev-parse --verify --quiet " + shell_quote(rev + "^{commit}"), &rc);
  if (rc != 0) throw Error("git does not know the revision '" + rev + "' in " + top.string());
  commit_ = trim(git(top, "merge-base " + shell_quote(rev) + " HEAD", &rc));
  if (rc != 0 || commit_.empty())
    throw Error("'" + rev + "' and HEAD have no common ancestor in " + top.string() +
                " (a shallow clone? fetch the history, e.g. actions/checkout's fetch-depth: 0)");
  std::string tmpl = (fs::temp_directory_path() / "shaderconf-rev-XXXXXX").string();
  if (!mkdtemp(tmpl.data())) throw Error("cannot make a directory for " + rev + "'s tree in " + fs::temp_directory_path().string());
  dir_ = tmpl;
  const std::string cmd = "git -C " + shell_quote(top.string()) + " archive --format=tar " + shell_quote(commit_) +
                          " | tar -x -C " + shell_quote(dir_.string()) + " 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    std::error_code ec;
    fs::remove_all(dir_, ec);
    throw Error("cannot extract " + rev + " (" + commit_ + ") with git archive into " + dir_.string());
  }
  library_root_ = prefix.empty() ? dir_ : dir_ / prefix;
}

RevisionTree::~RevisionTree() {
  std::error_code ec;
  if (!dir_.empty()) fs::remove_all(dir_, ec);
}

std::vector<ChangedPath> changed_since(const std::string& rev, const fs::path& library_root, bool committed_only) {
  const auto [top, prefix] = repo_of(library_root);
  int rc = 0;
  git(top, "rev-parse --verify --quiet " + shell_quote(rev + "^{commit}"), &rc);
  if (rc != 0) throw Error("git does not know the revision '" + rev + "' in " + top.string());
  // What changed on this branch: against the merge-base of REV and HEAD, as a pull request's
  // diff is (`git diff REV...`), not against REV itself. A branch behind main diffed against
  // main picked up main's own changes since the branch point, reverted (issue 28).
  const std::string base = trim(git(top, "merge-base " + shell_quote(rev) + " HEAD", &rc));
  if (rc != 0 || base.empty())
    throw Error("'" + rev + "' and HEAD have no common ancestor in " + top.string() +
                " (a shallow clone? fetch the history, e.g. actions/checkout's fetch-depth: 0)");
  std::set<std::string> paths;
  const std::string against = committed_only ? shell_quote(base) + " HEAD" : shell_quote(base);
  for (const auto& l : lines_of(git(top, "diff --name-only --no-renames " + against + " --", &rc)))
    paths.insert(l);
  if (rc != 0) throw Error("git diff " + base + " (the merge-base of " + rev + " and HEAD) failed in " + top.string());
  if (!committed_only)
    for (const auto& l : lines_of(git(top, "ls-files --others --exclude-standard", &rc))) paths.insert(l);
  std::vector<ChangedPath> out;
  for (const auto& p : paths) {
    out.push_back(classify_repo_path(p, prefix));
    out.back().absolute = (top / p).lexically_normal().generic_string();
  }
  return out;
}

std::vector<ChangedPath> classify_paths(const std::vector<std::string>& paths, const fs::path& library_root) {
  std::vector<ChangedPath> out;
  const fs::path root = fs::weakly_canonical(library_root);
  std::pair<fs::path, std::string> repo;
  bool have_repo = false;
  try {
    repo = repo_of(library_root);
    have_repo = true;
  } catch (const Error&) {
  }
  for (const auto& p : paths) {
    if (fs::path(p).is_relative() && fs::exists(root / p)) {
      out.push_back({ChangedPath::library, fs::path(p).lexically_normal().generic_string(), {}});
      continue;
    }
    const fs::path abs = fs::weakly_canonical(fs::absolute(p));
    const std::string in_lib = fs::relative(abs, root).generic_string();
    if (!in_lib.empty() && !starts_with(in_lib, "..")) {
      out.push_back({ChangedPath::library, in_lib, {}});
      continue;
    }
    if (have_repo) {
      const std::string in_repo = fs::relative(abs, fs::weakly_canonical(repo.first)).generic_string();
      if (!in_repo.empty() && !starts_with(in_repo, "..")) {
        out.push_back(classify_repo_path(in_repo, repo.second));
        out.back().absolute = abs.generic_string();
        continue;
      }
    }
    // Neither here nor in the repository: a file of an include directory (by its absolute
    // path), or a deleted library file, named relative to the root.
    out.push_back({ChangedPath::library, fs::path(p).lexically_normal().generic_string(), {}, abs.generic_string()});
  }
  return out;
}

GitInfoAhead::GitInfoAhead(const fs::path& dir) {
  // A tree copied to another machine (the device tool's) may carry no repository, or a stale
  // one: tools/device-pack records the commit the binaries were built from, and device-run
  // hands it over as "COMMIT BRANCH DIRTY(0/1)".
  if (const char* src = std::getenv("SHADERCONF_SOURCE_GIT"); src && *src) {
    GitInfo g;
    std::istringstream in(src);
    int dirty = 0;
    in >> g.commit >> g.branch >> dirty;
    g.dirty = dirty != 0;
    done_ = g;
    return;
  }
  // Commit and branch from one process: rev-parse prints one line per argument, in order.
  // Both started at once; neither waits for the other.
  ids_ = start_git(dir, "rev-parse HEAD --abbrev-ref HEAD", true);
  status_ = start_git(dir, "status --porcelain --untracked-files=no", true);
}

GitInfoAhead::~GitInfoAhead() { get(); }  // never a process left unwaited for

GitInfo GitInfoAhead::get() {
  if (done_) return *done_;
  int rc = 0, status_rc = 0;
  std::istringstream ids(git_output(std::exchange(ids_, nullptr), &rc));
  const std::string status = git_output(std::exchange(status_, nullptr), &status_rc);
  GitInfo g;
  if (rc == 0 && std::getline(ids, g.commit)) {
    g.commit = trim(g.commit);
    if (!std::getline(ids, g.branch)) g.branch.clear();
    g.branch = trim(g.branch);
    g.dirty = !trim(status).empty();
  } else {
    g = {};  // not a git checkout
  }
  done_ = g;
  return g;
}

GitInfo git_info(const fs::path& dir) { return GitInfoAhead(dir).get(); }

}  // namespace sc
