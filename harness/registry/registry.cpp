#include "harness/registry/registry.h"

#include <fnmatch.h>

#include <algorithm>
#include <sstream>

#include "harness/compile/glsl_source.h"
#include "harness/core/error.h"
#include "harness/registry/placement.h"

namespace sc {

int FunctionUnderTest::input_width() const {
  int w = 0;
  for (const auto& p : params) w += components_of(p.type);
  return w;
}

int FunctionUnderTest::output_width() const { return components_of(result); }

std::vector<std::string> FunctionUnderTest::input_names() const {
  std::vector<std::string> names;
  static const char* xyzw[] = {".x", ".y", ".z", ".w"};
  for (const auto& p : params) {
    const int n = components_of(p.type);
    for (int c = 0; c < n; ++c) names.push_back(n == 1 ? p.name : p.name + xyzw[c]);
  }
  return names;
}

Registry& Registry::global() {
  static Registry r;
  return r;
}

void Registry::add(FunctionUnderTest f) {
  for (const auto& g : functions_)
    if (g.name() == f.name()) throw Error("function under test registered twice: " + f.name());
  functions_.push_back(std::move(f));
}

namespace {

std::vector<std::string> patterns_of(const std::string& filter) {
  std::vector<std::string> patterns;
  std::stringstream s(filter);
  for (std::string p; std::getline(s, p, ',');)
    if (!p.empty()) patterns.push_back(p);
  return patterns;
}

// A declaration the library does not judge (it lacks it, or places it in error) has no file
// there, and might have been any file's: a pattern that names a file of the library selects it
// too, and the run says why it is not judged. So `run --filter common/brdf.glsl` still
// reports a function removed from that file, and a gate over the file fails on it.
bool matches(const std::string& p, const FunctionUnderTest& f, const Compiler& library) {
  if (fnmatch(p.c_str(), f.name().c_str(), 0) == 0 || fnmatch(p.c_str(), f.function.c_str(), 0) == 0) return true;
  const std::string file = placed_file(f, library);
  if (!file.empty()) return fnmatch(p.c_str(), file.c_str(), 0) == 0;
  for (const auto& [name, defs] : library.library_index().all())
    for (const auto& d : defs)
      if (fnmatch(p.c_str(), d.file.c_str(), 0) == 0) return true;
  return false;
}

}  // namespace

std::vector<const FunctionUnderTest*> Registry::match(const std::string& filter, const Compiler& library) const {
  const auto patterns = patterns_of(filter);
  std::vector<const FunctionUnderTest*> out;
  for (const auto& f : functions_) {
    bool hit = patterns.empty();
    for (const auto& p : patterns) hit = hit || matches(p, f, library);
    if (hit) out.push_back(&f);
  }
  return out;
}

std::vector<std::string> Registry::unmatched(const std::string& filter, const Compiler& library) const {
  std::vector<std::string> out;
  for (const auto& p : patterns_of(filter))
    if (std::none_of(functions_.begin(), functions_.end(), [&](const auto& f) { return matches(p, f, library); }))
      out.push_back(p);
  return out;
}

const FunctionUnderTest* Registry::find(const std::string& id) const {
  for (const auto& f : functions_)
    if (f.name() == id) return &f;
  return nullptr;
}

const GeneratedKernel& FunctionUnderTest::kernel() const {
  if (const GeneratedKernel* k = generated()) return *k;
  throw Error(name() + " runs its own scenes: it has no generated kernel");
}

namespace {
// The kernel text of a scene function or a contract row only stands for its includes.
const GeneratedKernel& kernel_or_none(const FunctionUnderTest& f) {
  static const GeneratedKernel none;
  const GeneratedKernel* k = f.generated();
  return k ? *k : none;
}

// A declaration names no file: a kernel is made of the placed declaration.
void require_placed(const FunctionUnderTest& f) {
  if (f.file.empty())
    throw Error(f.name() + " is not placed in a library: its kernels are made from place() (harness/registry/placement.h)");
}

}  // namespace

KernelInterface FunctionUnderTest::kernel_interface() const {
  require_placed(*this);
  const GeneratedKernel& k = kernel_or_none(*this);
  return {function, file, params, result, includes, k.call, k.preamble, defines, generated() == nullptr};
}

ShaderSource SceneCheck::kernel(const std::string& name, const std::string& body) const {
  require_placed(f);
  std::string text = "#version 460\n";
  for (const auto& inc : f.includes) text += "#include \"" + inc + "\"\n";
  text += "#include \"" + f.file + "\"\n" + body;
  ShaderSource s{name, text, Stage::compute, f.defines};
  s.roots = identifiers_of(body);
  return s;
}

std::set<std::string> FunctionUnderTest::kernel_roots() const {
  const GeneratedKernel& k = kernel_or_none(*this);
  std::set<std::string> roots = identifiers_of(k.call + "\n" + k.preamble);
  roots.insert(function);
  return roots;
}

ShaderSource kernel_shader(const FunctionUnderTest& f, bool strict, HarnessBindings io) {
  ShaderSource s{(strict ? "strict kernel " : "kernel ") + f.name(), kernel_source(f, strict, io), Stage::compute, {}};
  s.roots = f.kernel_roots();
  return s;
}

std::string kernel_source(const FunctionUnderTest& f, bool strict, HarnessBindings io) {
  KernelInterface k = f.kernel_interface();
  k.io = io;
  return generated_kernel(k, strict ? KernelStage::strict_compute : KernelStage::compute);
}

HarnessBindings harness_bindings(const FunctionUnderTest& f, const Compiler& compiler) {
  return free_harness_bindings(compiler.declared_bindings(kernel_source(f)));
}

std::string raygen_kernel_source(const FunctionUnderTest& f) { return generated_kernel(f.kernel_interface(), KernelStage::raygen); }

}  // namespace sc
