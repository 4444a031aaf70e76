// Mutation testing of the library: small wrong changes drawn from every function body, each of
// which the suite's judges should reject. A judge that lets a small wrong change through is as
// wrong as one that fails a conformant driver, and the share of changes it rejects (the
// mutation score) measures it. This part is text only (no Vulkan): finding function bodies,
// generating the changes, and which functions under test can observe each one;
// the campaign (campaign.h) runs them.
//
// The operators, each a change a slip of the keyboard or of the mind makes in shader code:
//   arith      + <-> -, * <-> / (binary operators and their compound assignments)
//   relational < -> <=, < -> >, <= -> <, <= -> >=, and the mirror images; == <-> !=
//   logical    && <-> ||
//   constant   a float literal scaled by 1 + 1/64 (1.6 %: far above rounding, so a judge that
//              misses it is weak, not strict) and a literal plus one; an integer literal plus
//              and minus one (off-by-one loop bounds and indices)
//   swizzle    the first component of a swizzle replaced (x -> y, y/z/w -> x)
//   call       min <-> max, floor <-> ceil
//   guard      normalize(e), clamp(e, a, b), max(e, a), min(e, a) -> (e): a dropped guard
//   swap       the two arguments of a two-argument call swapped (when they differ; not those of
//              min, max, dot, distance, which commute)
//   return     `if (c) return e;` removed: a removed early return
#pragma once

#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "harness/compile/glsl_source.h"

namespace sc {

struct Mutant {
  std::string file, function, op;  // op: the operator's name above
  int line = 0;
  size_t offset = 0, length = 0;   // the replaced span of the file's text
  std::string before, after;       // the span's text before and after
  // A name that survives edits elsewhere in the file: function, operator, the change, and its
  // ordinal among identical changes of that function. Reviewed equivalent mutants are
  // recorded by it (golden/mutants/equivalent.json).
  std::string key;
  std::string describe() const;    // "common/brdf.glsl:21 D_GGX: arith `*` -> `/`"
};

// Every mutant of every function body of `text`.
std::vector<Mutant> mutants_of(const std::string& text, const std::string& file);

// The file's text with the mutant applied.
std::string apply_mutant(const std::string& text, const Mutant& m);

}  // namespace sc
