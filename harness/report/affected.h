// Which functions under test a change can affect, from the include graph the compiler sees
// (Compiler::includes_of on each function's generated kernel), and the git facts of a run.
//
// A changed path is one of:
//   - a library file (under the library root, or any file the kernels include from an
//     include directory): every function whose kernel includes it, directly or not, is
//     affected;
//   - the C++ side of one library file, by its stem: reference/<stem>.h, suite/<stem>.cpp,
//     tests/test_<stem>.cpp affect the functions of <dir>/<stem>.glsl;
//   - the harness (harness/, the rest of reference/ and suite/, tests/gpu_test.*,
//     tests/main.cpp, a CMakeLists.txt): it judges every function, so all are affected;
//   - anything else (docs, tools/, golden/, other tests): affects no kernel.
#pragma once

#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "harness/compile/compiler.h"
#include "harness/registry/registry.h"

namespace sc {

struct KernelIncludes {
  std::string id, file;               // the function under test and its library file
  std::vector<std::string> includes;  // library-relative, its own file among them
};

std::vector<KernelIncludes> include_graph(const Compiler& compiler, const std::vector<const FunctionUnderTest*>& functions);

// A changed path, already classified: library-relative for library files, repository-relative
// otherwise.
struct ChangedPath {
  enum Kind { library, companion, harness, other } kind = other;
  std::string path;
  std::string stem;  // companion: the library file stem it belongs to
  // The absolute path where known: a file of an include directory outside the library root
  // is in the include graph by its absolute path.
  std::string absolute;
};
ChangedPath classify_repo_path(const std::string& repo_relative, const std::string& library_prefix);

struct Affected {
  std::vector<std::string> ids;     // in registry order
  std::vector<std::string> files;   // their library files
  std::vector<std::string> labels;  // ctest labels: the stem of each file ("brdf")
  std::vector<std::string> reasons; // per path: why it selects what it selects
  bool all = false;                 // a harness change: every function

  std::string filter() const;        // for --filter: "D_GGX,V_SmithGGX"
  std::string ctest_regex() const;   // for ctest -R: the function tests and their property tests
  std::string label_regex() const;   // for ctest -L: "^(brdf)$"
};

Affected affected_by(const std::vector<KernelIncludes>& graph, const std::vector<ChangedPath>& changed);

// The files changed on this branch since it left `rev`, in the git checkout holding
// `library_root`: against the merge-base of `rev` and HEAD (committed changes, the working tree
// and untracked files), classified; `--since main` is what the branch changed, whatever main
// did since. `committed_only`: the commits alone, not the working tree nor untracked files (a
// CI job's workspace holds the tool's checkout and the job's outputs, which no commit has; its
// CMakeLists.txt would read as a harness change). Throws sc::Error when git fails or the two
// share no history.
std::vector<ChangedPath> changed_since(const std::string& rev, const std::filesystem::path& library_root,
                                       bool committed_only = false);
// Paths given on the command line: library-relative ("common/brdf.glsl"), or a path to a
// file in the library or the repository.
std::vector<ChangedPath> classify_paths(const std::vector<std::string>& paths, const std::filesystem::path& library_root);

// The library as it was where this branch left `rev` (the merge-base of `rev` and HEAD, as
// changed_since compares against): the repository's tree at that commit, extracted by `git
// archive` into a temporary directory, removed with this object. The differential judge
// (`run --against`, `gate --since`) derives the sets of each function's old code from it.
class RevisionTree {
 public:
  RevisionTree(const std::string& rev, const std::filesystem::path& library_root);
  ~RevisionTree();
  RevisionTree(const RevisionTree&) = delete;
  RevisionTree& operator=(const RevisionTree&) = delete;
  const std::filesystem::path& library_root() const { return library_root_; }  // in the extracted tree
  const std::string& commit() const { return commit_; }                        // the merge-base
  const std::string& rev() const { return rev_; }                              // as given

 private:
  std::filesystem::path dir_, library_root_;
  std::string commit_, rev_;
};

struct GitInfo {
  std::string commit, branch;  // empty outside a git checkout
  bool dirty = false;
};
GitInfo git_info(const std::filesystem::path& dir);

// git_info's questions asked now and answered at get(): the git processes run at the lowest
// priority (nice 19) beside the caller, who is not blocked. `run` asks after its first result:
// asked in the parent while the worker made the Vulkan instance, their ~20 ms of shell and git
// put the first result ~15 ms later.
class GitInfoAhead {
 public:
  explicit GitInfoAhead(const std::filesystem::path& dir);
  ~GitInfoAhead();
  GitInfoAhead(const GitInfoAhead&) = delete;
  GitInfoAhead& operator=(const GitInfoAhead&) = delete;
  GitInfo get();  // waits for the processes (at most once: later calls return the same)

 private:
  std::optional<GitInfo> done_;
  FILE* ids_ = nullptr;     // rev-parse HEAD --abbrev-ref HEAD
  FILE* status_ = nullptr;  // status --porcelain --untracked-files=no
};

}  // namespace sc
