#include "harness/compile/glsl_source.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <deque>

#include "harness/core/warnings.h"

namespace sc {
namespace {

bool ident_start(char c) { return std::isalpha((unsigned char)c) || c == '_'; }
bool ident_char(char c) { return std::isalnum((unsigned char)c) || c == '_'; }
bool digit(char c) { return std::isdigit((unsigned char)c) != 0; }

const char* const kOps3[] = {"<<=", ">>="};
const char* const kOps2[] = {"<=", ">=", "==", "!=", "&&", "||", "^^", "++", "--", "+=", "-=",
                             "*=", "/=", "%=", "&=", "|=", "^=", "<<", ">>"};

bool is(const std::vector<GlslToken>& t, size_t i, const char* text) { return i < t.size() && t[i].text == text; }

// The groups of `#if 0` / `#if 1` (and `false` / `true`), the one way a library disables code
// that the text alone decides (GLSL 4.60 section 3.3: the preprocessor of C++). A definition in a dead
// group is never compiled: listing it in `coverage` or mutating it would count code no driver
// sees (issue 26). Every other condition (#ifdef, #if defined(...), expressions) depends on
// the defines of the kernel that includes the file, so its groups stay live: both sides of
// an include guard or a stage switch are real code.
class ConstantConditionals {
 public:
  // One directive's text, after the '#'.
  void directive(std::string d) {
    for (char& c : d)
      if (c == '\\' || c == '\n' || c == '\r' || c == '\t') c = ' ';
    if (const auto comment = d.find("//"); comment != std::string::npos) d.resize(comment);
    if (const auto comment = d.find("/*"); comment != std::string::npos) d.resize(comment);
    const auto word_begin = d.find_first_not_of(' ');
    if (word_begin == std::string::npos) return;
    const auto word_end = d.find(' ', word_begin);
    const std::string word = d.substr(word_begin, word_end - word_begin);
    const auto arg_begin = word_end == std::string::npos ? std::string::npos : d.find_first_not_of(' ', word_end);
    std::string arg = arg_begin == std::string::npos ? "" : d.substr(arg_begin);
    arg.erase(arg.find_last_not_of(' ') + 1);
    const int value = arg == "0" || arg == "false" ? 0 : arg == "1" || arg == "true" ? 1 : -1;
    if (word == "if" || word == "ifdef" || word == "ifndef") {
      groups_.push_back(word == "if" && value >= 0 ? Group{true, value == 1, value == 1} : Group{});
    } else if (groups_.empty()) {
      return;  // an #else or #endif without its #if: glslang reports it
    } else if (word == "elif") {
      Group& g = groups_.back();
      if (!g.constant) return;  // unknown condition: every group live
      if (g.taken) g.live = false;
      else if (value >= 0) g.live = g.taken = value == 1;
      else g = Group{};  // from here on it depends on the kernel
    } else if (word == "else") {
      Group& g = groups_.back();
      if (g.constant) g.live = !g.taken;
    } else if (word == "endif") {
      groups_.pop_back();
    }
  }
  bool dead() const {
    return std::any_of(groups_.begin(), groups_.end(), [](const Group& g) { return !g.live; });
  }

 private:
  struct Group {
    bool constant = false;  // decided by a literal
    bool live = true;       // this group's code is compiled
    bool taken = false;     // a constant group before it (or this one) was live
  };
  std::vector<Group> groups_;
};

}  // namespace

size_t closing_bracket(const std::vector<GlslToken>& t, size_t open) {
  const std::string o = t[open].text, c = o == "(" ? ")" : o == "{" ? "}" : "]";
  int depth = 0;
  for (size_t i = open; i < t.size(); ++i) {
    if (t[i].text == o) ++depth;
    else if (t[i].text == c && --depth == 0) return i;
  }
  return t.size();
}

std::vector<GlslToken> glsl_tokens(const std::string& t) {
  std::vector<GlslToken> out;
  ConstantConditionals conditionals;
  size_t i = 0;
  int line = 1;
  bool line_start = true;
  while (i < t.size()) {
    const char c = t[i], n = i + 1 < t.size() ? t[i + 1] : '\0';
    if (c == '\n') {
      ++line, ++i, line_start = true;
      continue;
    }
    if (c == ' ' || c == '\t' || c == '\r') {
      ++i;
      continue;
    }
    if (c == '/' && n == '/') {
      while (i < t.size() && t[i] != '\n') ++i;
      continue;
    }
    if (c == '/' && n == '*') {
      i += 2;
      while (i + 1 < t.size() && !(t[i] == '*' && t[i + 1] == '/')) line += t[i++] == '\n';
      i += 2;
      continue;
    }
    if (c == '#' && line_start) {  // a preprocessor line, with its continuations
      const size_t begin = i;
      while (i < t.size() && t[i] != '\n') {
        if (t[i] == '\\' && i + 1 < t.size() && t[i + 1] == '\n') ++line, ++i;
        ++i;
      }
      conditionals.directive(t.substr(begin + 1, i - begin - 1));
      continue;
    }
    if (conditionals.dead()) {  // inside `#if 0`: never compiled, so neither defined nor mutated
      while (i < t.size() && t[i] != '\n') ++i;
      continue;
    }
    line_start = false;
    GlslToken tok;
    tok.offset = i;
    tok.line = line;
    if (ident_start(c)) {
      while (i < t.size() && ident_char(t[i])) ++i;
      tok.kind = GlslToken::identifier;
    } else if (digit(c) || (c == '.' && digit(n))) {
      tok.kind = GlslToken::number;
      if (c == '0' && (n == 'x' || n == 'X')) {
        i += 2;
        while (i < t.size() && std::isxdigit((unsigned char)t[i])) ++i;
      } else {
        while (i < t.size() && digit(t[i])) ++i;
        if (i < t.size() && t[i] == '.') {
          ++i;
          while (i < t.size() && digit(t[i])) ++i;
        }
        if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
          size_t j = i + 1;
          if (j < t.size() && (t[j] == '+' || t[j] == '-')) ++j;
          if (j < t.size() && digit(t[j])) {
            i = j;
            while (i < t.size() && digit(t[i])) ++i;
          }
        }
      }
      while (i < t.size() && (t[i] == 'u' || t[i] == 'U' || t[i] == 'f' || t[i] == 'F' || t[i] == 'l' || t[i] == 'L')) ++i;
    } else {
      size_t len = 1;
      for (const char* op : kOps3)
        if (t.compare(i, 3, op) == 0) len = 3;
      if (len == 1)
        for (const char* op : kOps2)
          if (t.compare(i, 2, op) == 0) len = 2;
      i += len;
    }
    tok.text = t.substr(tok.offset, i - tok.offset);
    out.push_back(std::move(tok));
  }
  return out;
}

std::vector<GlslFunction> glsl_functions(const std::vector<GlslToken>& t, const std::string& file) {
  std::vector<GlslFunction> out;
  int depth = 0;
  for (size_t i = 0; i < t.size(); ++i) {
    if (t[i].text == "}") {
      --depth;
      continue;
    }
    if (t[i].text != "{") continue;
    if (depth != 0 || i == 0 || t[i - 1].text != ")") {
      ++depth;  // a block, struct or initialiser
      continue;
    }
    // `name(...) {`: back to the '(' that matches the ')'.
    size_t j = i - 1;
    for (int pd = 0;; --j) {
      if (t[j].text == ")") ++pd;
      else if (t[j].text == "(" && --pd == 0) break;
      if (j == 0) break;
    }
    const size_t close = closing_bracket(t, i);
    if (j > 0 && t[j - 1].kind == GlslToken::identifier) {
      GlslFunction f;
      f.name = t[j - 1].text;
      f.file = file;
      f.line = t[j - 1].line;
      f.body_begin = i + 1;
      f.body_end = close;
      for (size_t k = i + 1; k < close; ++k) {
        if (t[k].kind == GlslToken::identifier) f.names.insert(t[k].text);
        if (t[k].kind == GlslToken::identifier && is(t, k + 1, "(") && t[k].text != "if" && t[k].text != "for" &&
            t[k].text != "while" && t[k].text != "switch" && t[k].text != "return")
          f.calls.insert(t[k].text);
      }
      out.push_back(std::move(f));
    }
    i = close;  // depth stays 0 after the body's closing brace
  }
  return out;
}

std::vector<GlslDeclaration> glsl_declarations(const std::vector<GlslToken>& t) {
  std::vector<GlslDeclaration> out;
  int depth = 0;
  for (size_t i = 0; i < t.size(); ++i) {
    if (t[i].text == "}") --depth;
    if (t[i].text != "{") continue;
    if (depth++ == 0 && i >= 2 && t[i - 1].kind == GlslToken::identifier &&
        (t[i - 2].text == "struct" || t[i - 2].text == "uniform" || t[i - 2].text == "buffer"))
      out.push_back({t[i - 1].text, t[i - 1].line});
  }
  return out;
}

CallGraph call_graph(const std::vector<GlslFunction>& functions) {
  CallGraph g;
  for (const auto& f : functions) {
    g.calls[f.name];  // every defined function, even a leaf
    g.names[f.name].insert(f.names.begin(), f.names.end());
  }
  for (const auto& f : functions)
    for (const auto& c : f.calls)
      if (g.calls.count(c) && c != f.name) g.calls[f.name].insert(c);
  return g;
}

std::set<std::string> CallGraph::reachable(const std::set<std::string>& roots) const {
  std::set<std::string> seen;
  std::deque<std::string> todo;
  for (const auto& r : roots)
    if (calls.count(r) && seen.insert(r).second) todo.push_back(r);
  while (!todo.empty()) {
    const std::string f = todo.front();
    todo.pop_front();
    for (const auto& c : calls.at(f))
      if (seen.insert(c).second) todo.push_back(c);
  }
  return seen;
}

std::map<std::string, std::string> CallGraph::stage_only_uses(const std::set<std::string>& roots) const {
  // GLSL 4.60 and GL_EXT_ray_tracing: the built-in variables and functions a compute shader
  // does not have. Fragment: the derivatives and the fragment's own inputs and outputs;
  // vertex: the vertex's; ray tracing: the launch, ray and hit built-ins and the ray calls.
  static const std::map<std::string, std::string> kStageOnly = [] {
    std::map<std::string, std::string> m;
    for (const char* n : {"gl_FragCoord", "gl_FrontFacing", "gl_PointCoord", "gl_SampleID", "gl_SamplePosition",
                          "gl_SampleMaskIn", "gl_SampleMask", "gl_HelperInvocation", "gl_FragDepth", "dFdx", "dFdy",
                          "fwidth", "dFdxFine", "dFdyFine", "dFdxCoarse", "dFdyCoarse", "fwidthFine", "fwidthCoarse",
                          "interpolateAtCentroid", "interpolateAtSample", "interpolateAtOffset", "discard"})
      m[n] = "fragment";
    for (const char* n : {"gl_VertexIndex", "gl_InstanceIndex", "gl_BaseVertex", "gl_BaseInstance", "gl_DrawID"})
      m[n] = "vertex";
    for (const char* n : {"gl_LaunchIDEXT", "gl_LaunchSizeEXT", "gl_InstanceCustomIndexEXT", "gl_GeometryIndexEXT",
                          "gl_WorldRayOriginEXT", "gl_WorldRayDirectionEXT", "gl_ObjectRayOriginEXT",
                          "gl_ObjectRayDirectionEXT", "gl_RayTminEXT", "gl_RayTmaxEXT", "gl_HitTEXT", "gl_HitKindEXT",
                          "gl_ObjectToWorldEXT", "gl_WorldToObjectEXT", "gl_ObjectToWorld3x4EXT",
                          "gl_WorldToObject3x4EXT", "gl_IncomingRayFlagsEXT", "traceRayEXT", "reportIntersectionEXT",
                          "ignoreIntersectionEXT", "terminateRayEXT", "executeCallableEXT"})
      m[n] = "ray-tracing";
    return m;
  }();
  std::map<std::string, std::string> out;
  for (const auto& f : reachable(roots))
    if (const auto it = names.find(f); it != names.end())
      for (const auto& n : it->second)
        if (const auto s = kStageOnly.find(n); s != kStageOnly.end()) out.emplace(n, s->second);
  return out;
}

std::set<std::string> identifiers_of(const std::string& glsl) {
  std::set<std::string> out;
  for (const auto& t : glsl_tokens(glsl))
    if (t.kind == GlslToken::identifier) out.insert(t.text);
  return out;
}

std::string keep_only_functions(const std::string& text, const std::set<std::string>& keep) {
  static const std::set<std::string> kStageOnly = {"rayPayloadEXT",    "rayPayloadInEXT",   "hitAttributeEXT",
                                                   "callableDataEXT",  "callableDataInEXT", "shaderRecordEXT",
                                                   "rayPayloadNV",     "hitAttributeNV"};
  const std::vector<GlslToken> t = glsl_tokens(text);
  struct Span {
    size_t begin, end;  // token indices, inclusive
  };
  std::vector<Span> blank;
  std::set<std::string> used = keep;  // and the identifiers of the kept functions
  struct Global {
    Span span;
    bool stage_only = false, resource = false;
    std::set<std::string> names;  // what a resource declares: block, instance, members, variable
  };
  std::vector<Global> globals;
  size_t start = 0;
  for (size_t i = 0; i < t.size(); ++i) {
    const std::string& x = t[i].text;
    if (x == ";") {
      Global g{{start, i}};
      int parens = 0, braces = 0;
      for (size_t k = start; k < i; ++k) {
        const std::string& y = t[k].text;
        g.stage_only = g.stage_only || kStageOnly.count(y);
        parens += (y == "(") - (y == ")");
        braces += (y == "{") - (y == "}");
        if (parens == 0 && braces == 0 && (y == "uniform" || y == "buffer")) g.resource = true;
        // A declared name: an identifier followed by '{' (the block), ';', '[', '=' or ','
        // (a variable, a member or the instance), outside the layout's parentheses.
        const std::string& next = t[k + 1].text;  // k + 1 <= i: the ';' at worst
        if (parens == 0 && t[k].kind == GlslToken::identifier &&
            (next == "{" || next == ";" || next == "[" || next == "=" || next == ","))
          g.names.insert(y);
      }
      globals.push_back(g);
      start = i + 1;
    } else if (x == "{") {
      const size_t close = closing_bracket(t, i);
      if (i > 0 && t[i - 1].text == ")") {  // a function definition: `type name(...) {...}`
        size_t open = i - 1;
        for (int d = 0;; --open) {
          if (t[open].text == ")") ++d;
          else if (t[open].text == "(" && --d == 0) break;
          if (open == 0) break;
        }
        const std::string name = open > 0 ? t[open - 1].text : "";
        if (keep.count(name)) {
          for (size_t k = i; k < close && k < t.size(); ++k)
            if (t[k].kind == GlslToken::identifier) used.insert(t[k].text);
        } else {
          blank.push_back({start, std::min(close, t.size() - 1)});
        }
        i = close;
        start = close + 1;
      } else {
        i = close;  // a struct or block body: the statement ends at its ';'
      }
    }
  }
  for (const Global& g : globals) {
    const bool named = std::any_of(g.names.begin(), g.names.end(), [&](const std::string& n) { return used.count(n) > 0; });
    if (g.stage_only || (g.resource && !named)) blank.push_back(g.span);
  }
  std::string out = text;
  // Which characters lie on a preprocessor line (kept: an #endif blanked would unbalance).
  std::vector<bool> directive(text.size(), false);
  for (size_t line = 0; line < text.size();) {
    size_t end = text.find('\n', line);
    if (end == std::string::npos) end = text.size();
    const size_t first = text.find_first_not_of(" \t", line);
    if (first != std::string::npos && first < end && text[first] == '#')
      std::fill(directive.begin() + long(line), directive.begin() + long(end), true);
    line = end + 1;
  }
  for (const Span& s : blank) {
    if (s.begin >= t.size() || s.begin > s.end) continue;
    const size_t from = t[s.begin].offset, to = t[s.end].offset + t[s.end].text.size();
    for (size_t k = from; k < to && k < out.size(); ++k)
      if (out[k] != '\n' && !directive[k]) out[k] = ' ';
  }
  return out;
}

std::set<std::string> preprocessor_identifiers(const std::string& text) {
  std::set<std::string> out;
  for (size_t line = 0; line < text.size();) {
    size_t end = line;
    while (end < text.size() && text[end] != '\n') end += text[end] == '\\' && end + 1 < text.size() ? 2 : 1;
    const size_t first = text.find_first_not_of(" \t", line);
    if (first != std::string::npos && first < end && text[first] == '#')
      for (const auto& t : glsl_tokens(text.substr(first + 1, end - first - 1)))
        if (t.kind == GlslToken::identifier) out.insert(t.text);
    line = end + 1;
  }
  return out;
}

namespace {

// sampler2D, usampler2DArray, samplerCubeShadow, image2D, textureBuffer, sampler, ...: a
// prefix, then nothing, a dimension, Cube, Buffer or Shadow.
bool is_opaque_type(const std::string& name) {
  for (const std::string prefix : {"sampler", "isampler", "usampler", "texture", "itexture", "utexture", "image", "iimage",
                                   "uimage"}) {
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string rest = name.substr(prefix.size());
    if (rest.empty() || digit(rest[0]) || rest.rfind("Cube", 0) == 0 || rest.rfind("Buffer", 0) == 0 ||
        rest.rfind("Shadow", 0) == 0)
      return true;
  }
  return false;
}

}  // namespace

SC_GCC12_FALSE_POSITIVES_BEGIN  // -Wrestrict in the inlined string insert (warnings.h)
std::string fixed_descriptor_arrays(const std::string& text) {
  const std::vector<GlslToken> t = glsl_tokens(text);
  std::string out = text;
  std::vector<size_t> inserts;  // offsets of the ']' of an unsized opaque array
  int depth = 0;
  size_t start = 0;
  for (size_t i = 0; i < t.size(); ++i) {
    const std::string& x = t[i].text;
    if (x == "{") ++depth;
    else if (x == "}") --depth;
    else if (x == "nonuniformEXT") std::fill(out.begin() + long(t[i].offset), out.begin() + long(t[i].offset + x.size()), ' ');
    if (depth != 0) continue;
    if (x == "}") start = i + 1;
    if (x != ";") continue;
    bool uniform = false, opaque = false;
    for (size_t k = start; k < i; ++k) {
      uniform = uniform || t[k].text == "uniform";
      opaque = opaque || (t[k].kind == GlslToken::identifier && is_opaque_type(t[k].text));
    }
    if (uniform && opaque && i >= 2 && t[i - 1].text == "]" && t[i - 2].text == "[") inserts.push_back(t[i - 1].offset);
    start = i + 1;
  }
  // From the back, so that earlier offsets stay valid.
  for (auto it = inserts.rbegin(); it != inserts.rend(); ++it) out.insert(*it, std::to_string(kBindlessElements));
  return out;
}
SC_GCC12_FALSE_POSITIVES_END

std::set<std::pair<uint32_t, uint32_t>> declared_bindings(const std::string& text) {
  std::set<std::pair<uint32_t, uint32_t>> out;
  const std::vector<GlslToken> t = glsl_tokens(text);
  for (size_t i = 0; i + 1 < t.size(); ++i) {
    if (t[i].text != "layout" || t[i + 1].text != "(") continue;
    const size_t close = closing_bracket(t, i + 1);
    long set = 0, binding = -1;
    for (size_t k = i + 2; k + 2 < close + 1 && k + 2 < t.size(); ++k)
      if (t[k + 1].text == "=" && t[k + 2].kind == GlslToken::number) {
        if (t[k].text == "set") set = std::strtol(t[k + 2].text.c_str(), nullptr, 0);
        if (t[k].text == "binding") binding = std::strtol(t[k + 2].text.c_str(), nullptr, 0);
      }
    if (binding >= 0 && set >= 0) out.insert({uint32_t(set), uint32_t(binding)});
    i = close;
  }
  return out;
}

}  // namespace sc
