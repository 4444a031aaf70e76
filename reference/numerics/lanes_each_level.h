// Includes the header SC_LANES_BODY names once per lanes level (lanes_level.h), each time in
// a namespace of its own, sc::lanes_v2, sc::lanes_v3 and sc::lanes_v4 (SC_LANES_NS), with
// SC_LANES_LEVEL saying which. No include guard: interval_lanes.h and judge_lanes.h include it
// for their bodies.
//
// Why one translation unit compiles every level, under target pragmas, rather than one unit
// per level under its own -march: the lanes are templates instantiated where a port is
// declared (suite/brdf.cpp, a renderer's own file built against the installed package, the
// derived reference), for port types local to that file; and an inline function or template
// of a unit built with -march=x86-64-v4 that is not in a per-level namespace (std::vector's,
// a port's on the scalar Interval) would be merged by the linker with the baseline copy, which
// could then be the AVX-512 one on a CPU without it. Here only what is defined between a
// level's pragmas gets its instructions, and all of it is in that level's namespace; whatever
// it calls outside (the scalar Interval, the ports' templates, the standard library) is
// compiled for the unit's own baseline, and inlined into the level's code where it is hot.
//
// The pragmas name ISA extensions, not arch=x86-64-v3: GCC inlines a function into one with
// a different arch never, into one with more extensions always (the ports' templates, the
// scalar Interval). For the same reason a level above the baseline marks its hot functions
// (SC_HOT, interval.h) plain inline, not always_inline: a port's template, compiled for the
// baseline, cannot inline AVX-512 code, and GCC refuses an always_inline it cannot honour.
// They are inlined where it counts, into the [[gnu::flatten]] entry points of each level
// (judge_lanes.h's call_lanes, interval_lanes.h's lanes::run), which have the level's ISA.
//
// GCC 12 compiles a friend function defined inside a class under a target pragma with the
// baseline's vector masks: each comparison of its vectors scalarised, one vcomisd per lane
// (IntervalLanes' operator/ took 48). Member functions, static or not, templates and free
// functions it compiles for the level: the bodies' operators are static members, with the
// operator forms defined after the class.
//
// GCC also aligns a vector type as the ISA of the code at hand allows (16 bytes without AVX):
// the levels' vector types are aligned to their size explicitly, or an IntervalLanes of v4
// would be 16-aligned and 528 bytes in the baseline's std::vector and 64-aligned and 576
// bytes in the level's code (interval_lanes.h checks both views agree).
//
// A raw vector (lanes::F64) must not cross from code of one level to another's by value:
// GCC passes a 32- or 64-byte vector in registers only where AVX or AVX-512 is on. Objects
// that hold vectors (IntervalLanes, glm vectors of them) are passed in memory, whatever the
// level, and may be.
#if !defined(SC_LANES_BODY)
#error "lanes_each_level.h: define SC_LANES_BODY, the header to include per level"
#endif

#define SC_LANES_LEVEL 2
#define SC_LANES_NS lanes_v2
#include SC_LANES_BODY
#undef SC_LANES_NS
#undef SC_LANES_LEVEL

#if SC_LANES_DISPATCH
#pragma GCC push_options
#pragma GCC diagnostic push
// GCC notes that a vector argument's ABI differs from the baseline's: true, and why raw
// vectors stay inside a level (above).
#pragma GCC diagnostic ignored "-Wpsabi"
#pragma push_macro("SC_HOT")
#undef SC_HOT
#define SC_HOT inline
#pragma GCC target("sse3,ssse3,sse4.1,sse4.2,popcnt,cx16,sahf,avx,avx2,bmi,bmi2,f16c,fma,lzcnt,movbe,xsave")
#define SC_LANES_LEVEL 3
#define SC_LANES_NS lanes_v3
#include SC_LANES_BODY
#undef SC_LANES_NS
#undef SC_LANES_LEVEL
#pragma GCC target("avx512f,avx512bw,avx512cd,avx512dq,avx512vl")
#define SC_LANES_LEVEL 4
#define SC_LANES_NS lanes_v4
#include SC_LANES_BODY
#undef SC_LANES_NS
#undef SC_LANES_LEVEL
#pragma pop_macro("SC_HOT")
#pragma GCC diagnostic pop
#pragma GCC pop_options
#endif

#undef SC_LANES_BODY
