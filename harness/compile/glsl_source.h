// GLSL source as tokens and function definitions: what the mutations (harness/mutate), the
// location of functions in a library (library_index.h) and JUnit's line numbers read. Text
// only; comments and preprocessor lines are skipped, and so is the code of `#if 0` groups (and
// `#else` of `#if 1`), which no kernel compiles; every other conditional's groups are kept.
#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace sc {

struct GlslToken {
  enum Kind { identifier, number, punct } kind = punct;
  std::string text;
  size_t offset = 0;  // in the file's text
  int line = 1;
};

// The tokens of a GLSL text without comments, preprocessor lines and `#if 0` groups (those are
// not mutated, nor indexed as definitions).
std::vector<GlslToken> glsl_tokens(const std::string& text);

struct GlslFunction {
  std::string name, file;  // file: library-relative
  int line = 0;            // of the name
  size_t body_begin = 0, body_end = 0;  // token indices of the body, between its braces
  std::set<std::string> calls;          // identifiers of the body followed by '('
  std::set<std::string> names;          // every identifier of the body
};

// The function definitions of a file: a `name(...)` followed by `{` at brace depth 0.
std::vector<GlslFunction> glsl_functions(const std::vector<GlslToken>& tokens, const std::string& file);

// The named blocks and structs a file declares (`struct X {`, `uniform X {`, `buffer X {`, at
// the top level): where a contract row finds the declaration it checks.
struct GlslDeclaration {
  std::string name;
  int line = 0;
};
std::vector<GlslDeclaration> glsl_declarations(const std::vector<GlslToken>& tokens);

// The library's functions and who calls whom, over every file.
struct CallGraph {
  std::map<std::string, std::set<std::string>> calls;  // function name -> library functions it calls
  std::map<std::string, std::set<std::string>> names;  // function name -> identifiers of its bodies
  // Every library function reachable from `roots` (the roots included where defined).
  std::set<std::string> reachable(const std::set<std::string>& roots) const;
  // The built-ins that only some shader stages have (gl_FragCoord, dFdx, traceRayEXT, ...)
  // which the functions reachable from `roots` use, each with the stages that have it
  // ("fragment", "ray-tracing"): a compute kernel cannot call such a function.
  std::map<std::string, std::string> stage_only_uses(const std::set<std::string>& roots) const;
};
CallGraph call_graph(const std::vector<GlslFunction>& functions);

// The identifiers of a GLSL fragment (a call expression or a preamble): the roots a function
// under test's kernel calls.
std::set<std::string> identifiers_of(const std::string& glsl);

// The text with every function definition not named in `keep` blanked, the global
// declarations only a ray-tracing stage may have (rayPayloadEXT, hitAttributeEXT, ...), and
// every resource declaration (uniform, buffer: a block, a texture array, an acceleration
// structure) of which no name -- block, instance, member or variable -- is in `keep` or used
// by a kept function: the kernel of one function is then made of that function and what it
// uses, and compiles as compute even where its file also holds stage-only code
// (rt/pt_common.glsl in the renderer) or declarations the device cannot create. `keep` holds
// the kept functions and every other name the kernel's own text and the library's macros
// use. Blanked text becomes spaces, newlines and preprocessor lines stay, so a message still
// names the right line.
std::string keep_only_functions(const std::string& text, const std::set<std::string>& keep);

// The identifiers of the text's preprocessor lines (#define bodies): a macro may name a
// function or a buffer that no function body names.
std::set<std::string> preprocessor_identifiers(const std::string& text);

// The (set, binding) of every layout qualifier of the text that names a binding (set 0 where
// none is given, as GLSL defaults it).
std::set<std::pair<uint32_t, uint32_t>> declared_bindings(const std::string& text);

// The elements an unsized bindless array is given (fixed_descriptor_arrays), and as many as
// the suite's scenes bind there, each with its own contents: with a single element every
// index but 0 is out of range, so a test could only use index 0, and a wrong index (-i,
// i * 2) read the right image (issue 26). A fixed-size array of this many elements needs no
// descriptor indexing: every driver has it.
constexpr uint32_t kBindlessElements = 4;

// Bindless arrays made creatable: an unsized array of an opaque uniform type
// (`uniform sampler2D textures[];`, which needs runtimeDescriptorArray) gets
// kBindlessElements elements, and nonuniformEXT(i) becomes (i) (it needs
// shaderSampledImageArrayNonUniformIndexing). Lavapipe 22.3 has neither. Exact while every
// index a kernel uses is dynamically uniform and is an element the harness binds: the suite's
// kernels take their indices from the UBO or push constants and bind every element
// (GL_EXT_nonuniform_qualifier: nonuniformEXT only qualifies, it does not change the value).
// Lines are kept.
std::string fixed_descriptor_arrays(const std::string& text);

// The token index of the bracket that closes the one at `open` ('(', '{' or '['), or t.size().
size_t closing_bracket(const std::vector<GlslToken>& t, size_t open);

}  // namespace sc
