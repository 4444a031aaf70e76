// Where a library defines its functions. The harness finds each function under test in the
// tree it is given instead of at a path fixed in this repository: the renderer keeps the
// path-tracing maths in rt/pt_common.glsl, this repository in rt/pt_sampling.glsl, and both
// are judged. Every *.glsl file below the library root and each include directory is read
// (comments and preprocessor lines skipped: harness/compile/glsl_source.h), once per index.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "harness/compile/glsl_source.h"
#include "harness/compile/includes.h"

namespace sc {

class LibraryIndex {
 public:
  // The entries one directory of the library may hold, below it: a renderer's shader tree
  // holds thousands; a directory with more is one above it (a home, /usr), whose walk would
  // take minutes and judge nothing more. More is an error that says so.
  static constexpr size_t kMaxEntries = 200000;
  explicit LibraryIndex(const IncludeResolver& resolver, size_t max_entries = kMaxEntries);

  struct Definition {
    std::string file;  // as a kernel includes it: library-relative, or relative to its include directory
    int line = 0;
  };
  // The definitions of `function` (overloads in one file count once), in file order.
  std::vector<Definition> definitions(const std::string& function) const;
  // The files that declare the block or struct `name` (a contract row's declaration).
  std::vector<Definition> declarations(const std::string& name) const;
  // Every function the library defines, by name, with its first definition.
  const std::map<std::string, std::vector<Definition>>& all() const { return functions_; }
  size_t files() const { return files_; }
  // Who calls whom among the library's functions, over every file.
  const CallGraph& calls() const { return calls_; }

 private:
  std::map<std::string, std::vector<Definition>> functions_, declarations_;
  CallGraph calls_;
  size_t files_ = 0;
};

// Where a function under test is judged: the one file that defines it. None: `missing` (the
// library does not have it); several: an error that names them (a kernel including both would
// not compile, and which one is meant is the user's to say).
struct Location {
  enum Kind { found, missing, ambiguous } kind = missing;
  std::string file;                 // found
  std::vector<std::string> files;   // ambiguous: every file that defines it
  std::string describe(const std::string& function, const std::filesystem::path& root) const;
};
Location locate(const LibraryIndex& index, const std::string& function);
// The same for a block or struct: the one file that declares it.
Location locate_declaration(const LibraryIndex& index, const std::string& name);

}  // namespace sc
