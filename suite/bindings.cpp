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
// Both rows find the tree's members by reflection (compare_struct, suite/bindings.h): a field
// meets the member of its name, else the member at its offset, so a tree that names its
// padding otherwise (pad0, reserved) is judged by offset and type, and a layout that differs
// is a finding, never a compile error of the rows' own kernels (issue 26).
// Each checked quantity is one judged value that must be exact; what differs is named in the
// row's findings. tests/test_bindings.cpp holds the same checks on glsl/ to planted slips.
#include <algorithm>
#include <map>

#include "harness/compile/spirv_reflect.h"
#include "harness/registry/declare.h"
#include "harness/vulkan/compute.h"
#include "suite/bindings.h"

namespace sc {

namespace contract {

std::vector<const spirv::Member*> compare_struct(const spirv::Struct& glsl, const std::vector<spirv::FieldLayout>& cpp,
                                                 uint32_t cpp_size, const Check& check) {
  auto named = [](const auto& list, const std::string& name) {
    return std::any_of(list.begin(), list.end(), [&](const auto& x) { return x.name == name; });
  };
  auto at = [](uint32_t offset) { return " at offset " + std::to_string(offset); };
  const std::string prefix = glsl.name + ".";
  std::vector<const spirv::Member*> met(cpp.size(), nullptr);
  for (size_t i = 0; i < cpp.size(); ++i) {
    const auto& f = cpp[i];
    const auto by_name = std::find_if(glsl.members.begin(), glsl.members.end(), [&](const auto& m) { return m.name == f.name; });
    // Not by name: the member at the field's offset, unless a C++ field has the member's name
    // (that field is elsewhere or missing, and this member is its own, checked under its name).
    const auto by_offset = std::find_if(glsl.members.begin(), glsl.members.end(), [&](const spirv::Member& m) {
      return m.offset == f.offset && !named(cpp, m.name);
    });
    const auto m = by_name != glsl.members.end() ? by_name : by_offset;
    if (m == glsl.members.end()) {
      check(-1, f.offset,
            prefix + f.name + ": the C++ field (" + f.type + ", offsetof " + std::to_string(f.offset) +
                ") has no GLSL member of that name or" + at(f.offset));
      continue;
    }
    met[i] = &*m;
    // A member met by offset is named with the field: "GPUInstanceData._padding1 (GLSL pad_b)".
    const std::string what = prefix + f.name + (m == by_name ? "" : " (GLSL " + m->name + ")");
    check(m->offset ? double(*m->offset) : -1, f.offset,
          what + ": GLSL offset " + (m->offset ? std::to_string(*m->offset) : "none") + ", C++ offsetof " +
              std::to_string(f.offset));
    check(m->type == f.type ? 1 : 0, 1, what + ": GLSL type " + m->type + ", the C++ side expects " + f.type);
    check(m->size, f.size, what + ": GLSL size " + std::to_string(m->size) + " bytes, C++ sizeof " + std::to_string(f.size));
  }
  uint32_t end = 0;
  for (const auto& m : glsl.members) {
    end = std::max(end, m.offset.value_or(0) + m.size);
    if (std::find(met.begin(), met.end(), &m) == met.end())
      check(m.offset.value_or(0), -1,
            prefix + m.name + ": the GLSL member" + (m.offset ? at(*m.offset) : std::string(" at offset ?")) +
                " has no C++ field");
  }
  check(end, cpp_size, glsl.name + ": GLSL " + std::to_string(end) + " bytes, C++ sizeof " + std::to_string(cpp_size));
  return met;
}

}  // namespace contract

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
  Check as_check() {
    return [this](double glsl, double cpp, const std::string& finding) { check(glsl, cpp, finding); };
  }

 private:
  Judgement& into_;
  uint64_t next_ = 0;
};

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

// The four structs of the raster-side contract: the GLSL struct, the C++ table and size, and
// the block whose instance (GlobalUBO) or runtime array (the buffers) holds them.
struct Pair {
  const char* glsl;
  std::vector<spirv::FieldLayout> cpp;
  uint32_t size;
  const char* block;
};
std::vector<Pair> raster_pairs() {
  return {{"GlobalUBO", layout_of(global_fields()), sizeof(GlobalUniformData), "GlobalUBO"},
          {"GPUDirectionalLight", layout_of(light_fields()), sizeof(GPUDirectionalLight), "DirectionalLightBuffer"},
          {"GPUMaterialData", layout_of(material_fields()), sizeof(GPUMaterialData), "MaterialBuffer"},
          {"GPUInstanceData", layout_of(instance_fields()), sizeof(GPUInstanceData), "InstanceBuffer"}};
}

// The SPIR-V of the library's own declarations: a kernel that names nothing but the four
// blocks (so that the included files keep them) and reads no member, so that it compiles
// whatever the tree calls its members; glslang writes every declared block's layout.
spirv::Module declarations(const SceneCheck& run) {
  ShaderSource s = run.kernel("contract layout kernel", "layout(local_size_x = 1) in;\nvoid main() {}\n");
  for (const auto& p : raster_pairs()) s.roots.insert(p.block);
  return spirv::Module(run.compiler.compile(s));
}

// Compares each struct (compare_struct) and says how the GLSL side reaches it: the block's
// instance or array member as the tree names them, and per C++ field the member it met where
// that member has the field's type ("" elsewhere: the layout row names it, nothing is read).
// `unread`: the structs of which nothing can be read, with the reason.
struct Raster {
  RasterData::Accesses access;
  std::vector<std::string> unread;
};
Raster compare_raster(const spirv::Module& m, const Check& check) {
  Raster r;
  Access* const into[] = {&r.access.global, &r.access.lights, &r.access.materials, &r.access.instances};
  const auto pairs = raster_pairs();
  for (size_t k = 0; k < pairs.size(); ++k) {
    const Pair& p = pairs[k];
    Access& access = *into[k];
    access.members.assign(p.cpp.size(), "");
    const spirv::Struct* s = m.find_struct(p.glsl);
    if (!s) {
      const std::string finding = std::string(p.glsl) + ": not in the SPIR-V of the library's declarations (renamed?)";
      check(-1, 0, finding);
      r.unread.push_back(finding);
      continue;
    }
    const auto met = compare_struct(*s, p.cpp, p.size, check);
    const spirv::Struct* b = m.find_struct(p.block);
    if (!b || b->members.empty()) {  // the buffer's stride check names it in the layout row
      r.unread.push_back(std::string(p.block) + ": not in the SPIR-V of the library's declarations (renamed?)");
      continue;
    }
    for (size_t i = 0; i < met.size(); ++i)
      if (met[i] && met[i]->type == p.cpp[i].type) access.members[i] = met[i]->name;
    std::string instance;
    for (const auto& v : m.variables())
      if (v.type == p.block) instance = v.name;
    access.array = s != b;
    access.path = access.array ? (instance.empty() ? "" : instance + ".") + b->members[0].name : instance;
  }
  return r;
}

void layout_row(const SceneCheck& run) {
  const spirv::Module m = declarations(run);
  Checks c(run.into);
  compare_raster(m, c.as_check());
  check_stride(c, m, "DirectionalLightBuffer", sizeof(GPUDirectionalLight));
  check_stride(c, m, "MaterialBuffer", sizeof(GPUMaterialData));
  check_stride(c, m, "InstanceBuffer", sizeof(GPUInstanceData));
}

// Each word the GPU read identifies the C++ scalar it came from (every scalar is distinct):
// the judged value is that scalar's index, the reference the index the word should have read.
// Every field is read through the GLSL member the layout row compares it with, as the tree
// names it; one the GLSL side lacks (or has with another type) is the layout row's finding.
void round_trip_row(const SceneRun& run) {
  const RasterData d;
  const Raster raster = compare_raster(declarations(run), [](double, double, const std::string&) {});
  Checks c(run.into);
  // A struct the declarations lack is a finding here as well: nothing of it is read back.
  for (const auto& why : raster.unread) c.check(-1, 0, why + ": nothing of it read back");
  const std::vector<Word> expected = d.words(raster.access);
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


// Reflection alone, no device: judged while a run's device is made (contract_check).
SC_REGISTER_FUNCTION(declare<float(float)>({"check"}, contract_check(layout_row), {
    .function = "GlobalUBO",
    .domain_note = kContractNote,
    .id = "contract_layout",
}));

SC_REGISTER_FUNCTION(declare<float(float)>({"word"}, contract_row(round_trip_row), {
    .function = "GlobalUBO",
    .domain_note = kContractNote,
    .id = "contract_round_trip",
}));

}  // namespace
}  // namespace sc
