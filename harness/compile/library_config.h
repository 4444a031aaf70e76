// The library's own configuration file, `shaderconf.json` at its root: what the harness cannot
// infer from a tree it did not lay out. Optional; strict (an unknown key is an error naming
// its path, since a typo would otherwise be a setting silently not applied).
//
//   {
//     "format": "shaderconf-library", "version": 1,
//     "name": "Himalaya common shader library",               the dashboard's title
//     "include_dirs": ["../third_party/shaders"],            relative to the root
//     "files": {                                             per library file
//       "rt/pt_common.glsl": {"defines": {"HIMALAYA_RT": "1"},
//                             "includes": ["common/bindings.glsl"]}   included before it
//     },
//     "functions": {"rotate_y": {"file": "common/math_utils.glsl"}},   where to judge it
//     "exclude": {"Fd_Lambert": "written inline in forward.frag"},     not judged, and why
//     "domains": {"shadow_disk_tap": {"sample_point": [-1, 1], "rotation_cs": "unit-vector"}}
//   }
//
// include_dirs are searched after the command line's --include-dir; a file's defines and
// includes apply to every kernel of a function judged in it; an excluded function's verdict
// is `missing`, with the reason. `domains` sets the inputs of a function judged by the sets
// derived from its code alone (one without a port: harness/registry/derived_declarations.h),
// per parameter: [lo, hi] (every component), "unit" ([0, 1]), "unit-vector" (directions of
// the unit sphere, or circle for a vec2) or "full" (the float line with its special values);
// a parameter left out keeps the domain its type and name give it.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace sc {

struct LibraryConfig {
  static constexpr const char* kFileName = "shaderconf.json";
  static constexpr int kVersion = 1;

  struct File {
    std::vector<std::pair<std::string, std::string>> defines;
    std::vector<std::string> includes;
  };
  std::filesystem::path path;  // empty: the library has none
  std::string name;  // "name": what the dashboard calls the library (empty: its root's place)
  std::vector<std::filesystem::path> include_dirs;  // absolute
  std::map<std::string, File> files;
  std::map<std::string, std::string> function_files;  // function -> file
  std::map<std::string, std::string> excluded;        // function -> reason
  struct ParamDomain {
    enum Kind { range, unit_vector, full } kind = full;
    double lo = 0, hi = 0;  // range
  };
  std::map<std::string, std::map<std::string, ParamDomain>> domains;  // function -> parameter -> domain

  // <root>/shaderconf.json, or an empty configuration; a malformed one is an sc::Error.
  static LibraryConfig read(const std::filesystem::path& root);
};

}  // namespace sc
