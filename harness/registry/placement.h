// Where and how a declared function is judged in the library a run is given: the file that
// defines it (harness/compile/library_index.h), unless the library's shaderconf.json names one
// or excludes it, with the defines and prerequisite includes that file needs
// (harness/compile/library_config.h). The runner judges the placed declaration; everything
// that needs a declaration's file before a run follows the same placement (placed_file).
#pragma once

#include <string>

#include "harness/compile/compiler.h"
#include "harness/registry/registry.h"

namespace sc {

struct Placement {
  enum Kind { judged, missing, error } kind = judged;
  FunctionUnderTest f;  // judged: the declaration with its file, defines and includes
  std::string why;      // missing / error (defined twice, a placement that names the wrong file)
};

Placement place(const FunctionUnderTest& declared, const Compiler& compiler);

// The file place() judges `declared` in, empty where it is not judged (the library lacks or
// excludes it: `missing`; or the placement is in error). A declaration names no file: this is
// the file `list` shows, `--filter` matches, `affected` and the derived declarations follow and
// ctest registers it under (tests/CMakeLists.txt), on the library the command judges. A
// declaration the library does not define has no file there: `list` says why, and a run
// judges it `missing` as before, selected by its name or by any pattern that names a file of
// the library (Registry::match).
std::string placed_file(const FunctionUnderTest& declared, const Compiler& compiler);

}  // namespace sc
