// A function's verdict: what the registry's results carry and what the report reads back from
// a results file. Header-only, so that the readers of results files (harness/report, and the
// fuzz target that links them alone) share the one enum without linking the registry.
#pragma once

#include <optional>
#include <ostream>
#include <string_view>

namespace sc {

// The results file writes each as its name ("pass", "fail", "error", "skipped", "missing"):
// a function's verdict is pass, fail, error, or missing (the library judged defines no such
// function: harness/compile/library_index.h); the spec judge's pass or fail; the strict
// judge's pass, fail or skipped (not run: another driver, or --spec-only).
enum class Verdict { pass, fail, error, skipped, missing };

inline const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::pass: return "pass";
    case Verdict::fail: return "fail";
    case Verdict::error: return "error";
    case Verdict::skipped: return "skipped";
    case Verdict::missing: return "missing";
  }
  return "?";
}

inline std::optional<Verdict> verdict_named(std::string_view name) {
  for (Verdict v : {Verdict::pass, Verdict::fail, Verdict::error, Verdict::skipped, Verdict::missing})
    if (name == to_string(v)) return v;
  return std::nullopt;
}

inline std::ostream& operator<<(std::ostream& os, Verdict v) { return os << to_string(v); }
// A judge's verdict where it may not have run at all (an error before it): "" then.
inline const char* to_string(const std::optional<Verdict>& v) { return v ? to_string(*v) : ""; }

}  // namespace sc
