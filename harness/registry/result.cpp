#include "harness/registry/result.h"

#include <cstdio>
#include <sstream>

namespace sc {

std::string FunctionResult::judged_by() const {
  const bool port = spec_verdict.has_value();
  const bool code = derived.verdict == Verdict::pass || derived.verdict == Verdict::fail;
  return port && code ? "port and code" : port ? "port" : code ? "code" : "";
}

std::string FunctionResult::summary() const {
  if (verdict == Verdict::error) return error.substr(0, error.find('\n'));
  if (verdict != Verdict::fail) return "";
  std::string s;
  const auto add = [&](const std::string& part) { s += (s.empty() ? "" : "; ") + part; };
  const auto of = [](uint64_t k, uint64_t n) { return std::to_string(k) + " of " + std::to_string(n) + " values"; };
  // Which maths disagreed first: where the code and its port differ, the port's judge and the
  // strict judge fail a driver that computes the code faithfully, and that is why.
  if (derived.port == Verdict::fail)
    add("the code and its port compute different maths on " + of(derived.port_values.failed, derived.port_values.values));
  if (derived.verdict == Verdict::fail)
    add(of(derived.gpu.failed, derived.gpu.values) + " outside the sets derived from the code (the driver is outside the rules for this code)");
  if (spec_verdict == Verdict::fail) add(of(judgement.failed, judgement.values) + " outside the port's allowed sets");
  if (strict_verdict == Verdict::fail) add(of(strict.failed, strict.values) + " differ from the float port (strict judge)");
  return s.empty() ? "failed" : s;
}

std::string FunctionResult::report(const FunctionUnderTest& f) const {
  std::ostringstream s;
  s << function << " (" << file << ") on " << device.name << ": ";
  if (verdict == Verdict::error || not_judged()) {
    s << (verdict == Verdict::error ? "did not run:\n" : std::string(to_string(verdict)) + ": ") << error;
    return s.str();
  }
  const auto names = f.input_names();
  // A judge's worst values, numbered, and how many others there were.
  const auto listed = [&](const Judgement& j, const char* others) {
    for (size_t i = 0; i < j.worst.size(); ++i)
      s << "  " << i + 1 << ". " << describe_failure(function, names, j.worst[i]) << "\n";
    if (j.failed > j.worst.size()) {
      const uint64_t more = j.failed - j.worst.size();
      s << "and " << more << (more == 1 ? " other value " : " other values ") << others << "\n";
    }
  };
  const Judgement& j = judgement;
  if (spec_verdict) {
    const auto pct = [&](uint64_t k) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.3g%%", j.values ? 100.0 * double(k) / double(j.values) : 0.0);
      return std::string(buf);
    };
    s << "spec judge: " << j.failed << " of " << j.values << " values outside the allowed set (" << pct(j.failed)
      << ")";
    if (j.failed_nonfinite) s << ", " << j.failed_nonfinite << " of them NaN or infinite";
    s << "; " << j.unconstrained << " values unconstrained (the rules allow anything there)\n"
      << "distance from the reference value: max " << j.stats.max_ulp() << " ULP, p99.9 "
      << j.stats.percentile(0.999) << ", p99 " << j.stats.percentile(0.99) << "; " << j.stats.nonfinite()
      << " non-finite mismatches\n";
  } else {
    s << "no port: judged by the sets derived from its code alone\n";
  }
  if (!f.domain_note.empty()) s << "inputs: " << f.domain_note << "\n";
  if (spec_verdict)
    s << "spec judge: " << to_string(spec_verdict) << "; strict judge: " << to_string(strict_verdict)
      << (strict_note.empty() ? "" : " (" + strict_note + ")") << "\n";
  if (!j.findings.empty()) {
    s << "found:\n";
    for (const auto& line : j.findings) s << "  " << line << "\n";
  }
  if (!j.worst.empty()) {
    s << "worst values:\n";
    listed(j, "failed");
  }
  // The derived reference. Which maths disagreed is the first thing a reader needs: the
  // driver with the code's rules, or the code with its port.
  s << "derived reference (the code's own sets): " << to_string(derived.verdict);
  if (derived.samples) s << " on " << derived.samples << " samples";
  if (derived.underived) s << ", " << derived.underived << " not derivable";
  if (!derived.note.empty()) s << " (" << derived.note << ")";
  s << "; port against the code: " << to_string(derived.port) << "\n";
  if (derived.verdict == Verdict::fail) {
    s << "the driver is outside the rules for this code: " << derived.gpu.failed << " of " << derived.gpu.values
      << " values outside the sets derived from the kernel's SPIR-V\n";
    listed(derived.gpu, "failed");
  }
  if (derived.port == Verdict::fail) {
    // Not the driver's: the code and its port compute different maths (a wrong library, or
    // a port not kept in step with it).
    s << "the code and its port compute different maths: the port's value lies outside the code's derived set on "
      << derived.port_values.failed << " of " << derived.port_values.values
      << " values (\"GPU\" below is the port's value rounded to float)\n";
    listed(derived.port_values, "disagree");
  }
  if (against.verdict) {
    s << "against the old code: " << (against.note.empty() ? to_string(against.verdict) : against.note);
    if (against.verdict == Verdict::fail)
      s << ": " << against.gpu.failed << " of " << against.gpu.values
        << " values outside the old code's sets (allowed below; the current code's set after it)";
    s << "\n";
    if (against.verdict == Verdict::fail)
      for (size_t i = 0; i < against.gpu.worst.size(); ++i) {
        s << "  " << i + 1 << ". " << describe_failure(function, names, against.gpu.worst[i]) << "\n";
        if (i < against.current_sets.size()) {
          const AllowedFloats& c = against.current_sets[i];
          s << "      the current code allows ";
          if (c.any) s << "anything\n";
          else s << "[" << hex(c.first) << ", " << hex(c.last) << "]\n";
        }
      }
  }
  if (strict_verdict == Verdict::fail) {
    // The kernel built with SignedZeroInfNanPreserve evaluates the GLSL as written; its values
    // differ from the float port in the written order: the GLSL changed in a way the reference
    // did not follow (or the reverse).
    s << "strict judge (lavapipe as written vs the float port): " << strict.failed << " of " << strict.values
      << " values differ\n";
    listed(strict, "differ");
  }
  return s.str();
}

}  // namespace sc
