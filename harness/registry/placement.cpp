#include "harness/registry/placement.h"

#include <algorithm>

namespace sc {

Placement place(const FunctionUnderTest& declared, const Compiler& compiler) {
  Placement p;
  p.f = declared;
  const LibraryConfig& config = compiler.library_config();
  if (const auto ex = config.excluded.find(declared.function); ex != config.excluded.end()) {
    p.kind = Placement::missing;
    p.why = declared.function + " is excluded by " + config.path.string() + ": " + ex->second;
    return p;
  }
  if (const auto over = config.function_files.find(declared.function); over != config.function_files.end()) {
    const auto defs = compiler.library_index().definitions(declared.function);
    if (std::none_of(defs.begin(), defs.end(), [&](const auto& d) { return d.file == over->second; })) {
      p.kind = Placement::error;
      p.why = config.path.string() + " places " + declared.function + " in " + over->second + ", which does not define it";
      return p;
    }
    p.f.file = over->second;
  } else {
    // A contract row names a block or struct: the file that declares it, not a definition.
    const LibraryIndex& index = compiler.library_index();
    const Location where = std::holds_alternative<ContractRow>(declared.kind) ? locate_declaration(index, declared.function)
                                                                              : locate(index, declared.function);
    if (where.kind != Location::found) {
      p.kind = where.kind == Location::missing ? Placement::missing : Placement::error;
      p.why = where.describe(declared.function, compiler.library_root());
      return p;
    }
    p.f.file = where.file;
  }
  if (const auto file = config.files.find(p.f.file); file != config.files.end()) {
    // The file's prerequisites come first; the declaration's own stay (without repeats).
    std::vector<std::string> includes = file->second.includes;
    for (const auto& inc : p.f.includes)
      if (std::find(includes.begin(), includes.end(), inc) == includes.end()) includes.push_back(inc);
    p.f.includes = std::move(includes);
    for (const auto& d : file->second.defines)
      if (std::none_of(p.f.defines.begin(), p.f.defines.end(), [&](const auto& e) { return e.first == d.first; }))
        p.f.defines.push_back(d);
  }
  return p;
}

std::string placed_file(const FunctionUnderTest& declared, const Compiler& compiler) {
  Placement p = place(declared, compiler);
  return p.kind == Placement::judged ? std::move(p.f.file) : std::string();
}

}  // namespace sc
