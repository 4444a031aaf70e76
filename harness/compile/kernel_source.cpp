#include "harness/compile/kernel_source.h"

#include <sstream>

#include "harness/core/error.h"

namespace sc {

int components_of(const std::string& t) {
  if (t == "float") return 1;
  if (t == "vec2") return 2;
  if (t == "vec3") return 3;
  if (t == "vec4") return 4;
  throw Error("unsupported GLSL type in a function under test: " + t);
}

HarnessBindings free_harness_bindings(const std::set<std::pair<uint32_t, uint32_t>>& declared) {
  HarnessBindings b;
  uint32_t next = 0;
  auto free_one = [&] {
    while (declared.count({b.set, next})) ++next;
    return next++;
  };
  b.in = free_one();
  b.out = free_one();
  return b;
}

// The kernel of a function in one of two stages: a compute shader of 256-wide workgroups, or
// a ray-generation shader with one launch index per sample (index = x + y * launch width).
// Everything else (inputs, call, outputs, push constants) is the same text.
std::string generated_kernel(const KernelInterface& f, KernelStage stage) {
  const bool raygen = stage == KernelStage::raygen, strict = stage == KernelStage::strict_compute;
  std::ostringstream s;
  s << "#version 460\n";
  if (raygen) s << "#extension GL_EXT_ray_tracing : require\n";
  for (const auto& [name, value] : f.defines) s << "#define " << name << " " << value << "\n";
  if (f.stands_for_includes) {  // its kernels are its own; this unit stands for what they include
    for (const auto& inc : f.includes) s << "#include \"" << inc << "\"\n";
    s << "#include \"" << f.file << "\"\nvoid main() {}\n";
    return s.str();
  }
  int win = 0;
  for (const auto& p : f.params) win += components_of(p.type);
  const int wout = components_of(f.result);
  if (strict)  // capability SignedZeroInfNanPreserve (4466), execution mode 4461, 32-bit floats
    s << "#extension GL_EXT_spirv_intrinsics : require\n"
      << "spirv_execution_mode(capabilities = [4466], 4461, 32);\n";
  for (const auto& inc : f.includes) s << "#include \"" << inc << "\"\n";
  s << "#include \"" << f.file << "\"\n";
  if (!f.preamble.empty()) s << f.preamble << "\n";
  if (!raygen) s << "layout(local_size_x = 256) in;\n";
  s << "layout(std430, set = " << f.io.set << ", binding = " << f.io.in << ") readonly buffer ScInputs { float sc_in[]; };\n"
    << "layout(std430, set = " << f.io.set << ", binding = " << f.io.out << ") writeonly buffer ScOutputs { float sc_out[]; };\n"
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

}  // namespace sc
