#include "harness/registry/derived_declarations.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <variant>

#include "harness/compile/glsl_source.h"
#include "harness/compile/library_index.h"
#include "harness/registry/placement.h"

namespace sc {

namespace {

struct Shape {
  enum Scalar { floating, signed_int, unsigned_int, boolean } scalar;
  int width;
};

std::optional<Shape> shape_of(const std::string& t) {
  static const std::map<std::string, Shape> shapes = {
      {"float", {Shape::floating, 1}},     {"vec2", {Shape::floating, 2}},      {"vec3", {Shape::floating, 3}},
      {"vec4", {Shape::floating, 4}},      {"int", {Shape::signed_int, 1}},     {"ivec2", {Shape::signed_int, 2}},
      {"ivec3", {Shape::signed_int, 3}},   {"ivec4", {Shape::signed_int, 4}},   {"uint", {Shape::unsigned_int, 1}},
      {"uvec2", {Shape::unsigned_int, 2}}, {"uvec3", {Shape::unsigned_int, 3}}, {"uvec4", {Shape::unsigned_int, 4}},
      {"bool", {Shape::boolean, 1}}};
  const auto it = shapes.find(t);
  if (it == shapes.end()) return std::nullopt;
  return it->second;
}

std::string float_type(int width) { return width == 1 ? "float" : "vec" + std::to_string(width); }

struct Signature {
  std::string result;
  std::vector<std::pair<std::string, std::string>> params;  // type, name
};

// The signature of the definition of `function` at `line` of `text`, or why it has none a
// generated kernel can call.
std::variant<Signature, std::string> signature_of(const std::vector<GlslToken>& t, const std::string& function, int line) {
  for (size_t i = 1; i + 1 < t.size(); ++i) {
    if (t[i].text != function || t[i].line != line || t[i + 1].text != "(") continue;
    Signature s;
    s.result = t[i - 1].text;
    const size_t close = closing_bracket(t, i + 1);
    if (close >= t.size()) return std::string("its parameter list does not close");
    std::vector<std::string> words;
    const auto flush = [&]() -> std::optional<std::string> {
      if (words.empty()) return std::nullopt;
      if (words.size() == 1 && words[0] == "void") return std::nullopt;
      for (const auto& w : words)
        if (w == "out" || w == "inout") return "an " + w + " parameter (a declaration with a wrapper can judge it)";
      // Qualifiers that change nothing a generated kernel passes: const, in, precision.
      std::vector<std::string> rest;
      for (const auto& w : words)
        if (w != "const" && w != "in" && w != "highp" && w != "mediump" && w != "lowp" && w != "precise") rest.push_back(w);
      if (rest.size() != 2) return "a parameter the generated kernel cannot pass (" + rest.front() + " ...)";
      s.params.emplace_back(rest[0], rest[1]);
      words.clear();
      return std::nullopt;
    };
    for (size_t k = i + 2; k < close; ++k) {
      if (t[k].text == ",") {
        if (auto why = flush()) return *why;
      } else if (t[k].text == "[") {
        return std::string("an array parameter");
      } else {
        words.push_back(t[k].text);
      }
    }
    if (auto why = flush()) return *why;
    return s;
  }
  return std::string("its definition was not found at line " + std::to_string(line));
}

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}
bool has_any(const std::string& name, std::initializer_list<const char*> parts) {
  for (const char* p : parts)
    if (name.find(p) != std::string::npos) return true;
  return false;
}
bool is_any(const std::string& name, std::initializer_list<const char*> names) {
  for (const char* p : names)
    if (name == p) return true;
  return false;
}

// A parameter's domain, before it has a size.
struct ParamKind {
  enum Kind { unit_vector, range, full, integers } kind = full;
  double lo = 0, hi = 0;  // range, integers
  std::string why;        // for the note: "a cosine", "shaderconf.json"
};

ParamKind kind_of(const Shape& shape, const std::string& original_name) {
  const std::string n = lower(original_name);
  if (shape.scalar == Shape::boolean) return {ParamKind::integers, 0, 1, "a bool"};
  if (shape.scalar != Shape::floating) {
    if (has_any(n, {"cascade", "index", "idx", "layer", "level", "lod", "slot"})) return {ParamKind::integers, 0, 3, "an index"};
    if (has_any(n, {"pixel", "texel", "coord"})) return {ParamKind::integers, 0, 1023, "a pixel"};
    if (shape.scalar == Shape::unsigned_int) return {ParamKind::integers, 0, 16777215, "a uint"};
    return {ParamKind::integers, -8388608, 8388608, "an int"};
  }
  if (shape.width > 1 && (is_any(n, {"n", "v", "l", "h", "wi", "wo", "ve"}) ||
                          has_any(n, {"dir", "normal", "tangent", "rotation"})))
    return {ParamKind::unit_vector, 0, 0, "a direction"};
  if (has_any(n, {"dot", "cos", "rough", "alpha", "metal", "rand", "offset"}) ||
      is_any(n, {"a2", "u", "v", "xi", "t"}))
    return {ParamKind::range, 0, 1, "a cosine, roughness or random number"};
  return {ParamKind::full, 0, 0, "a float"};
}

// n floats of the whole finite float line, each with both signs: the special values (0, 1,
// the smallest denormal, a denormal, the smallest and largest normal floats) and a geometric
// sweep over every binade, 2^-149 .. 2^128. No infinity or NaN: precision.md guarantees them
// only for core operations under SignedZeroInfNanPreserve, and for no built-in. Sets there are sound since the
// Interval type bounds what a re-associated product's partial results may do (interval.h,
// "Partial results"): overflow, where possible, makes the set anything, and a flushed
// denormal partial product is charged 2^-126 times what multiplies it later. (With the
// axis at the whole line and without those two rules, shadow_disk_tap's a*b at
// sample_point.x = -FLT_MAX overflowed before * 0 and lavapipe returned NaN where the set
// was {0}; at sample_point.y = 2^-126 the H100 flushed 2^-126 * 0.99 before * 8e7.)
std::vector<float> wide_axis(size_t n) {
  std::vector<float> v = {0.0f, 1.0f, 0x1p-149f, 0x1p-130f, 0x1p-126f, std::numeric_limits<float>::max()};
  const size_t sweep = n > 2 * v.size() ? (n - 2 * v.size()) / 2 : 0;
  for (size_t k = 0; k < sweep; ++k) {
    const double e = -149.0 + 277.0 * (double(k) + 0.5) / double(sweep);  // 2^-149 .. 2^128
    v.push_back(float(std::exp2(e) * 0.75));  // < 2^128 * 0.75: finite
  }
  std::vector<float> out;
  for (float x : v) {
    out.push_back(x);
    out.push_back(-x);  // -0 too: a sign a function may read (copysign, atan2)
  }
  auto bits = [](float x) { return std::bit_cast<uint32_t>(x); };
  std::sort(out.begin(), out.end(), [&](float a, float b) { return a < b || (a == b && bits(a) > bits(b)); });
  out.erase(std::unique(out.begin(), out.end(), [&](float a, float b) { return bits(a) == bits(b); }), out.end());
  return out;
}

// `width` components per row, each an independent fixed shuffle of `axis` (the first in order).
Factor rows_of_axis(const std::vector<float>& axis, int width, uint32_t seed) {
  const size_t n = axis.size();
  Factor f{width, std::vector<float>(n * size_t(width))};
  for (int c = 0; c < width; ++c) {
    std::vector<size_t> perm(n);
    for (size_t i = 0; i < n; ++i) perm[i] = i;
    uint64_t state = (uint64_t(seed) << 8) + uint64_t(c);
    for (size_t i = n; c > 0 && i > 1; --i) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      std::swap(perm[i - 1], perm[size_t((state >> 33) % i)]);
    }
    for (size_t i = 0; i < n; ++i) f.values[i * size_t(width) + size_t(c)] = axis[perm[i]];
  }
  return f;
}

Factor unit_vectors(int width, size_t n) {
  Factor f{width, {}};
  for (size_t i = 0; i < n; ++i) {
    if (width == 2) {
      const double a = 2 * M_PI * double(i) / double(n);
      f.values.insert(f.values.end(), {float(std::cos(a)), float(std::sin(a))});
      continue;
    }
    // A Fibonacci spiral of the sphere (evenly spread, no pole clustering); a vec4 gets w = 0.
    const double z = 1.0 - (2.0 * double(i) + 1.0) / double(n), r = std::sqrt(1.0 - z * z);
    const double phi = M_PI * (3.0 - std::sqrt(5.0)) * double(i);
    f.values.insert(f.values.end(), {float(r * std::cos(phi)), float(r * std::sin(phi)), float(z)});
    if (width == 4) f.values.push_back(0.0f);
  }
  return f;
}

Factor factor_of(const ParamKind& k, int width, size_t n, uint32_t seed) {
  switch (k.kind) {
    case ParamKind::unit_vector: return unit_vectors(width, n);
    case ParamKind::range:
      return rows_of_axis(k.lo == 0 && k.hi == 1 ? unit_axis(n) : uniform_axis(float(k.lo), float(k.hi), n), width, seed);
    case ParamKind::full: return rows_of_axis(wide_axis(n), width, seed);
    case ParamKind::integers: {
      std::vector<float> v;
      const double span = k.hi - k.lo;
      const size_t m = size_t(std::min<double>(double(n), span + 1));
      for (size_t i = 0; i < m; ++i) v.push_back(float(k.lo + std::round(span * double(i) / double(std::max<size_t>(m - 1, 1)))));
      v.erase(std::unique(v.begin(), v.end()), v.end());
      return rows_of_axis(v, width, seed);
    }
  }
  return {};
}

// Points per factor so that their product is about kDerivedOnlySamples; a factor with fewer
// values (an index, a bool) leaves more to the others.
std::vector<size_t> points_per_factor(const std::vector<ParamKind>& kinds) {
  std::vector<size_t> n(kinds.size(), 0);
  double budget = double(kDerivedOnlySamples);
  size_t open = 0;
  for (size_t i = 0; i < kinds.size(); ++i) {
    const double span = kinds[i].hi - kinds[i].lo + 1;
    if (kinds[i].kind == ParamKind::integers && span <= 64) {
      n[i] = size_t(span);
      budget /= span;
    } else {
      ++open;
    }
  }
  const size_t each = open ? size_t(std::max(2.0, std::floor(std::pow(std::max(budget, 1.0), 1.0 / double(open))))) : 0;
  for (size_t i = 0; i < kinds.size(); ++i)
    if (n[i] == 0) n[i] = each;
  return n;
}

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string range_text(double lo, double hi) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "[%g, %g]", lo, hi);
  return buf;
}

}  // namespace

DerivedDeclarations declarations_from_code(const Compiler& compiler, const std::vector<FunctionUnderTest>& declared) {
  DerivedDeclarations out;
  std::set<std::string> covered;
  for (const auto& f : declared) covered.insert(f.function);
  const LibraryConfig& config = compiler.library_config();
  // Each file read and tokenised once, however many of its functions are declared here: a
  // run's start waits for this (shadow.glsl was read four times, pt_sampling.glsl five).
  std::map<std::filesystem::path, std::vector<GlslToken>> tokens_of;
  for (const auto& [name, defs] : compiler.library_index().all()) {
    if (covered.count(name) || defs.empty() || config.excluded.count(name)) continue;
    const LibraryIndex::Definition& d = defs.front();
    const auto refuse = [&](const std::string& why) { out.refused.push_back({name, d.file, why, d.line}); };
    const std::filesystem::path path = compiler.library_root() / d.file;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
      refuse("its file is outside the library root (an include directory)");
      continue;
    }
    auto tokens = tokens_of.find(path);
    if (tokens == tokens_of.end()) tokens = tokens_of.emplace(path, glsl_tokens(read_text(path))).first;
    const auto parsed = signature_of(tokens->second, name, d.line);
    if (const auto* why = std::get_if<std::string>(&parsed)) {
      refuse(*why);
      continue;
    }
    const Signature& sig = std::get<Signature>(parsed);
    if (sig.params.empty()) {
      // Nothing for the inputs to vary, and a kernel with no input buffer to bind: a constant
      // is left to a declaration that says what it should be.
      refuse("no parameters (a constant)");
      continue;
    }
    const auto result = shape_of(sig.result);
    if (!result) {
      refuse(sig.result == "void" ? "no result (void)" : "a result of type " + sig.result);
      continue;
    }
    FunctionUnderTest f;
    f.function = f.id = name;
    f.file = d.file;
    std::vector<ParamKind> kinds;
    std::vector<Shape> shapes;
    std::string args, refused;
    const auto overrides = config.domains.find(name);
    for (const auto& [type, pname] : sig.params) {
      const auto shape = shape_of(type);
      if (!shape) {
        refused = "a parameter of type " + type + " (" + pname + ")";
        break;
      }
      ParamKind k = kind_of(*shape, pname);
      if (overrides != config.domains.end())
        if (const auto o = overrides->second.find(pname); o != overrides->second.end()) {
          const auto& od = o->second;
          k = od.kind == LibraryConfig::ParamDomain::range ? ParamKind{shape->scalar == Shape::floating ? ParamKind::range : ParamKind::integers, od.lo, od.hi, "shaderconf.json"}
              : od.kind == LibraryConfig::ParamDomain::unit_vector ? ParamKind{ParamKind::unit_vector, 0, 0, "shaderconf.json"}
                                                                    : ParamKind{ParamKind::full, 0, 0, "shaderconf.json"};
        }
      // The kernel reads floats: an integer or bool argument is converted from the float that
      // holds it exactly (an integer below 2^24 in magnitude).
      f.params.push_back({float_type(shape->width), pname});
      const std::string arg = shape->scalar == Shape::floating  ? pname
                              : shape->scalar == Shape::boolean ? "(" + pname + " != 0.0)"
                                                                : type + "(" + pname + ")";
      args += (args.empty() ? "" : ", ") + arg;
      kinds.push_back(k);
      shapes.push_back(*shape);
    }
    if (!refused.empty()) {
      refuse(refused);
      continue;
    }
    if (overrides != config.domains.end())
      for (const auto& [pname, od] : overrides->second)
        if (std::none_of(sig.params.begin(), sig.params.end(), [&](const auto& p) { return p.second == pname; }))
          refused = "shaderconf.json's domains." + name + " names " + pname + ", which is not a parameter";
    if (!refused.empty()) {
      refuse(refused);
      continue;
    }
    f.result = float_type(result->width);
    const std::string call = name + "(" + args + ")";
    GeneratedKernel kernel;  // no port: judge, values and prepare stay empty
    kernel.call = result->scalar == Shape::floating ? call : float_type(result->width) + "(" + call + ")";
    const std::vector<size_t> n = points_per_factor(kinds);
    std::string note = "from the signature:";
    std::vector<Factor> factors;
    for (size_t i = 0; i < kinds.size(); ++i) {
      factors.push_back(factor_of(kinds[i], shapes[i].width, n[i], uint32_t(i + 1)));
      const ParamKind& k = kinds[i];
      note += std::string(i ? "," : "") + " " + sig.params[i].second + " " +
              (k.kind == ParamKind::unit_vector ? "unit vectors"
               : k.kind == ParamKind::full      ? "the float line"
                                                : range_text(k.lo, k.hi)) +
              " (" + k.why + ", " + std::to_string(factors.back().rows()) + " values)";
    }
    f.domain_note = note;
    kernel.domain = [factors] { return Domain(factors); };
    // What its file's declarations run with: prerequisites, defines, the bound data; of
    // several, the one whose data sets the most bytes (shadow.glsl's select_cascade_1_cascade
    // uploads one cascade's matrix, shadow_distance_fade four: cascade 0..3 should meet four).
    const FunctionUnderTest* sibling = nullptr;
    size_t richest = 0;
    for (const auto& g : declared) {
      const GeneratedKernel* k = g.generated();
      if (!k || placed_file(g, compiler) != d.file) continue;
      size_t set = 0;
      if (k->bound)
        for (const BoundData& b : k->bound()) set += size_t(std::count_if(b.bytes.begin(), b.bytes.end(), [](std::byte x) { return x != std::byte{0}; }));
      if (!sibling || set > richest) sibling = &g, richest = set;
    }
    if (sibling) {
      f.includes = sibling->includes;
      f.defines = sibling->defines;
      kernel.bound = sibling->kernel().bound;
    }
    f.kind = std::move(kernel);
    out.functions.push_back(std::move(f));
  }
  return out;
}

}  // namespace sc
