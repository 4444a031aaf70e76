#include "harness/registry/result.h"

#include <cstdio>
#include <sstream>

namespace sc {

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::pass: return "pass";
    case Verdict::fail: return "fail";
    case Verdict::error: return "error";
    case Verdict::skipped: return "skipped";
    case Verdict::missing: return "missing";
  }
  return "?";
}

std::optional<Verdict> verdict_named(std::string_view name) {
  for (Verdict v : {Verdict::pass, Verdict::fail, Verdict::error, Verdict::skipped, Verdict::missing})
    if (name == to_string(v)) return v;
  return std::nullopt;
}

std::string FunctionResult::report(const FunctionUnderTest& f) const {
  std::ostringstream s;
  s << function << " (" << file << ") on " << device.name << ": ";
  if (verdict == Verdict::error || not_judged()) {
    s << (verdict == Verdict::error ? "did not run:\n" : std::string(to_string(verdict)) + ": ") << error;
    return s.str();
  }
  const Judgement& j = judgement;
  s << "spec judge: ";
  const auto pct = [&](uint64_t k) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g%%", j.values ? 100.0 * double(k) / double(j.values) : 0.0);
    return std::string(buf);
  };
  s << j.failed << " of " << j.values << " values outside the allowed set (" << pct(j.failed)
    << ")";
  if (j.failed_nonfinite) s << ", " << j.failed_nonfinite << " of them NaN or infinite";
  s << "; " << j.unconstrained << " values unconstrained (the rules allow anything there)\n"
    << "distance from the reference value: max " << j.stats.max_ulp() << " ULP, p99.9 "
    << j.stats.percentile(0.999) << ", p99 " << j.stats.percentile(0.99) << "; "
    << j.stats.nonfinite() << " non-finite mismatches\n";
  if (!f.domain_note.empty()) s << "inputs: " << f.domain_note << "\n";
  s << "spec judge: " << to_string(spec_verdict) << "; strict judge: " << to_string(strict_verdict)
    << (strict_note.empty() ? "" : " (" + strict_note + ")") << "\n";
  if (!j.findings.empty()) {
    s << "found:\n";
    for (const auto& line : j.findings) s << "  " << line << "\n";
  }
  if (!j.worst.empty()) {
    s << "worst values:\n";
    const auto names = f.input_names();
    for (size_t i = 0; i < j.worst.size(); ++i)
      s << "  " << i + 1 << ". " << describe_failure(function, names, j.worst[i]) << "\n";
    if (j.failed > j.worst.size())
      s << "and " << j.failed - j.worst.size() << " other values failed\n";
  }
  if (strict_verdict == Verdict::fail) {
    // The kernel built with SignedZeroInfNanPreserve evaluates the GLSL as written; its values
    // differ from the float port in the written order: the GLSL changed in a way the reference
    // did not follow (or the reverse).
    s << "strict judge (lavapipe as written vs the float port): " << strict.failed << " of "
      << strict.values << " values differ\n";
    const auto names = f.input_names();
    for (size_t i = 0; i < strict.worst.size(); ++i)
      s << "  " << i + 1 << ". " << describe_failure(function, names, strict.worst[i]) << "\n";
    if (strict.failed > strict.worst.size())
      s << "and " << strict.failed - strict.worst.size() << " other values differ\n";
  }
  return s.str();
}

}  // namespace sc
