// Declarations made from the library's own code (issue 27): every function the library defines
// that no declaration of the suite covers gets one from its GLSL signature, judged by the sets
// derived from its kernel's SPIR-V alone (harness/run/derived_judge.h). A renderer's new
// function is judged the day it is written, with no port.
//
// Its inputs come from its parameters' types and names (the conventions of shading code):
//   - a vector named like a direction (N, V, L, H, wi, wo, *dir*, *normal*, *rotation*):
//     points of the unit sphere (a vec3), of the unit circle (a vec2);
//   - a float or vector named like a cosine, a roughness or a random number (NdotV, *cos*,
//     *rough*, alpha, a2, metallic, u, xi, *rand*, offset): [0, 1];
//   - other floats: both signs, every binade of the finite float line (2^-149 .. 2^128), with
//     0, 1, denormals, the smallest and the largest float (no infinity or NaN: precision.md
//     guarantees them for no built-in, and for core operations only under
//     SignedZeroInfNanPreserve);
//   - an int or uint named like an index (*cascade*, *index*, layer, level, lod): 0 to 3;
//     *pixel*, *texel*, *coord*: 0 to 1023; others: integers spread over [0, 2^24) (uint) or
//     [-2^23, 2^23] (int), the integers a float input carries exactly;
//   - bool: both.
// shaderconf.json's "domains" overrides a parameter (harness/compile/library_config.h).
// About 2^14 samples in all (kDerivedOnlySamples): the derivation's cost per sample, not the
// port judge's, sets it.
//
// A function of a file that has declarations runs with what they run with: their
// prerequisite includes, defines and bound data (the GlobalUBO a shadow function reads).
// What cannot be declared (an out parameter, a struct, an array, a void result) is listed with
// the reason instead, as untested.
#pragma once

#include <string>
#include <vector>

#include "harness/compile/compiler.h"
#include "harness/registry/registry.h"

namespace sc {

inline constexpr size_t kDerivedOnlySamples = size_t(1) << 14;

struct DerivedDeclarations {
  std::vector<FunctionUnderTest> functions;  // judge empty: judged by derivation alone
  struct Refused {
    std::string function, file, why;
    int line = 0;
  };
  std::vector<Refused> refused;
};

// For the library `compiler` judges, every function its index defines that `declared` does not
// cover (by GLSL name), declared from its first definition.
DerivedDeclarations declarations_from_code(const Compiler& compiler, const std::vector<FunctionUnderTest>& declared);

}  // namespace sc
