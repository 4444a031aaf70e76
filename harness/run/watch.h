// `shaderconf watch` (issue 30): one process that keeps the device, the library's compiled
// kernels and the judges' tables, and on each save of a library file re-judges the functions
// the change affects (the include graph `affected` follows, harness/report/affected.h).
//
// Each affected function is judged twice, its verdicts handed on as they come:
//   - quick: WatchOptions::quick_samples samples spread evenly over its domain (the spread of
//     `run --max-samples`), judged by the spec judge on the tables made when watch started and
//     by the derived reference on quick_derived_samples of them: a save costs one kernel's
//     compile, its pipeline (lavapipe's LLVM compile, at its first dispatch) and one dispatch.
//     The strict judge, a second kernel and a second LLVM compile, waits for the full verdict.
//     Every quick verdict of a change comes before any full one.
//   - full: the run `shaderconf run` gives it (WatchOptions::full_samples, 0: the whole
//     domain), every judge on, as a second line. A later save stops the full runs still to
//     come and starts over.
// The quick verdicts are selected by the include graph as the previous change left it (read
// after that change's quick verdicts, off the path of this one); the graph is then read again
// from the saved library, and a function the save newly brought in (an #include added) gets
// its quick verdict too before the full ones.
// A kernel that does not compile is a verdict "error" whose text is the compiler's message
// (file:line of the library); watch goes on, and the next save re-judges.
//
// Nothing here is trusted by the gate or CI: they stay one-shot processes (`run`, `gate`,
// `ci`), and watch writes no results, baseline or history. The only state shared is the
// content-addressed SPIR-V cache every run uses (harness/compile/compiler.h).
//
// Linux only (inotify). A save is a file of the library root (or of a directory under it)
// closed after writing (IN_CLOSE_WRITE) or renamed into place (IN_MOVED_TO): the last step of
// an editor's save whether it writes in place or writes a temporary file and renames it, so a
// save is judged as soon as it is whole, with no quiet period. Events already queued, and those
// within WatchOptions::settle_s after the first, join the same change (an editor's backup file,
// a checkout of several files). A file deleted or renamed away (IN_DELETE, IN_MOVED_FROM) is a
// change only where no save of it follows within WatchOptions::removal_s: vim renames the
// original away before it writes the new one.
#pragma once

#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "harness/compile/compiler.h"
#include "harness/registry/registry.h"
#include "harness/registry/result.h"
#include "harness/run/suite_runner.h"
#include "harness/vulkan/context.h"

namespace sc {

struct WatchOptions {
  std::filesystem::path library_root;  // empty: the Compiler's default (harness/compile/compiler.h)
  std::vector<std::filesystem::path> include_dirs;
  // The quick verdict's samples per function. 2^12 spread over D_GGX's 2^20 still hold every
  // one of its 2^10 NdotH values' neighbourhoods at four roughnesses; its dispatch and judge
  // cost well under a millisecond, the kernels' compile and pipelines the rest.
  size_t quick_samples = size_t(1) << 12;
  size_t quick_derived_samples = 512;  // of those, judged by the derived reference too
  size_t full_samples = 0;             // the second verdict's; 0: the whole domain, as `run`
  size_t derived_samples = kDerivedSamples;
  bool full = true;  // false: the quick verdicts alone
  double settle_s = 0.002;
  double removal_s = 0.1;
};

struct WatchVerdict {
  enum Phase { quick, full } phase = quick;
  const FunctionUnderTest* f = nullptr;  // the declaration
  FunctionResult result;
  double since_save_s = 0;  // from the save's event to this verdict
};

// What a change selected, before its verdicts.
struct WatchChange {
  std::vector<std::string> paths;   // library-relative
  std::vector<std::string> ids;     // the affected functions, in registry order
  double selected_s = 0;            // from the save's event to the selection
};

struct WatchSink {
  std::function<void(const WatchChange&)> change;
  std::function<void(const WatchVerdict&)> verdict;
  std::function<void(const std::string&)> note;  // a full run stopped by a later save, a watch error
};

// `affected`'s include graph (harness/report/affected.h, include_graph and affected_by), which
// the layering keeps out of harness/run; the caller hands it in. Given the library as a
// compiler sees it, it reads the graph once and returns the selection over it: the ids of the
// functions that changed library files (library-relative) affect.
using AffectedSelection = std::function<std::vector<std::string>(const std::vector<std::string>& paths)>;
using AffectedFn = std::function<AffectedSelection(const Compiler& compiler)>;

// The judging part, without inotify: tests and benchmarks drive it with paths.
class WatchSession {
 public:
  // `functions`: the declarations to watch (they outlive the session). The quick tables of
  // each are made here: the start-up is paid once.
  WatchSession(Context& ctx, std::vector<const FunctionUnderTest*> functions, AffectedFn affected, WatchOptions options);
  ~WatchSession();
  // Re-judges what `paths` (library-relative, or absolute under the library root) affect,
  // handing each verdict to `sink` as it comes. `stop` is asked before each full run: true
  // ends the change there (a later save). `saved`: when the save was seen (its event).
  void judge(const std::vector<std::string>& paths, const WatchSink& sink, const std::function<bool()>& stop,
             std::chrono::steady_clock::time_point saved);
  const std::filesystem::path& library_root() const { return root_; }
  size_t watched() const { return functions_.size(); }
  double startup_s() const { return startup_s_; }  // the quick tables' making

 private:
  Context& ctx_;
  std::vector<const FunctionUnderTest*> functions_;
  AffectedFn affected_;
  WatchOptions options_;
  std::filesystem::path root_;
  AffectedSelection select_;  // over the graph as the last change left the library
  std::map<std::string, PreparedRun> quick_;  // by id: the inputs and tables of the quick verdict
  double startup_s_ = 0;
};

// The library root's saves, through inotify (see the top of this file).
class LibraryWatcher {
 public:
  LibraryWatcher(const std::filesystem::path& root, WatchOptions options);
  ~LibraryWatcher();
  LibraryWatcher(const LibraryWatcher&) = delete;
  LibraryWatcher& operator=(const LibraryWatcher&) = delete;
  // The next change: its files (absolute) and when its first event was read. Waits at most
  // timeout_s (< 0: for ever); nullopt where none came, or `interrupted` became true.
  struct Change {
    std::vector<std::string> paths;
    std::chrono::steady_clock::time_point at;
  };
  std::optional<Change> next(double timeout_s, const std::atomic<bool>* interrupted = nullptr);
  // Whether a save is waiting (a full run in progress stops for it).
  bool pending();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sc
