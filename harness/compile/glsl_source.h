// GLSL source as tokens and function definitions: what the mutations (harness/mutate), the
// location of functions in a library (library_index.h) and JUnit's line numbers read. Text
// only; comments and preprocessor lines are skipped, so a definition inside #if 0 counts.
#pragma once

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

// The tokens of a GLSL text without comments and preprocessor lines (those are not mutated).
std::vector<GlslToken> glsl_tokens(const std::string& text);

struct GlslFunction {
  std::string name, file;  // file: library-relative
  int line = 0;            // of the name
  size_t body_begin = 0, body_end = 0;  // token indices of the body, between its braces
  std::set<std::string> calls;          // identifiers of the body followed by '('
};

// The function definitions of a file: a `name(...)` followed by `{` at brace depth 0.
std::vector<GlslFunction> glsl_functions(const std::vector<GlslToken>& tokens, const std::string& file);

// The library's functions and who calls whom, over every file.
struct CallGraph {
  std::map<std::string, std::set<std::string>> calls;  // function name -> library functions it calls
  // Every library function reachable from `roots` (the roots included where defined).
  std::set<std::string> reachable(const std::set<std::string>& roots) const;
};
CallGraph call_graph(const std::vector<GlslFunction>& functions);

// The identifiers of a GLSL fragment (a call expression or a preamble): the roots a function
// under test's kernel calls.
std::set<std::string> identifiers_of(const std::string& glsl);

// The text with every function definition not named in `keep` blanked, and the global
// declarations only a ray-tracing stage may have (rayPayloadEXT, hitAttributeEXT, ...; an
// acceleration structure no kept function names): the kernel of one function from a file
// that also holds stage-only code (rt/pt_common.glsl in the renderer) then compiles as a
// compute shader. Blanked text becomes spaces, newlines and preprocessor lines stay, so a
// message still names the right line.
std::string keep_only_functions(const std::string& text, const std::set<std::string>& keep);

// The token index of the bracket that closes the one at `open` ('(', '{' or '['), or t.size().
size_t closing_bracket(const std::vector<GlslToken>& t, size_t open);

}  // namespace sc
