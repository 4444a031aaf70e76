#include "harness/compile/library_index.h"

#include <algorithm>
#include <fstream>
#include <sstream>

#include "harness/compile/glsl_source.h"
#include "harness/core/error.h"

namespace sc {

namespace fs = std::filesystem;

LibraryIndex::LibraryIndex(const IncludeResolver& resolver, size_t max_entries) {
  std::vector<fs::path> seen;
  std::vector<GlslFunction> all;
  for (const fs::path& dir : resolver.dirs()) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    // An include directory is walked whole for its definitions: the file system's root would
    // be every file of the machine, /proc's endless ones included (issue 26).
    if (fs::equivalent(dir, "/", ec))
      throw Error("include directory " + dir.string() +
                  " is the root of the file system: name the directory that holds the library's .glsl files");
    std::vector<fs::path> paths;
    size_t entries = 0;
    for (fs::recursive_directory_iterator it(dir, fs::directory_options::skip_permission_denied, ec), end; it != end;
         it.increment(ec)) {
      if (ec) break;
      if (++entries > max_entries)
        throw Error("include directory " + dir.string() + " holds more than " + std::to_string(max_entries) +
                    " entries: name the directory that holds the library's .glsl files, not one above it");
      const std::string name = it->path().filename().string();
      std::error_code type_ec;  // a link that loops or dangles is no file of the library: skipped
      if (it->is_directory(type_ec) && !name.empty() && name[0] == '.') {  // .git and the like
        it.disable_recursion_pending();
        continue;
      }
      if (it->is_regular_file(type_ec) && it->path().extension() == ".glsl") paths.push_back(it->path());
    }
    std::sort(paths.begin(), paths.end());
    for (const fs::path& p : paths) {
      const fs::path canonical = fs::weakly_canonical(p, ec);
      if (std::find(seen.begin(), seen.end(), canonical) != seen.end()) continue;  // an include dir inside the root
      seen.push_back(canonical);
      std::ifstream in(p, std::ios::binary);
      std::stringstream text;
      text << in.rdbuf();
      // The name a kernel includes it by: below the root, library-relative; else relative to its
      // include directory (searched after the root, harness/compile/includes.h).
      const std::string file = fs::relative(p, dir, ec).generic_string();
      ++files_;
      const std::vector<GlslToken> tokens = glsl_tokens(text.str());
      for (const GlslDeclaration& d : glsl_declarations(tokens)) {
        auto& defs = declarations_[d.name];
        if (std::none_of(defs.begin(), defs.end(), [&](const Definition& x) { return x.file == file; }))
          defs.push_back({file, d.line});
      }
      for (GlslFunction& g : glsl_functions(tokens, file)) {
        auto& defs = functions_[g.name];
        if (std::none_of(defs.begin(), defs.end(), [&](const Definition& d) { return d.file == file; }))
          defs.push_back({file, g.line});
        all.push_back(std::move(g));
      }
    }
  }
  calls_ = call_graph(all);
}

std::vector<LibraryIndex::Definition> LibraryIndex::definitions(const std::string& function) const {
  const auto it = functions_.find(function);
  return it == functions_.end() ? std::vector<Definition>{} : it->second;
}

std::vector<LibraryIndex::Definition> LibraryIndex::declarations(const std::string& name) const {
  const auto it = declarations_.find(name);
  return it == declarations_.end() ? std::vector<Definition>{} : it->second;
}

namespace {

Location located(const std::vector<LibraryIndex::Definition>& defs) {
  Location l;
  if (defs.empty()) return l;
  if (defs.size() == 1) {
    l.kind = Location::found;
    l.file = defs.front().file;
    return l;
  }
  l.kind = Location::ambiguous;
  for (const auto& d : defs) l.files.push_back(d.file + ":" + std::to_string(d.line));
  return l;
}

}  // namespace

Location locate(const LibraryIndex& index, const std::string& function) { return located(index.definitions(function)); }

Location locate_declaration(const LibraryIndex& index, const std::string& name) {
  return located(index.declarations(name));
}

std::string Location::describe(const std::string& function, const fs::path& root) const {
  switch (kind) {
    case found: return function + " is defined in " + file;
    case missing: return function + " is defined by no file of the library (" + root.string() + " and its include directories)";
    case ambiguous: {
      std::string s = function + " is defined in " + std::to_string(files.size()) + " files of the library:";
      for (const auto& f : files) s += " " + f;
      return s + " (which one is under test is ambiguous; a kernel including both would not compile)";
    }
  }
  return {};
}

}  // namespace sc
