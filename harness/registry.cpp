#include "harness/registry.h"

#include <fnmatch.h>

#include <algorithm>
#include <sstream>

#include "harness/error.h"

namespace sc {

int components_of(const std::string& t) {
  if (t == "float") return 1;
  if (t == "vec2") return 2;
  if (t == "vec3") return 3;
  if (t == "vec4") return 4;
  throw Error("unsupported GLSL type in a function under test: " + t);
}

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

bool matches(const std::string& p, const FunctionUnderTest& f) {
  return fnmatch(p.c_str(), f.name().c_str(), 0) == 0 || fnmatch(p.c_str(), f.function.c_str(), 0) == 0 ||
         fnmatch(p.c_str(), f.file.c_str(), 0) == 0;
}

}  // namespace

std::vector<const FunctionUnderTest*> Registry::match(const std::string& filter) const {
  const auto patterns = patterns_of(filter);
  std::vector<const FunctionUnderTest*> out;
  for (const auto& f : functions_) {
    bool hit = patterns.empty();
    for (const auto& p : patterns) hit = hit || matches(p, f);
    if (hit) out.push_back(&f);
  }
  return out;
}

std::vector<std::string> Registry::unmatched(const std::string& filter) const {
  std::vector<std::string> out;
  for (const auto& p : patterns_of(filter))
    if (std::none_of(functions_.begin(), functions_.end(), [&](const auto& f) { return matches(p, f); }))
      out.push_back(p);
  return out;
}

const FunctionUnderTest* Registry::find(const std::string& id) const {
  for (const auto& f : functions_)
    if (f.name() == id) return &f;
  return nullptr;
}

namespace {

// The kernel of a function in one of two stages: a compute shader of 256-wide workgroups, or
// a ray-generation shader with one launch index per sample (index = x + y * launch width).
// Everything else (inputs, call, outputs, push constants) is the same text.
std::string generated_kernel(const FunctionUnderTest& f, bool strict, bool raygen) {
  std::ostringstream s;
  s << "#version 460\n";
  if (raygen) s << "#extension GL_EXT_ray_tracing : require\n";
  for (const auto& [name, value] : f.defines) s << "#define " << name << " " << value << "\n";
  if (f.scene) {  // its kernels are its own; this unit stands for what they include
    for (const auto& inc : f.includes) s << "#include \"" << inc << "\"\n";
    s << "#include \"" << f.file << "\"\nvoid main() {}\n";
    return s.str();
  }
  const int win = f.input_width(), wout = f.output_width();
  if (strict)  // capability SignedZeroInfNanPreserve (4466), execution mode 4461, 32-bit floats
    s << "#extension GL_EXT_spirv_intrinsics : require\n"
      << "spirv_execution_mode(capabilities = [4466], 4461, 32);\n";
  for (const auto& inc : f.includes) s << "#include \"" << inc << "\"\n";
  s << "#include \"" << f.file << "\"\n";
  if (!f.preamble.empty()) s << f.preamble << "\n";
  if (!raygen) s << "layout(local_size_x = 256) in;\n";
  s << "layout(std430, set = " << kHarnessSet << ", binding = 0) readonly buffer ScInputs { float sc_in[]; };\n"
    << "layout(std430, set = " << kHarnessSet << ", binding = 1) writeonly buffer ScOutputs { float sc_out[]; };\n"
    << "layout(push_constant) uniform ScPush { uint base; uint count; } sc_push;\n"
    << "void main() {\n";
  if (raygen)
    s << "    uint sc_i = gl_LaunchIDEXT.x + gl_LaunchIDEXT.y * gl_LaunchSizeEXT.x;\n";
  else
    s << "    uint sc_i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * 256u;\n";
  s << "    if (sc_i >= sc_push.count) return;\n"
    << "    sc_i += sc_push.base;\n";
  int off = 0;
  for (const auto& p : f.params) {
    const int n = components_of(p.type);
    s << "    " << p.type << " " << p.name << " = " << p.type << "(";
    for (int c = 0; c < n; ++c)
      s << (c ? ", " : "") << "sc_in[sc_i * " << win << "u + " << off + c << "u]";
    s << ");\n";
    off += n;
  }
  std::string call = f.call;
  if (call.empty()) {
    call = f.function + "(";
    for (size_t i = 0; i < f.params.size(); ++i) call += (i ? ", " : "") + f.params[i].name;
    call += ")";
  }
  s << "    " << f.result << " sc_r = " << call << ";\n";
  static const char* xyzw[] = {".x", ".y", ".z", ".w"};
  for (int c = 0; c < wout; ++c)
    s << "    sc_out[sc_i * " << wout << "u + " << c << "u] = sc_r" << (wout == 1 ? "" : xyzw[c]) << ";\n";
  s << "}\n";
  return s.str();
}

}  // namespace

std::string kernel_source(const FunctionUnderTest& f, bool strict) { return generated_kernel(f, strict, false); }

std::string raygen_kernel_source(const FunctionUnderTest& f) { return generated_kernel(f, false, true); }

}  // namespace sc
