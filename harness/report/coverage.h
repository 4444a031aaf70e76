// Which functions of the judged library no declaration of the suite covers: a renderer's
// tree grows functions (later revisions add dozens to rt/pt_common.glsl), and a gate that says
// nothing about them looks greener than it is. `shaderconf coverage` lists them, `run` prints
// the count and writes the list into the results file ("coverage"), and `gate --untested`
// fails on one the baseline did not have.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "harness/compile/library_index.h"
#include "harness/registry/registry.h"

namespace sc {

struct Coverage {
  size_t defined = 0;  // functions the library defines (by name; overloads once)
  size_t tested = 0;   // of them, those a declaration covers
  struct Untested {
    std::string function, file;
    int line = 0;
    std::string why;  // why it has no test: no port, and not declarable or not derivable
  };
  std::vector<Untested> untested;  // by file, then line

  nlohmann::json to_json() const;
  std::string summary() const;  // "coverage: 39 of 52 functions the library defines are under test"
};

Coverage coverage_of(const LibraryIndex& index, const std::vector<FunctionUnderTest>& declared);

}  // namespace sc
