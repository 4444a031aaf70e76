#include "harness/compile/spirv_reflect.h"

#include <algorithm>
#include <map>
#include <sstream>

#include <spirv-tools/libspirv.hpp>

#include "harness/core/error.h"
#include "harness/core/warnings.h"

namespace sc::spirv {

namespace {

// The opcodes and decorations read here (SPIR-V 1.6 specification, sections 3.32 and 3.20).
enum Op : uint32_t {
  OpName = 5, OpMemberName = 6,
  OpTypeVoid = 19, OpTypeBool = 20, OpTypeInt = 21, OpTypeFloat = 22, OpTypeVector = 23,
  OpTypeMatrix = 24, OpTypeImage = 25, OpTypeSampler = 26, OpTypeSampledImage = 27,
  OpTypeArray = 28, OpTypeRuntimeArray = 29, OpTypeStruct = 30, OpTypePointer = 32,
  OpConstant = 43, OpSpecConstant = 50, OpVariable = 59, OpDecorate = 71,
  OpMemberDecorate = 72, OpTypeAccelerationStructureKHR = 5341,
};
enum Decoration : uint32_t {
  Block = 2, RowMajor = 4, ArrayStride = 6, MatrixStride = 7, Binding = 33,
  DescriptorSet = 34, Offset = 35,
};
constexpr uint32_t kMagic = 0x07230203u;

struct Type {
  uint32_t op = 0;
  std::vector<uint32_t> operands;  // the instruction's words after the result id
};

struct MemberDecorations {
  std::optional<uint32_t> offset;
  uint32_t matrix_stride = 0;
  bool row_major = false;
};

// A literal string: UTF-8 bytes packed little-endian into words, NUL-terminated, starting at
// words[i]; `end` is one past the instruction.
std::string literal_string(std::span<const uint32_t> words, size_t i, size_t end) {
  std::string s;
  for (; i < end; ++i)
    for (int b = 0; b < 4; ++b) {
      const char c = char((words[i] >> (8 * b)) & 0xffu);
      if (c == '\0') return s;
      s += c;
    }
  return s;  // unterminated: take what there is
}

class Reader {
 public:
  std::map<uint32_t, Type> types;
  std::map<uint32_t, std::string> names;
  std::map<std::pair<uint32_t, uint32_t>, std::string> member_names;
  std::map<uint32_t, std::map<uint32_t, std::vector<uint32_t>>> decorations;  // id -> dec -> literals
  std::map<std::pair<uint32_t, uint32_t>, MemberDecorations> member_decorations;
  std::map<uint32_t, uint32_t> constants;  // 32-bit integer constants (array lengths)
  struct Var { uint32_t id, pointer_type, storage_class; };
  std::vector<Var> vars;
  std::vector<uint32_t> struct_order;

  void read(std::span<const uint32_t> words) {
    if (words.size() < 5) throw Error("SPIR-V: " + std::to_string(words.size()) + " words, shorter than the 5-word header");
    if (words[0] != kMagic) {
      std::ostringstream s;
      s << "SPIR-V: word 0 is 0x" << std::hex << words[0] << ", not the magic number 0x07230203";
      throw Error(s.str());
    }
    size_t i = 5;
    while (i < words.size()) {
      const uint32_t count = words[i] >> 16, op = words[i] & 0xffffu;
      if (count == 0) throw Error("SPIR-V: instruction at word " + std::to_string(i) + " has a word count of 0");
      if (i + count > words.size())
        throw Error("SPIR-V: instruction at word " + std::to_string(i) + " (opcode " + std::to_string(op) +
                    ", " + std::to_string(count) + " words) runs past the end of the module (" +
                    std::to_string(words.size()) + " words)");
      const size_t end = i + count;
      auto w = [&](size_t k) {  // operand k (1-based after the opcode word), checked
        if (i + k >= end)
          throw Error("SPIR-V: instruction at word " + std::to_string(i) + " (opcode " + std::to_string(op) +
                      ") lacks operand " + std::to_string(k));
        return words[i + k];
      };
      switch (op) {
        case OpName: names[w(1)] = literal_string(words, i + 2, end); break;
        case OpMemberName: member_names[{w(1), w(2)}] = literal_string(words, i + 3, end); break;
        case OpDecorate: {
          std::vector<uint32_t> lits(words.begin() + long(i) + 3, words.begin() + long(end));
          (void)w(2);
          decorations[w(1)][w(2)] = std::move(lits);
          break;
        }
        case OpMemberDecorate: {
          MemberDecorations& d = member_decorations[{w(1), w(2)}];
          const uint32_t dec = w(3);
          if (dec == Offset) d.offset = w(4);
          else if (dec == MatrixStride) d.matrix_stride = w(4);
          else if (dec == RowMajor) d.row_major = true;
          break;
        }
        case OpTypeVoid: case OpTypeBool: case OpTypeInt: case OpTypeFloat: case OpTypeVector:
        case OpTypeMatrix: case OpTypeImage: case OpTypeSampler: case OpTypeSampledImage:
        case OpTypeArray: case OpTypeRuntimeArray: case OpTypeStruct: case OpTypePointer:
        case OpTypeAccelerationStructureKHR: {
          Type t;
          t.op = op;
          t.operands.assign(words.begin() + long(i) + 2, words.begin() + long(end));
          types[w(1)] = std::move(t);
          if (op == OpTypeStruct) struct_order.push_back(w(1));
          break;
        }
        case OpConstant: case OpSpecConstant: constants[w(2)] = w(3); break;
        case OpVariable: vars.push_back({w(2), w(1), w(3)}); break;
        default: break;
      }
      i = end;
    }
  }

  const Type* type(uint32_t id) const {
    const auto it = types.find(id);
    return it == types.end() ? nullptr : &it->second;
  }
  uint32_t decoration(uint32_t id, uint32_t dec, uint32_t fallback = 0) const {
    const auto it = decorations.find(id);
    if (it == decorations.end()) return fallback;
    const auto d = it->second.find(dec);
    return d == it->second.end() || d->second.empty() ? fallback : d->second[0];
  }
  bool has_decoration(uint32_t id, uint32_t dec) const {
    const auto it = decorations.find(id);
    return it != decorations.end() && it->second.count(dec);
  }

  SC_GCC12_FALSE_POSITIVES_BEGIN
  std::string spell(uint32_t id) const {
    const Type* t = type(id);
    if (!t) return "?" + std::to_string(id);
    const auto& o = t->operands;
    auto at = [&](size_t k) { return k < o.size() ? o[k] : 0u; };
    switch (t->op) {
      case OpTypeVoid: return "void";
      case OpTypeBool: return "bool";
      case OpTypeInt: {
        const uint32_t width = at(0);
        const bool is_signed = at(1) != 0;
        if (width == 32) return is_signed ? "int" : "uint";
        return std::string(is_signed ? "int" : "uint") + std::to_string(width) + "_t";
      }
      case OpTypeFloat:
        return at(0) == 32 ? "float" : at(0) == 64 ? "double" : "float" + std::to_string(at(0)) + "_t";
      case OpTypeVector: return vector_prefix(at(0)) + std::to_string(at(1));
      case OpTypeMatrix: {
        const Type* col = type(at(0));
        const uint32_t rows = col && col->operands.size() > 1 ? col->operands[1] : 0, cols = at(1);
        const std::string p = col && !col->operands.empty() && spell(col->operands[0]) == "double" ? "dmat" : "mat";
        return cols == rows ? p + std::to_string(cols) : p + std::to_string(cols) + "x" + std::to_string(rows);
      }
      case OpTypeArray: case OpTypeRuntimeArray: {
        std::string dims;
        uint32_t cur = id;
        for (const Type* a = t; a && (a->op == OpTypeArray || a->op == OpTypeRuntimeArray); a = type(cur)) {
          if (a->op == OpTypeRuntimeArray) dims += "[]";
          else {
            const auto c = constants.find(a->operands.size() > 1 ? a->operands[1] : 0);
            dims += c == constants.end() ? "[?]" : "[" + std::to_string(c->second) + "]";
          }
          cur = a->operands.empty() ? 0 : a->operands[0];
        }
        return spell(cur) + dims;
      }
      case OpTypeStruct: {
        const auto n = names.find(id);
        return n == names.end() ? "struct%" + std::to_string(id) : n->second;
      }
      case OpTypePointer: return spell(at(1));
      case OpTypeSampler: return "sampler";
      case OpTypeImage: return image_name(*t, "image");
      case OpTypeSampledImage: {
        const Type* img = type(at(0));
        return img ? image_name(*img, "sampler") : "sampler?";
      }
      case OpTypeAccelerationStructureKHR: return "accelerationStructureEXT";
    }
    return "?";
  }
  SC_GCC12_FALSE_POSITIVES_END

  std::string vector_prefix(uint32_t component) const {
    const std::string c = spell(component);
    if (c == "float") return "vec";
    if (c == "double") return "dvec";
    if (c == "int") return "ivec";
    if (c == "uint") return "uvec";
    if (c == "bool") return "bvec";
    if (c == "uint64_t") return "u64vec";
    if (c == "int64_t") return "i64vec";
    return c + "vec";
  }

  // OpTypeImage: sampled type, Dim, Depth, Arrayed, MS, Sampled, format.
  std::string image_name(const Type& img, const std::string& kind) const {
    const auto& o = img.operands;
    if (o.size() < 6) return kind + "?";
    static const char* dims[] = {"1D", "2D", "3D", "Cube", "2DRect", "Buffer", "SubpassInput"};
    const std::string sampled = spell(o[0]);
    const std::string prefix = sampled == "int" ? "i" : sampled == "uint" ? "u" : "";
    return prefix + kind + (o[1] < 7 ? dims[o[1]] : "?") + (o[4] ? "MS" : "") + (o[3] ? "Array" : "") +
           (o[2] == 1 ? "Shadow" : "");
  }

  uint32_t size_of(uint32_t id, uint32_t matrix_stride, bool row_major) const {
    const Type* t = type(id);
    if (!t) return 0;
    const auto& o = t->operands;
    auto at = [&](size_t k) { return k < o.size() ? o[k] : 0u; };
    switch (t->op) {
      case OpTypeBool: return 4;
      case OpTypeInt: case OpTypeFloat: return at(0) / 8;
      case OpTypeVector: return at(1) * size_of(at(0), 0, false);
      case OpTypeMatrix: {
        const Type* col = type(at(0));
        const uint32_t rows = col && col->operands.size() > 1 ? col->operands[1] : 0, cols = at(1);
        if (matrix_stride == 0) return cols * size_of(at(0), 0, false);
        return (row_major ? rows : cols) * matrix_stride;
      }
      case OpTypeArray: {
        const auto c = constants.find(at(1));
        const uint32_t n = c == constants.end() ? 0 : c->second;
        const uint32_t stride = decoration(id, ArrayStride);
        return n * (stride ? stride : size_of(at(0), matrix_stride, row_major));
      }
      case OpTypeStruct: {
        uint32_t end = 0;
        for (uint32_t m = 0; m < o.size(); ++m) {
          const auto d = member_decorations.find({id, m});
          const MemberDecorations md = d == member_decorations.end() ? MemberDecorations{} : d->second;
          end = std::max(end, md.offset.value_or(0) + size_of(o[m], md.matrix_stride, md.row_major));
        }
        return end;
      }
      default: return 0;  // runtime arrays, opaque types
    }
  }
};

}  // namespace

bool Struct::has_layout() const {
  return std::all_of(members.begin(), members.end(), [](const Member& m) { return m.offset.has_value(); });
}

Module::Module(std::span<const uint32_t> words) {
  Reader r;
  r.read(words);
  for (uint32_t id : r.struct_order) {
    const Type& t = r.types.at(id);
    Struct s;
    s.id = id;
    const auto n = r.names.find(id);
    if (n != r.names.end()) s.name = n->second;
    s.block = r.has_decoration(id, Block);
    for (uint32_t m = 0; m < t.operands.size(); ++m) {
      Member mem;
      const auto mn = r.member_names.find({id, m});
      if (mn != r.member_names.end()) mem.name = mn->second;
      const uint32_t tid = t.operands[m];
      mem.type = r.spell(tid);
      const auto d = r.member_decorations.find({id, m});
      if (d != r.member_decorations.end()) {
        mem.offset = d->second.offset;
        mem.matrix_stride = d->second.matrix_stride;
        mem.row_major = d->second.row_major;
      }
      if (const Type* mt = r.type(tid); mt && (mt->op == OpTypeArray || mt->op == OpTypeRuntimeArray))
        mem.array_stride = r.decoration(tid, ArrayStride);
      mem.size = r.size_of(tid, mem.matrix_stride, mem.row_major);
      s.members.push_back(std::move(mem));
    }
    structs_.push_back(std::move(s));
  }
  for (const auto& v : r.vars) {
    Variable var;
    var.id = v.id;
    const auto n = r.names.find(v.id);
    if (n != r.names.end()) var.name = n->second;
    var.type = r.spell(v.pointer_type);
    var.storage_class = v.storage_class;
    if (r.has_decoration(v.id, DescriptorSet)) var.set = r.decoration(v.id, DescriptorSet);
    if (r.has_decoration(v.id, Binding)) var.binding = r.decoration(v.id, Binding);
    variables_.push_back(std::move(var));
  }
}

const Struct* Module::find_struct(const std::string& name) const {
  for (const auto& s : structs_)
    if (s.name == name && s.has_layout()) return &s;
  return nullptr;
}

const Variable* Module::find_binding(uint32_t set, uint32_t binding) const {
  for (const auto& v : variables_)
    if (v.set == set && v.binding == binding) return &v;
  return nullptr;
}

std::string compare_layout(const Struct& glsl, const std::vector<FieldLayout>& cpp) {
  const std::string prefix = glsl.name + ".";
  for (const auto& f : cpp) {
    const auto it = std::find_if(glsl.members.begin(), glsl.members.end(),
                                 [&](const Member& m) { return m.name == f.name; });
    if (it == glsl.members.end()) return prefix + f.name + ": the C++ field has no GLSL member of that name";
    if (!it->offset) return prefix + f.name + ": the GLSL member has no Offset decoration";
    if (*it->offset != f.offset)
      return prefix + f.name + ": GLSL offset " + std::to_string(*it->offset) + ", C++ offsetof " +
             std::to_string(f.offset);
    if (it->type != f.type) return prefix + f.name + ": GLSL type " + it->type + ", C++ side expects " + f.type;
    if (it->size != f.size)
      return prefix + f.name + ": GLSL size " + std::to_string(it->size) + " bytes, C++ sizeof " +
             std::to_string(f.size);
  }
  for (const auto& m : glsl.members)
    if (std::none_of(cpp.begin(), cpp.end(), [&](const FieldLayout& f) { return f.name == m.name; }))
      return prefix + m.name + ": GLSL member at offset " + (m.offset ? std::to_string(*m.offset) : "?") +
             " has no C++ field";
  return "";
}

std::string validate_vulkan_1_2(std::span<const uint32_t> words) {
  spvtools::SpirvTools tools(SPV_ENV_VULKAN_1_2);
  std::string messages;
  tools.SetMessageConsumer([&](spv_message_level_t, const char*, const spv_position_t& pos, const char* m) {
    messages += "word " + std::to_string(pos.index) + ": " + m + "\n";
  });
  if (tools.Validate(words.data(), words.size())) return "";
  return messages.empty() ? "invalid (the validator gave no message)" : messages;
}

}  // namespace sc::spirv
