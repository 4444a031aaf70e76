// GLSL to SPIR-V through glslang's C++ API.
//
// `#include "x"` and `#include <x>` are resolved by one rule (harness/compile/includes.h): the including
// file's directory first for "x", then the library root (glsl/ of this checkout by default;
// another checkout with --library-root or SHADERCONF_LIBRARY_ROOT), then the include path.
// A compile error names the library file and line it comes from and keeps glslang's whole
// message; an include cycle names its chain of files.
//
// SPIR-V is cached on disk, keyed by a hash of the source with every include expanded, the
// defines, the stage, the target and the glslang version. The include expansion is done here,
// not by glslang's preprocessor: glslang builds its built-in symbol tables (125-150 ms per
// stage, ../shared/docs/lavapipe.md) even to preprocess, and a warm run must not pay that.
// A cache entry that cannot be read, is truncated or fails its checksum is ignored and
// rewritten; a cache directory that cannot be written is skipped. Neither is ever fatal.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "harness/compile/includes.h"
#include "harness/compile/library_config.h"
#include "harness/compile/library_index.h"

namespace sc {

enum class Stage { vertex, fragment, compute, raygen, closest_hit, miss, any_hit };
const char* stage_name(Stage s);

struct ShaderSource {
  std::string name;  // shown in messages for lines of this text ("kernel D_GGX")
  std::string text;
  Stage stage = Stage::compute;
  std::vector<std::pair<std::string, std::string>> defines;  // name, value ("" for none)
  // The names the kernel's own text uses (the function under test, its call and preamble).
  // The included files then keep only the functions these reach and the resources they name
  // (keep_only_functions, harness/compile/glsl_source.h): the kernel of one function compiles
  // as compute even where its file is written for ray-tracing stages or declares what the
  // device cannot create. Empty: the files as they are (the golden images' whole shaders).
  std::set<std::string> roots;
};

struct CompileStats {
  uint64_t compiles = 0, cache_hits = 0, cache_write_failures = 0;
  double compile_seconds = 0;
};

class Compiler {
 public:
  // library_root empty: SHADERCONF_LIBRARY_ROOT, then the glsl/ of the checkout the process
  // stands in (harness/core/checkout.h), else an error.
  // cache_dir empty: SHADERCONF_CACHE_DIR, then ~/.cache/shaderconf/spirv; "off" disables it.
  // include_dirs empty: SHADERCONF_INCLUDE_PATH; they are searched after the library root
  // (harness/compile/includes.h has the rule).
  explicit Compiler(std::filesystem::path library_root = {}, std::filesystem::path cache_dir = {},
                    std::vector<std::filesystem::path> include_dirs = {});

  std::vector<uint32_t> compile(const ShaderSource& source);

  // The library files `text` includes, directly or not, in first-seen order, by name
  // (relative to the root below it, else absolute): resolved by the rule the compiler uses.
  // The affected-test selection reads the include graph from here.
  std::vector<std::string> includes_of(const std::string& text) const;

  const std::filesystem::path& library_root() const { return root_; }
  const std::filesystem::path& cache_dir() const { return cache_; }
  // Where the library defines each function: read on first use, once per compiler (a run
  // judges one tree).
  const LibraryIndex& library_index() const;
  // The library's shaderconf.json (harness/compile/library_config.h), read with the root.
  const LibraryConfig& library_config() const { return config_; }
  // The (set, binding) pairs the files `text` includes declare (free_harness_bindings).
  std::set<std::pair<uint32_t, uint32_t>> declared_bindings(const std::string& text) const;
  const CompileStats& stats() const { return stats_; }
  static std::string glslang_version();

 private:
  // Each file `text` includes, directly or not, with its content (nullopt: unreadable), read
  // once: the cache key hashes the same bytes the walk parsed.
  struct IncludedFile {
    IncludeResolver::Resolved file;
    std::optional<std::string> text;
  };
  std::vector<IncludedFile> resolved_includes(const std::string& text) const;
  // The names the included files keep (empty: all): the roots' reach, the roots and the
  // macros' names (keep_only_functions).
  std::set<std::string> kept_functions(const ShaderSource& source, const std::vector<IncludedFile>& includes) const;
  std::vector<uint32_t> compile_uncached(const ShaderSource& source, const std::set<std::string>& kept);
  std::string cache_key(const ShaderSource& source, const std::vector<IncludedFile>& includes,
                        const std::set<std::string>& kept) const;
  bool read_cache(const std::string& key, std::vector<uint32_t>* words) const;
  void write_cache(const std::string& key, const std::vector<uint32_t>& words);

  std::filesystem::path root_, cache_;
  IncludeResolver resolver_{"."};
  CompileStats stats_;
  LibraryConfig config_;
  mutable std::once_flag index_once_;
  mutable std::unique_ptr<LibraryIndex> index_;
};

// The module without the declarations nothing reads (SPIRV-Tools' aggressive dead-code
// elimination, which removes instructions and globals and never rewrites arithmetic). For a
// kernel that includes a file for some of its declarations: bindings.glsl under HIMALAYA_RT
// declares the TLAS, whose OpTypeAccelerationStructureKHR glslang emits even where nothing
// reads it, without the ray-tracing capability that type needs, so the module is invalid in a
// compute stage until the unused type is gone.
std::vector<uint32_t> strip_dead_code(const std::vector<uint32_t>& spirv);

// The module after spirv-opt's performance passes, without debug information and with its ids
// renumbered in order: two sources whose modules are equal here compute the same thing, so a
// mutant (harness/mutate/mutate.h) whose kernel equals the original's is equivalent, provably. The
// converse does not hold: different modules may still agree on every input.
std::vector<uint32_t> optimized_for_comparison(const std::vector<uint32_t>& spirv);

}  // namespace sc
