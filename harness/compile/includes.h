// How `#include` is resolved: one rule for the compiler (glslang's includer), the SPIR-V cache
// key and the affected-test selection, so that what the key and `affected` follow is exactly
// what the compiler read.
//
// The rule is GL_GOOGLE_include_directive's as glslang and shaderc apply it:
//   #include "x"   the including file's directory first, then each include directory in order;
//   #include <x>   each include directory in order.
// The include directories are the library root first, then those the user adds
// (--include-path, SHADERCONF_INCLUDE_PATH). A generated kernel is in no directory: its quoted
// includes search the include directories alone. (glslang's stand-alone DirStackFileIncluder
// also searches the directories of every file further up the include stack; shaderc and the
// GL_GOOGLE_include_directive text do not, and neither does this rule.)
//
// A file's name, in messages, in the include graph and in `affected`, is its path relative to
// the library root where it lies below it ("common/constants.glsl"), else its absolute path.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace sc {

struct IncludeDirective {
  std::string header;  // as written between the quotes or brackets
  bool local = true;   // "x" (true) or <x> (false)
  int line = 0;        // 1-based line of the directive in its file
};

// The #include directives of a GLSL text, in order. A directive is a line that starts (after
// blanks) with `#`, blanks, `include`, blanks, then "..." or <...>. The scan does not evaluate
// #if: a conditional include counts, which makes the cache key and `affected` follow a file
// the compiler may skip (never the reverse).
std::vector<IncludeDirective> include_directives(const std::string& text);

class IncludeResolver {
 public:
  // root: the library root (made absolute); extra: further include directories, searched
  // after it in order.
  explicit IncludeResolver(std::filesystem::path root, std::vector<std::filesystem::path> extra = {});

  struct Resolved {
    std::filesystem::path path;  // absolute, lexically normal
    std::string name;            // library-relative below the root, else absolute
  };
  // `includer`: the absolute path of the including file; empty for a generated kernel.
  std::optional<Resolved> resolve(const IncludeDirective& d, const std::filesystem::path& includer) const;
  // The name of an absolute path, by the rule above.
  std::string name_of(const std::filesystem::path& absolute) const;

  const std::filesystem::path& root() const { return dirs_.front(); }
  const std::vector<std::filesystem::path>& dirs() const { return dirs_; }

 private:
  std::vector<std::filesystem::path> dirs_;
};

// The include directories of SHADERCONF_INCLUDE_PATH (colon-separated, as PATH).
std::vector<std::filesystem::path> include_path_from_environment();

}  // namespace sc
