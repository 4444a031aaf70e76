#include "harness/compile/compiler.h"

#include <glslang/Public/ResourceLimits.h>
#include <glslang/Public/ShaderLang.h>
#include <glslang/SPIRV/GlslangToSpv.h>
#include <spirv-tools/optimizer.hpp>
#include <glslang/build_info.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>

#include "harness/core/checkout.h"
#include "harness/core/error.h"
#include "harness/compile/glsl_source.h"
#include "harness/compile/includes.h"


namespace sc {

namespace fs = std::filesystem;

namespace {

// 2: the library's text as each kernel compiles it (keep_only_functions for every generated
// kernel, fixed_descriptor_arrays): bumped whenever that preparation changes. 3: unsized
// bindless arrays get kBindlessElements elements, not one.
constexpr uint32_t kCacheFormat = 3;
constexpr char kCacheMagic[8] = {'S', 'C', 'S', 'P', 'V', '0', '0', '1'};

bool read_file(const fs::path& p, std::string* out) {
  std::ifstream f(p, std::ios::binary);
  if (!f) return false;
  std::ostringstream s;
  s << f.rdbuf();
  *out = s.str();
  return true;
}

// FNV-1a, 64 bit, run twice with different offset bases for a 128-bit key. Not cryptographic:
// it only has to tell apart the sources one machine compiles.
struct Hash128 {
  uint64_t a = 0xcbf29ce484222325ull, b = 0x84222325cbf29ce4ull;
  void add(const void* data, size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) {
      a = (a ^ p[i]) * 0x100000001b3ull;
      b = (b ^ p[i]) * 0x100000001b3ull;
      b ^= b >> 29;
    }
  }
  void add(const std::string& s) {
    const uint64_t n = s.size();
    add(&n, sizeof n);
    add(s.data(), s.size());
  }
  std::string hex() const {
    char buf[33];
    std::snprintf(buf, sizeof buf, "%016llx%016llx", (unsigned long long)a, (unsigned long long)b);
    return buf;
  }
};

uint32_t checksum(const std::vector<uint32_t>& words) {
  uint32_t h = 2166136261u;
  for (uint32_t w : words)
    for (int i = 0; i < 4; ++i) h = (h ^ ((w >> (8 * i)) & 0xff)) * 16777619u;
  return h;
}

EShLanguage to_glslang(Stage s) {
  switch (s) {
    case Stage::vertex: return EShLangVertex;
    case Stage::fragment: return EShLangFragment;
    case Stage::compute: return EShLangCompute;
    case Stage::raygen: return EShLangRayGen;
    case Stage::closest_hit: return EShLangClosestHit;
    case Stage::miss: return EShLangMiss;
    case Stage::any_hit: return EShLangAnyHit;
  }
  return EShLangCompute;
}

// Resolves includes for glslang by the one rule (harness/compile/includes.h), and stops an include
// cycle. glslang itself has no limit: a file that includes itself before its include guard is
// defined is expanded again and again, ~100 MB a second, until the process dies. A guarded
// file may legitimately be entered a second time while it is open (a includes b, b includes a:
// the second a is empty because the guard is defined); a file entered a third time while open
// has included something again on its second entry, so its guard did not stop it: a cycle.
class LibraryIncluder : public glslang::TShader::Includer {
 public:
  LibraryIncluder(const IncludeResolver& resolver, const std::set<std::string>& only_functions)
      : resolver_(resolver), only_(only_functions) {}
  IncludeResult* includeLocal(const char* header, const char*, size_t depth) override {
    return include({header, true, 0}, depth);
  }
  IncludeResult* includeSystem(const char* header, const char*, size_t depth) override {
    return include({header, false, 0}, depth);
  }
  void releaseInclude(IncludeResult* r) override {
    if (!r) return;
    delete static_cast<std::string*>(r->userData);
    delete r;
  }
  // Set when an include was refused as a cycle: the chain of files, by name.
  const std::string& cycle() const { return cycle_; }

 private:
  IncludeResult* include(const IncludeDirective& d, size_t depth) {
    // glslang passes the depth of the new file: 1 for an include of the kernel itself. The
    // files open at that moment are those of depths 1 .. depth - 1.
    if (depth == 0) depth = 1;
    open_.resize(std::min(open_.size(), depth - 1));
    const fs::path includer = open_.empty() ? fs::path() : open_.back();
    const auto r = resolver_.resolve(d, includer);
    if (!r) return nullptr;  // glslang reports "cannot find include file" at the including line
    const auto first = std::find(open_.begin(), open_.end(), r->path);
    if (std::count(open_.begin(), open_.end(), r->path) >= 2 || open_.size() >= kMaxDepth) {
      // The first refusal's chain only: glslang asks again for an include refused as local,
      // as a system include (and the file's later lines may ask again), which appended a
      // second chain to the first, run together (issue 26).
      if (!cycle_.empty()) return nullptr;
      const auto from = first != open_.end() ? first : open_.begin();
      const auto second = first != open_.end() ? std::find(first + 1, open_.end(), r->path) : open_.end();
      for (auto it = from; it != second && it != open_.end(); ++it) cycle_ += resolver_.name_of(*it) + " -> ";
      cycle_ += r->name;
      return nullptr;
    }
    auto* text = new std::string;
    if (!read_file(r->path, text)) {
      delete text;
      return nullptr;
    }
    if (!only_.empty()) *text = keep_only_functions(*text, only_);
    *text = fixed_descriptor_arrays(*text);
    open_.push_back(r->path);
    // The name glslang prints in messages for lines of this file, and passes back as the
    // includer of the file's own includes: its absolute path.
    return new IncludeResult(r->path.string(), text->data(), text->size(), text);
  }
  static constexpr size_t kMaxDepth = 64;  // no library nests deeper; beyond it, a cycle
  const IncludeResolver& resolver_;
  const std::set<std::string>& only_;
  std::vector<fs::path> open_;
  std::string cycle_;
};

struct GlslangProcess {
  GlslangProcess() { glslang::InitializeProcess(); }
};

// The first "ERROR: file:line: text" of a glslang log, as "file:line: text".
std::string first_error(const std::string& log) {
  std::istringstream in(log);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("ERROR: ", 0) == 0) return line.substr(7);
  return log.substr(0, log.find('\n'));
}

}  // namespace

const char* stage_name(Stage s) {
  switch (s) {
    case Stage::vertex: return "vertex";
    case Stage::fragment: return "fragment";
    case Stage::compute: return "compute";
    case Stage::raygen: return "raygen";
    case Stage::closest_hit: return "closest_hit";
    case Stage::miss: return "miss";
    case Stage::any_hit: return "any_hit";
  }
  return "?";
}

// What the included files keep: the functions the kernel's own text reaches, and every name
// that text, those functions (in whichever file) and the library's macros use (a macro may
// call a function or name a buffer no body names). Nothing else of the library reaches the
// kernel.
std::set<std::string> Compiler::kept_functions(const ShaderSource& source, const std::vector<IncludedFile>& includes) const {
  if (source.roots.empty()) return {};
  std::set<std::string> names = source.roots;
  for (const auto& f : includes)
    if (f.text) names.merge(preprocessor_identifiers(*f.text));
  const CallGraph& graph = library_index().calls();
  std::set<std::string> kept = graph.reachable(names);
  for (const auto& f : kept)
    if (const auto it = graph.names.find(f); it != graph.names.end()) names.insert(it->second.begin(), it->second.end());
  kept.merge(names);
  return kept;
}

std::set<std::pair<uint32_t, uint32_t>> Compiler::declared_bindings(const std::string& text) const {
  std::set<std::pair<uint32_t, uint32_t>> out;
  for (const auto& f : resolved_includes(text))
    if (f.text) out.merge(sc::declared_bindings(*f.text));
  return out;
}

const LibraryIndex& Compiler::library_index() const {
  std::call_once(index_once_, [this] { index_ = std::make_unique<LibraryIndex>(resolver_); });
  return *index_;
}

std::string Compiler::glslang_version() {
  return std::to_string(GLSLANG_VERSION_MAJOR) + "." + std::to_string(GLSLANG_VERSION_MINOR) +
         "." + std::to_string(GLSLANG_VERSION_PATCH) + GLSLANG_VERSION_FLAVOR;
}

Compiler::Compiler(fs::path library_root, fs::path cache_dir, std::vector<fs::path> include_dirs) {
  if (library_root.empty()) library_root = default_library_root();
  std::error_code ec;
  root_ = fs::weakly_canonical(library_root, ec);
  if (ec) root_ = library_root;
  if (!fs::is_directory(root_))
    throw Error("library root " + root_.string() + " is not a directory");
  if (include_dirs.empty()) include_dirs = include_path_from_environment();
  for (const auto& d : include_dirs)
    if (!fs::is_directory(d)) throw Error("include directory " + d.string() + " is not a directory");
  // The library's own include dirs (shaderconf.json) after the command line's.
  config_ = LibraryConfig::read(root_);
  include_dirs.insert(include_dirs.end(), config_.include_dirs.begin(), config_.include_dirs.end());
  resolver_ = IncludeResolver(root_, std::move(include_dirs));
  if (cache_dir.empty()) cache_dir = default_cache_dir();
  if (cache_dir != "off") cache_ = cache_dir;
}

std::vector<Compiler::IncludedFile> Compiler::resolved_includes(const std::string& text) const {
  std::vector<IncludedFile> order;
  std::set<fs::path> seen;
  // Depth first, each file's directives resolved against that file.
  std::vector<std::pair<std::string, fs::path>> pending{{text, {}}};
  while (!pending.empty()) {
    auto [src, includer] = std::move(pending.back());
    pending.pop_back();
    for (const auto& d : include_directives(src)) {
      const auto r = resolver_.resolve(d, includer);
      if (!r || !seen.insert(r->path).second) continue;
      std::string body;
      if (read_file(r->path, &body)) {
        order.push_back({*r, body});
        pending.emplace_back(std::move(body), r->path);
      } else {
        order.push_back({*r, std::nullopt});
      }
    }
  }
  return order;
}

std::vector<std::string> Compiler::includes_of(const std::string& text) const {
  std::vector<std::string> names;
  for (const auto& f : resolved_includes(text)) names.push_back(f.file.name);
  return names;
}

std::string Compiler::cache_key(const ShaderSource& s, const std::vector<IncludedFile>& includes,
                                const std::set<std::string>& kept) const {
  Hash128 h;
  h.add(std::to_string(kCacheFormat));
  h.add(glslang_version());
  h.add(stage_name(s.stage));
  h.add(s.text);
  for (const auto& [k, v] : s.defines) {
    h.add(k);
    h.add(v);
  }
  // The include directories (they decide which file a directive names), then every file the
  // kernel includes, directly or not, by path and content: a change to any file the compiler
  // may read gives a new key.
  for (const auto& name : kept) h.add("\x02only " + name);
  for (const auto& dir : resolver_.dirs()) h.add(dir.string());
  for (const auto& f : includes) {
    h.add(f.file.path.string());
    h.add(f.text ? *f.text : std::string("\x01unreadable"));
  }
  return h.hex();
}

bool Compiler::read_cache(const std::string& key, std::vector<uint32_t>* words) const {
  if (cache_.empty()) return false;
  std::ifstream f(cache_ / (key + ".spv"), std::ios::binary);
  if (!f) return false;
  char magic[8];
  char stored_key[32];
  uint32_t count = 0, sum = 0;
  if (!f.read(magic, 8) || std::memcmp(magic, kCacheMagic, 8) != 0) return false;
  if (!f.read(stored_key, 32) || std::memcmp(stored_key, key.data(), 32) != 0) return false;
  if (!f.read(reinterpret_cast<char*>(&count), 4) || !f.read(reinterpret_cast<char*>(&sum), 4))
    return false;
  if (count < 5 || count > (64u << 20)) return false;
  words->resize(count);
  if (!f.read(reinterpret_cast<char*>(words->data()), std::streamsize(count) * 4)) return false;
  if (f.peek() != std::char_traits<char>::eof()) return false;  // trailing garbage
  return (*words)[0] == 0x07230203u && checksum(*words) == sum;
}

void Compiler::write_cache(const std::string& key, const std::vector<uint32_t>& words) {
  if (cache_.empty()) return;
  std::error_code ec;
  fs::create_directories(cache_, ec);
  // Write beside the entry, then rename: a reader never sees half a file, and two processes
  // writing the same key leave one whole copy.
  const fs::path tmp = cache_ / (key + ".tmp." + std::to_string(getpid()));
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    const uint32_t count = uint32_t(words.size()), sum = checksum(words);
    f.write(kCacheMagic, 8);
    f.write(key.data(), 32);
    f.write(reinterpret_cast<const char*>(&count), 4);
    f.write(reinterpret_cast<const char*>(&sum), 4);
    f.write(reinterpret_cast<const char*>(words.data()), std::streamsize(words.size()) * 4);
    if (!f) {
      ++stats_.cache_write_failures;
      fs::remove(tmp, ec);
      return;
    }
  }
  fs::rename(tmp, cache_ / (key + ".spv"), ec);
  if (ec) {
    ++stats_.cache_write_failures;
    fs::remove(tmp, ec);
  }
}

std::vector<uint32_t> Compiler::compile(const ShaderSource& source) {
  // One walk of the includes: for the pruning and for the cache key.
  const std::vector<IncludedFile> includes = resolved_includes(source.text);
  const std::set<std::string> kept = kept_functions(source, includes);
  const std::string key = cache_key(source, includes, kept);
  std::vector<uint32_t> words;
  if (read_cache(key, &words)) {
    ++stats_.cache_hits;
    return words;
  }
  words = compile_uncached(source, kept);
  write_cache(key, words);
  return words;
}

std::vector<uint32_t> Compiler::compile_uncached(const ShaderSource& source, const std::set<std::string>& kept) {
  static GlslangProcess process;
  const auto t0 = std::chrono::steady_clock::now();
  const EShLanguage lang = to_glslang(source.stage);
  glslang::TShader shader(lang);
  const char* text = source.text.c_str();
  const int length = int(source.text.size());
  const char* name = source.name.c_str();
  shader.setStringsWithLengthsAndNames(&text, &length, &name, 1);
  std::string preamble = "#extension GL_GOOGLE_include_directive : require\n";
  for (const auto& [k, v] : source.defines) preamble += "#define " + k + " " + v + "\n";
  shader.setPreamble(preamble.c_str());
  shader.setEnvInput(glslang::EShSourceGlsl, lang, glslang::EShClientVulkan, 100);
  shader.setEnvClient(glslang::EShClientVulkan, glslang::EShTargetVulkan_1_2);
  shader.setEnvTarget(glslang::EShTargetSpv, glslang::EShTargetSpv_1_5);
  LibraryIncluder includer(resolver_, kept);
  const auto messages = EShMessages(EShMsgSpvRules | EShMsgVulkanRules);
  if (!shader.parse(GetDefaultResources(), 460, false, messages, includer)) {
    const std::string log = shader.getInfoLog();
    if (!includer.cycle().empty())
      throw CompileError(first_error(log) + "\ninclude cycle: " + includer.cycle() +
                         " (a file included again while it is open, before its include guard is "
                         "defined or without one)\n(compiling " + source.name + ", library root " +
                         root_.string() + ")");
    throw CompileError(first_error(log) + "\n(compiling " + source.name + ", " +
                       stage_name(source.stage) + " stage, library root " + root_.string() +
                       ")\nglslang said:\n" + log);
  }
  glslang::TProgram program;
  program.addShader(&shader);
  if (!program.link(messages)) {
    const std::string log = program.getInfoLog();
    throw CompileError(first_error(log) + "\n(linking " + source.name + ")\nglslang said:\n" + log);
  }
  std::vector<uint32_t> words;
  glslang::SpvOptions options;
  options.validate = false;
  glslang::GlslangToSpv(*program.getIntermediate(lang), words, &options);
  ++stats_.compiles;
  stats_.compile_seconds +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return words;
}

std::vector<uint32_t> strip_dead_code(const std::vector<uint32_t>& spirv) {
  spvtools::Optimizer opt(SPV_ENV_VULKAN_1_2);
  opt.RegisterPass(spvtools::CreateAggressiveDCEPass());
  spvtools::OptimizerOptions options;
  options.set_run_validator(false);  // the input is invalid until the pass has run
  std::vector<uint32_t> out;
  if (!opt.Run(spirv.data(), spirv.size(), &out, options)) throw Error("dead-code elimination of a SPIR-V module failed");
  return out;
}

std::vector<uint32_t> optimized_for_comparison(const std::vector<uint32_t>& spirv) {
  spvtools::Optimizer opt(SPV_ENV_VULKAN_1_2);
  opt.RegisterPass(spvtools::CreateStripDebugInfoPass());
  opt.RegisterPerformancePasses();
  opt.RegisterPass(spvtools::CreateStripDebugInfoPass());
  opt.RegisterPass(spvtools::CreateCompactIdsPass());
  spvtools::OptimizerOptions options;
  options.set_run_validator(false);
  std::vector<uint32_t> out;
  if (!opt.Run(spirv.data(), spirv.size(), &out, options)) throw Error("spirv-opt's performance passes failed on a module");
  return out;
}

}  // namespace sc
