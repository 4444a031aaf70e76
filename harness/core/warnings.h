// GCC 12 false positives in inlined standard-library code, silenced where they occur and only
// there: the warnings stay on everywhere else, and CI builds with -Werror (tools/bootstrap
// test), so a real one still stops the build.
//
// - -Wrestrict on `"literal" + std::string&&`: operator+ inserts the literal at the front of
//   the right-hand string (basic_string::insert -> _M_replace), and GCC 12's range analysis
//   loses the string's length and reports an overlap of 2^63 bytes, which no string can
//   have (GCC bug 105329; GCC 13 no longer warns).
// - -Wstringop-overflow on a copy whose size GCC 12 cannot bound: the same loss of a
//   std::string's or std::vector's size through inlined growth code ("writing 1 or more bytes
//   into a region of size 0" after a reallocation it does not follow, or a bound of 2^64 - 4
//   for a memcpy of s.size() bytes).
//
// Put SC_GCC12_FALSE_POSITIVES_BEGIN / _END around the function the warning names: GCC checks
// the pragmas at the call site that was inlined into.
#pragma once

#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ == 12
#define SC_GCC12_FALSE_POSITIVES_BEGIN                          \
  _Pragma("GCC diagnostic push")                                \
  _Pragma("GCC diagnostic ignored \"-Wrestrict\"")              \
  _Pragma("GCC diagnostic ignored \"-Wstringop-overflow\"")
#define SC_GCC12_FALSE_POSITIVES_END _Pragma("GCC diagnostic pop")
#else
#define SC_GCC12_FALSE_POSITIVES_BEGIN
#define SC_GCC12_FALSE_POSITIVES_END
#endif
