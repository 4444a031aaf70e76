// Comparisons of the library's guards (`if (x < EPSILON) return N;`) on every scalar a port
// runs on. On plain floats a comparison is true or false; on an Interval it may be either
// (the allowed set straddles the threshold), and then a driver may take either branch: the
// port returns Interval::anything for that input (the union of both branches, loosely).
#pragma once

#include <cmath>
#include <limits>

#include <glm/glm.hpp>

#include "reference/numerics/interval.h"

namespace sc::ref {

enum class Branch { no, yes, either };

template <class T> Branch less_than(const T& x, double c) { return x < T(c) ? Branch::yes : Branch::no; }
inline Branch less_than(const Interval& xn, double c) {
  const Interval x = xn.closed();
  if (x.nan) return Branch::either;
  if (x.hi < c) return Branch::yes;
  if (x.lo >= c) return Branch::no;
  return Branch::either;
}
template <class T> Branch greater_than(const T& x, double c) { return x > T(c) ? Branch::yes : Branch::no; }
inline Branch greater_than(const Interval& xn, double c) {
  const Interval x = xn.closed();
  if (x.nan) return Branch::either;
  if (x.lo > c) return Branch::yes;
  if (x.hi <= c) return Branch::no;
  return Branch::either;
}

// The value of a branch a guard took, for the value that the branch takes from elsewhere than
// the guard's own value (`return N;`, a constant): on the scalar types the value itself. On the
// lanes (interval_lanes.h) one guard decides for every lane still on the scalar path's mirror,
// and a lane whose guard value left that path is evaluated again on the scalar Interval, where
// its guard may go otherwise: the value keeps that lane marked.
template <class V, class... G> V decided(const V& value, const G&...) { return value; }

// The value of a port where a guard may go either way: anything on Interval; on a plain
// scalar unreachable (a plain comparison always decides), NaN to make a slip visible.
template <class T> T undecided() { return T(std::numeric_limits<double>::quiet_NaN()); }
template <> inline Interval undecided<Interval>() { return Interval::anything(0); }
template <int N, class T> glm::vec<N, T, glm::defaultp> undecided_vec() {
  return glm::vec<N, T, glm::defaultp>(undecided<T>());
}

}  // namespace sc::ref
