// The CPU-GPU contract of common/bindings.glsl as rows of `shaderconf run`, judged on the
// library the run is given (issue 14): the renderer's GlobalUBO grows while the C++ side
// (reference/common/bindings.h, the renderer's scene_data.h and material_system.h) may not, and
// a run on that tree must fail and name the fields that differ. Two rows, each placed in the
// file that declares GlobalUBO:
//   contract_layout      reflection of the SPIR-V glslang writes for the library's own
//                        declarations: every member's Offset, type and size, each block's size
//                        and each runtime array's ArrayStride, against offsetof and sizeof;
//   contract_round_trip  the GPU: each C++ struct filled with a distinct value per scalar,
//                        uploaded as its raw bytes and read back field by field through the
//                        library's declarations.
// Each checked quantity is one judged value that must be exact; what differs is named in the
// row's findings. tests/test_bindings.cpp holds the same checks on glsl/ to planted slips.
#include <map>

#include "harness/compile/spirv_reflect.h"
#include "harness/registry/declare.h"
#include "harness/vulkan/compute.h"
#include "suite/bindings.h"

namespace sc {
namespace {

using namespace contract;

// One exact value per check: the GLSL side's number against the C++ side's; a mismatch is a
// failed value and a finding that names it.
class Checks {
 public:
  explicit Checks(Judgement& into) : into_(into) {}
  void check(double glsl, double cpp, const std::string& finding) {
    const float in[1] = {float(next_)};
    if (glsl == cpp) {
      ++next_;
      into_.record_exact();
      return;
    }
    into_.record(next_++, 0, in, 1, float(glsl), cpp, AllowedFloats{float(cpp), float(cpp), false});
    into_.findings.push_back(finding);
  }

 private:
  Judgement& into_;
  uint64_t next_ = 0;
};

// Every C++ field against the member of that name, then every GLSL member the C++ side lacks,
// then the size of the whole (GLSL: the end of its last member).
void check_struct(Checks& c, const spirv::Struct& glsl, const std::vector<spirv::FieldLayout>& cpp,
                  uint32_t cpp_size) {
  const std::string prefix = glsl.name + ".";
  for (const auto& f : cpp) {
    const auto m = std::find_if(glsl.members.begin(), glsl.members.end(), [&](const spirv::Member& x) { return x.name == f.name; });
    if (m == glsl.members.end()) {
      c.check(-1, f.offset, prefix + f.name + ": the C++ field (offsetof " + std::to_string(f.offset) + ") has no GLSL member of that name");
      continue;
    }
    const double offset = m->offset ? double(*m->offset) : -1;
    c.check(offset, f.offset,
            prefix + f.name + ": GLSL offset " + (m->offset ? std::to_string(*m->offset) : "none") + ", C++ offsetof " +
                std::to_string(f.offset));
    c.check(m->type == f.type ? 1 : 0, 1, prefix + f.name + ": GLSL type " + m->type + ", the C++ side expects " + f.type);
    c.check(m->size, f.size,
            prefix + f.name + ": GLSL size " + std::to_string(m->size) + " bytes, C++ sizeof " + std::to_string(f.size));
  }
  uint32_t end = 0;
  for (const auto& m : glsl.members) {
    end = std::max(end, m.offset.value_or(0) + m.size);
    if (std::none_of(cpp.begin(), cpp.end(), [&](const spirv::FieldLayout& f) { return f.name == m.name; }))
      c.check(m.offset.value_or(0), -1,
              prefix + m.name + ": the GLSL member at offset " + (m.offset ? std::to_string(*m.offset) : "?") +
                  " has no C++ field");
  }
  c.check(end, cpp_size, glsl.name + ": GLSL " + std::to_string(end) + " bytes, C++ sizeof " + std::to_string(cpp_size));
}

// A runtime array of structs in a buffer block: its ArrayStride against sizeof.
void check_stride(Checks& c, const spirv::Module& m, const char* block, uint32_t cpp_size) {
  const spirv::Struct* b = m.find_struct(block);
  const uint32_t stride = b && b->members.size() == 1 ? b->members[0].array_stride : 0;
  c.check(stride, cpp_size,
          std::string(block) + ": array stride " + std::to_string(stride) + " bytes, C++ sizeof " + std::to_string(cpp_size));
}

// Where the copy kernel writes: the lowest free binding of set 3 in the judged library.
HarnessBindings copy_output(const SceneRun& run) {
  return free_harness_bindings(run.compiler.declared_bindings(run.kernel("bindings", "").text));
}

void layout_row(const SceneRun& run) {
  const auto spirv = run.compiler.compile(run.kernel("contract layout kernel", copy_kernel_body(RasterData().words(), copy_output(run))));
  const spirv::Module m(spirv);
  Checks c(run.into);
  struct Pair {
    const char* glsl;
    std::vector<spirv::FieldLayout> cpp;
    uint32_t size;
  };
  const Pair pairs[] = {{"GlobalUBO", layout_of(global_fields()), sizeof(GlobalUniformData)},
                        {"GPUDirectionalLight", layout_of(light_fields()), sizeof(GPUDirectionalLight)},
                        {"GPUMaterialData", layout_of(material_fields()), sizeof(GPUMaterialData)},
                        {"GPUInstanceData", layout_of(instance_fields()), sizeof(GPUInstanceData)}};
  for (const auto& p : pairs) {
    const spirv::Struct* s = m.find_struct(p.glsl);
    if (!s) {
      c.check(-1, 0, std::string(p.glsl) + ": not in the SPIR-V of the library's declarations (renamed?)");
      continue;
    }
    check_struct(c, *s, p.cpp, p.size);
  }
  check_stride(c, m, "DirectionalLightBuffer", sizeof(GPUDirectionalLight));
  check_stride(c, m, "MaterialBuffer", sizeof(GPUMaterialData));
  check_stride(c, m, "InstanceBuffer", sizeof(GPUInstanceData));
}

// Each word the GPU read identifies the C++ scalar it came from (every scalar is distinct):
// the judged value is that scalar's index, the reference the index the word should have read.
void round_trip_row(const SceneRun& run) {
  const RasterData d;
  const std::vector<Word> expected = d.words();
  const HarnessBindings io = copy_output(run);
  const auto spirv = run.compiler.compile(run.kernel("contract round-trip kernel", copy_kernel_body(expected, io)));
  std::vector<Buffer> buffers;
  std::vector<BufferBinding> bindings;
  const auto uploads = d.uploads();
  buffers.reserve(uploads.size() + 1);
  for (const auto& u : uploads) {
    buffers.push_back(u.uniform ? uniform_buffer(run.ctx, u.bytes.size())
                                : Buffer(run.ctx, u.bytes.size(), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT));
    std::memcpy(buffers.back().data(), u.bytes.data(), u.bytes.size());
    bindings.push_back({u.binding, &buffers.back(), u.uniform, 0});
  }
  buffers.push_back(storage_buffer<uint32_t>(run.ctx, expected.size()));
  for (auto& x : buffers.back().as<uint32_t>()) x = 0xfefefefeu;
  bindings.push_back({io.in, &buffers.back(), false, io.set});
  ComputeKernel k(run.ctx, "contract round trip", spirv, bindings, 0, 1);
  k.run(1);
  std::map<uint32_t, size_t> index_of;
  for (size_t i = 0; i < expected.size(); ++i) index_of.emplace(expected[i].cpp, i);
  const auto gpu = buffers.back().as<uint32_t>();
  Checks c(run.into);
  for (size_t i = 0; i < expected.size(); ++i) {
    const auto it = index_of.find(gpu[i]);
    char bits[64];
    std::snprintf(bits, sizeof bits, ": GPU read 0x%08x, C++ wrote 0x%08x", gpu[i], expected[i].cpp);
    c.check(it == index_of.end() ? -1.0 : double(it->second), double(i),
            expected[i].glsl + bits + (it == index_of.end() ? std::string(" (no field's bits)")
                                                             : " (the bits of " + expected[it->second].glsl + ")"));
  }
}

const char* const kContractNote =
    "GlobalUBO (std140) and the lights, materials and instances buffers (std430, two elements each) of set 0, "
    "against reference/common/bindings.h; one exact value per checked quantity, findings name what differs";

SC_REGISTER_FUNCTION(Signature<float(float)>::declare({
    .function = "GlobalUBO",
    .file = "common/bindings.glsl",
    .domain_note = kContractNote,
    .id = "contract_layout",
    .scene = layout_row,
    .contract = true,
}, {"check"}));

SC_REGISTER_FUNCTION(Signature<float(float)>::declare({
    .function = "GlobalUBO",
    .file = "common/bindings.glsl",
    .domain_note = kContractNote,
    .id = "contract_round_trip",
    .scene = round_trip_row,
    .contract = true,
}, {"word"}));

}  // namespace
}  // namespace sc
