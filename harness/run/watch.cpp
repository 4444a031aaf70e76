#include "harness/run/watch.h"

#include <poll.h>
#include <sys/inotify.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <set>

#include "harness/core/error.h"

namespace sc {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_between(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

SuiteOptions quick_options(const WatchOptions& o) {
  SuiteOptions s;
  s.max_samples = o.quick_samples;
  s.derived_samples = o.quick_derived_samples;
  s.spec_only = true;  // the strict kernel in the full verdict (watch.h)
  return s;
}

SuiteOptions full_options(const WatchOptions& o) {
  SuiteOptions s;
  s.max_samples = o.full_samples;
  s.derived_samples = o.derived_samples;
  return s;
}

// A library file's path relative to the root, or empty where it lies outside it.
std::string library_relative(const std::string& p, const fs::path& root) {
  const fs::path path(p);
  if (path.is_relative()) return path.lexically_normal().generic_string();
  const std::string rel = path.lexically_normal().lexically_relative(root).generic_string();
  return rel.empty() || rel.rfind("..", 0) == 0 ? std::string() : rel;
}

}  // namespace

WatchSession::WatchSession(Context& ctx, std::vector<const FunctionUnderTest*> functions, AffectedFn affected,
                           WatchOptions options)
    : ctx_(ctx), functions_(std::move(functions)), affected_(std::move(affected)), options_(std::move(options)) {
  const auto t0 = Clock::now();
  Compiler compiler(options_.library_root, {}, options_.include_dirs);
  root_ = fs::weakly_canonical(compiler.library_root());
  select_ = affected_(compiler);
  const SuiteOptions quick = quick_options(options_);
  // The tables of the quick verdict, made whole (more() always true): a save must not wait for
  // them. A function prepare() refuses (a scene, no port, a kernel that does not compile yet)
  // is run whole at each save instead.
  for (const FunctionUnderTest* f : functions_)
    if (auto p = SuiteRunner::prepare(*f, compiler, quick)) quick_.emplace(f->name(), std::move(*p));
  // glslang's built-in symbol tables are made by the first compile of a process (125-150 ms
  // per stage, harness/compile/compiler.h); every kernel above may have come from the SPIR-V
  // cache, so one uncached compile is made here, before the first save.
  Compiler uncached(options_.library_root, "off", options_.include_dirs);
  for (const FunctionUnderTest* f : functions_) {
    const Placement p = place(*f, uncached);
    if (p.kind != Placement::judged || !p.f.generated()) continue;
    try {
      uncached.compile(kernel_shader(p.f, false, harness_bindings(p.f, uncached)));
      break;
    } catch (const Error&) {
    }
  }
  startup_s_ = seconds_between(t0, Clock::now());
}

WatchSession::~WatchSession() = default;

void WatchSession::judge(const std::vector<std::string>& paths, const WatchSink& sink, const std::function<bool()>& stop,
                         Clock::time_point saved) {
  // A new compiler for each change: its library index and call graph (placement, the kept
  // functions of each kernel) are read once per compiler, and the saved files changed them.
  Compiler compiler(options_.library_root, {}, options_.include_dirs);
  WatchChange change;
  for (const auto& p : paths) {
    const std::string rel = library_relative(p, root_);
    if (!rel.empty()) change.paths.push_back(rel);
  }
  if (change.paths.empty()) return;
  change.ids = select_(change.paths);
  const auto selected_of = [&](const std::vector<std::string>& ids) {
    std::vector<const FunctionUnderTest*> out;
    for (const FunctionUnderTest* f : functions_)
      if (std::find(ids.begin(), ids.end(), f->name()) != ids.end()) out.push_back(f);
    return out;
  };
  std::vector<const FunctionUnderTest*> selected = selected_of(change.ids);
  change.selected_s = seconds_between(saved, Clock::now());
  if (sink.change) sink.change(change);

  std::set<std::string> failed_to_compile;
  SuiteRunner quick(ctx_, compiler, quick_options(options_));
  const auto judge_quick = [&](const FunctionUnderTest* f) {
    const auto kept = quick_.find(f->name());
    WatchVerdict v{WatchVerdict::quick, f, kept != quick_.end() ? quick.rerun(*f, kept->second) : quick.run(*f), 0};
    v.since_save_s = seconds_between(saved, Clock::now());
    if (v.result.verdict == Verdict::error) failed_to_compile.insert(f->name());
    if (sink.verdict) sink.verdict(v);
  };
  for (const FunctionUnderTest* f : selected) judge_quick(f);
  // The graph as this save left it: the next change's selection, and this one's newcomers.
  try {
    select_ = affected_(compiler);
  } catch (const Error& e) {  // an include the walk cannot follow: the old graph stands
    if (sink.note) sink.note(std::string("the include graph was not read again: ") + e.what());
  }
  const std::vector<const FunctionUnderTest*> now = selected_of(select_(change.paths));
  std::vector<const FunctionUnderTest*> added;
  for (const FunctionUnderTest* f : now)
    if (std::find(selected.begin(), selected.end(), f) == selected.end()) added.push_back(f);
  if (!added.empty()) {
    std::string names;
    for (const auto* f : added) names += (names.empty() ? "" : ", ") + f->name();
    if (sink.note) sink.note("the save brought " + names + " into its include graph");
    for (const FunctionUnderTest* f : added) judge_quick(f);
    selected = selected_of([&] {
      std::vector<std::string> ids = change.ids;
      for (const auto* f : added) ids.push_back(f->name());
      return ids;
    }());
  }
  if (!options_.full) return;
  SuiteRunner runner(ctx_, compiler, full_options(options_));
  for (size_t i = 0; i < selected.size(); ++i) {
    const FunctionUnderTest* f = selected[i];
    // An error is the same error on every sample: its quick verdict said it all.
    if (failed_to_compile.count(f->name())) continue;
    if (stop && stop()) {
      if (sink.note)
        sink.note("a later save: the full runs of " + std::to_string(selected.size() - i) +
                  " functions of this change are not made");
      return;
    }
    WatchVerdict v{WatchVerdict::full, f, runner.run(*f), 0};
    v.since_save_s = seconds_between(saved, Clock::now());
    if (sink.verdict) sink.verdict(v);
  }
}

struct LibraryWatcher::Impl {
  int fd = -1;
  fs::path root;
  WatchOptions options;
  std::map<int, fs::path> dirs;  // watch descriptor: its directory
  // Events read but not yet handed out, and files removed whose save may still come.
  std::vector<std::string> saved;
  std::map<std::string, Clock::time_point> removed;
  // Saved files gone when their change was handed out: an editor's (or sed -i's) temporary
  // file renamed over the real one. Its rename or removal, read later, is no change.
  std::set<std::string> vanished;
  Clock::time_point first{};

  void add_tree(const fs::path& dir) {
    add_dir(dir);
    std::error_code ec;
    for (fs::recursive_directory_iterator it(dir, fs::directory_options::skip_permission_denied, ec), end;
         !ec && it != end; it.increment(ec))
      if (it->is_directory(ec) && !it->is_symlink(ec)) add_dir(it->path());
  }
  void add_dir(const fs::path& dir) {
    const uint32_t mask = IN_CLOSE_WRITE | IN_MOVED_TO | IN_MOVED_FROM | IN_DELETE | IN_CREATE | IN_ONLYDIR;
    const int wd = inotify_add_watch(fd, dir.c_str(), mask);
    if (wd >= 0) dirs[wd] = dir;
  }
  // Reads what is queued; returns whether anything was.
  bool drain(int timeout_ms) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, timeout_ms) <= 0) return false;
    alignas(inotify_event) char buf[64 * 1024];
    const ssize_t len = read(fd, buf, sizeof buf);
    if (len <= 0) return false;
    const auto now = Clock::now();
    for (ssize_t at = 0; at < len;) {
      const auto* e = reinterpret_cast<const inotify_event*>(buf + at);
      at += ssize_t(sizeof(inotify_event) + e->len);
      const auto d = dirs.find(e->wd);
      if (d == dirs.end() || e->len == 0) continue;
      const std::string name = e->name;
      const fs::path path = d->second / name;
      if (e->mask & IN_ISDIR) {
        if (e->mask & (IN_CREATE | IN_MOVED_TO)) add_tree(path);
        continue;
      }
      // Editors' own files: backups (x~), swap and lock files (.x.swp, .#x), vim's probe 4913.
      if (name.front() == '.' || name.front() == '#' || name.back() == '~' || name == "4913") continue;
      if (e->mask & (IN_CLOSE_WRITE | IN_MOVED_TO)) {
        if (saved.empty() && removed.empty()) first = now;
        removed.erase(path.string());
        if (std::find(saved.begin(), saved.end(), path.string()) == saved.end()) saved.push_back(path.string());
      } else if (e->mask & (IN_DELETE | IN_MOVED_FROM)) {
        const auto was_saved = std::find(saved.begin(), saved.end(), path.string());
        if (was_saved != saved.end()) {
          saved.erase(was_saved);  // written and gone within one change: a temporary file
        } else if (!vanished.erase(path.string())) {
          if (saved.empty() && removed.empty()) first = now;
          removed.emplace(path.string(), now);
        }
      }
    }
    return true;
  }
};

LibraryWatcher::LibraryWatcher(const fs::path& root, WatchOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->fd = inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
  if (impl_->fd < 0) throw Error(std::string("inotify: ") + std::strerror(errno));
  impl_->root = root;
  impl_->options = std::move(options);
  impl_->add_tree(root);
  if (impl_->dirs.empty()) throw Error("cannot watch the library root " + root.string() + ": " + std::strerror(errno));
}

LibraryWatcher::~LibraryWatcher() {
  if (impl_->fd >= 0) close(impl_->fd);
}

bool LibraryWatcher::pending() {
  impl_->drain(0);
  return !impl_->saved.empty();
}

std::optional<LibraryWatcher::Change> LibraryWatcher::next(double timeout_s, const std::atomic<bool>* interrupted) {
  Impl& w = *impl_;
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  const auto ms_until = [](Clock::time_point t) {
    return int(std::max<int64_t>(0, std::chrono::duration_cast<std::chrono::milliseconds>(t - Clock::now()).count() + 1));
  };
  for (;;) {
    if (interrupted && interrupted->load()) return std::nullopt;
    const auto now = Clock::now();
    // A removal no save followed within removal_s is a change of its own.
    bool removal_due = false;
    Clock::time_point next_removal = Clock::time_point::max();
    for (const auto& [path, at] : w.removed) {
      const auto due = at + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(w.options.removal_s));
      if (due <= now) removal_due = true;
      next_removal = std::min(next_removal, due);
    }
    if (!w.saved.empty() || removal_due) {
      // What comes within settle_s joins this change.
      const auto settle = now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(w.options.settle_s));
      while (Clock::now() < settle && w.drain(ms_until(settle) - 1)) {
      }
      Change c{{}, w.first};
      for (const auto& path : w.saved) {
        std::error_code ec;
        if (fs::exists(path, ec)) c.paths.push_back(path);
        else w.vanished.insert(path);
      }
      w.saved.clear();
      for (auto it = w.removed.begin(); it != w.removed.end();) {
        const auto due = it->second + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(w.options.removal_s));
        if (due <= Clock::now()) {
          c.paths.push_back(it->first);
          it = w.removed.erase(it);
        } else {
          ++it;
        }
      }
      if (!w.removed.empty()) w.first = Clock::now();
      if (c.paths.empty()) continue;  // temporary files alone
      return c;
    }
    // Wait for an event, a removal falling due, the timeout, or (every 100 ms) an interruption.
    Clock::time_point until = std::min(next_removal, Clock::now() + std::chrono::milliseconds(100));
    if (timeout_s >= 0) {
      if (Clock::now() >= deadline) return std::nullopt;
      until = std::min(until, deadline);
    }
    w.drain(ms_until(until));
  }
}

}  // namespace sc
