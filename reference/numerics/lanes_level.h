// Which lanes the interval judge runs on (reference/numerics/interval_lanes.h), chosen when the
// program runs rather than when it is built: one binary runs everywhere from x86-64-v2 and
// takes AVX-512 where the CPU has it.
//
// The levels are x86-64 micro-architecture levels: 2 (SSE4.2: 2 lanes of doubles, the code's
// baseline), 3 (AVX2: 4 lanes), 4 (AVX-512: 8 lanes). Levels 3 and 4 are compiled into every
// translation unit that includes the lanes, under GCC's target pragmas (lanes_each_level.h);
// the rest of the program needs the baseline only. The level used is the highest the CPU runs,
// lowered by SHADERCONF_LANES=v2|v3|v4 (a test, or a comparison of levels on one machine).
// Every level gives the same intervals bit for bit (tests/harness/test_interval_lanes.cpp).
#pragma once

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>

// Levels 3 and 4 need GCC's target pragmas on x86-64; elsewhere (clang: the fuzz build) the
// lanes are the baseline's only.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define SC_LANES_DISPATCH 1
#else
#define SC_LANES_DISPATCH 0
#endif

namespace sc::lanes {

inline constexpr int kBaseLevel = 2;
inline constexpr int kTopLevel = SC_LANES_DISPATCH ? 4 : 2;

// A level's tag by its number (interval_lanes.h): At<4>::type::IntervalLanes.
template <int Level>
struct At;

// The doubles one vector holds at a level.
constexpr int lane_count(int level) { return level >= 4 ? 8 : level == 3 ? 4 : 2; }
inline const char* level_name(int level) { return level >= 4 ? "v4" : level == 3 ? "v3" : "v2"; }

// The highest level this CPU runs of those compiled in. __builtin_cpu_supports("x86-64-v4")
// asks for AVX512F, BW, CD, DQ and VL, and that the OS saves their registers (XCR0): the ISA
// the level 4 code is compiled for (lanes_each_level.h), likewise for v3.
inline int cpu_level() {
#if SC_LANES_DISPATCH
  static const int level = [] {
    __builtin_cpu_init();  // may run before the constructor that would otherwise do it
    if (__builtin_cpu_supports("x86-64-v4")) return 4;
    if (__builtin_cpu_supports("x86-64-v3")) return 3;
    return 2;
  }();
  return level;
#else
  return kBaseLevel;
#endif
}

// SHADERCONF_LANES as a level: "v2", "v3", "v4" (or "2".."4"), 0 if unset. A value that names
// no level is said once on stderr and ignored, rather than silently running another level.
inline int requested_level() {
  const char* s = std::getenv("SHADERCONF_LANES");
  if (!s || !*s) return 0;
  const char* d = (s[0] == 'v' || s[0] == 'V') ? s + 1 : s;
  if (d[0] >= '2' && d[0] <= '4' && d[1] == '\0') return d[0] - '0';
  std::fprintf(stderr, "shaderconf: SHADERCONF_LANES=%s names no level (v2, v3 or v4); ignored\n", s);
  return 0;
}

namespace detail {
inline std::atomic<int>& level_slot() {
  static std::atomic<int> slot{[] {
    const int r = requested_level();
    return r != 0 && r < cpu_level() ? r : cpu_level();
  }()};
  return slot;
}
}  // namespace detail

// The level the judges run at now: cpu_level(), or SHADERCONF_LANES where that is lower.
inline int level() { return detail::level_slot().load(std::memory_order_relaxed); }
// Runs the lanes at `l` from now on, at most cpu_level() (a level the CPU lacks would die of an
// illegal instruction); returns the level it replaced. For tests that compare the levels.
inline int set_level(int l) {
  const int top = cpu_level();
  return detail::level_slot().exchange(l < kBaseLevel ? kBaseLevel : l > top ? top : l);
}

}  // namespace sc::lanes
