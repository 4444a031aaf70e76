// Where and how a declared function is judged in the library a run is given: the file that
// defines it (harness/compile/library_index.h), unless the library's shaderconf.json names one
// or excludes it, with the defines and prerequisite includes that file needs
// (harness/compile/library_config.h). The runner judges the placed declaration; `affected`
// follows the same placement.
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

}  // namespace sc
