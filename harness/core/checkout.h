// Which checkout a command acts on: the one the user stands in, never the tree the binary was
// built from. An installed `shaderconf`, or one built from this project and run inside the
// renderer's repository, must not judge (or gate against the baselines of) a library the user
// did not name: no source-tree path is compiled into the harness or the tool.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#include "harness/core/error.h"

namespace sc {

// The work tree holding `dir`: its nearest ancestor with a `.git` entry (a directory, or the
// file a `git worktree` or submodule has), as git itself finds it; none: `dir` itself.
// `shaderconf -C DIR` (tools/main.cpp) changes the directory first, as `git -C` does.
inline std::filesystem::path checkout_of(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::path start = std::filesystem::weakly_canonical(dir, ec);
  if (ec) start = dir;
  for (std::filesystem::path p = start;; p = p.parent_path()) {
    if (std::filesystem::exists(p / ".git", ec)) return p;
    if (p == p.parent_path()) return start;
  }
}
inline std::filesystem::path current_checkout() {
  std::error_code ec;
  const auto cwd = std::filesystem::current_path(ec);
  return checkout_of(ec ? std::filesystem::path(".") : cwd);
}

// A SHADERCONF_ variable's value; an empty one is as if unset (docs/command-line.md, "Environment").
inline std::string environment(const char* name) {
  const char* e = std::getenv(name);
  return e ? e : "";
}

// The library judged when none is named: SHADERCONF_LIBRARY_ROOT, else the current checkout's
// glsl/ (this project's layout). Neither: an error that says what to give, not a silent
// fallback to some other tree.
inline std::filesystem::path default_library_root() {
  if (const std::string e = environment("SHADERCONF_LIBRARY_ROOT"); !e.empty()) return e;
  const std::filesystem::path checkout = current_checkout(), glsl = checkout / "glsl";
  std::error_code ec;
  if (std::filesystem::is_directory(glsl, ec)) return glsl;
  throw Error("no library to judge: " + checkout.string() +
              " has no glsl/; name the library's root with --library-root DIR (or SHADERCONF_LIBRARY_ROOT), or run "
              "from its checkout (shaderconf -C DIR)");
}

// The SPIR-V cache when none is named: SHADERCONF_CACHE_DIR, else the user's cache directory
// (XDG_CACHE_HOME when absolute, else ~/.cache) / shaderconf/spirv; neither known: off. A key covers the
// compiler, its options and every included file's bytes (harness/compile/compiler.cpp), so one
// cache serves every checkout and build safely.
inline std::filesystem::path default_cache_dir() {
  if (const std::string e = environment("SHADERCONF_CACHE_DIR"); !e.empty()) return e;
  // The XDG Base Directory Specification: "All paths set in these environment variables must
  // be absolute. If an implementation encounters a relative path in any of these variables it
  // should consider the path invalid and ignore it." A relative one put the cache inside
  // whatever directory the tool was started in, a checkout among them (issue 26).
  if (const std::string x = environment("XDG_CACHE_HOME"); !x.empty() && std::filesystem::path(x).is_absolute())
    return std::filesystem::path(x) / "shaderconf" / "spirv";
  if (const std::string h = environment("HOME"); !h.empty())
    return std::filesystem::path(h) / ".cache" / "shaderconf" / "spirv";
  return "off";
}

}  // namespace sc
