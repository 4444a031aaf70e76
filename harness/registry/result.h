// What came of one function under test: its verdicts, statistics, times and the device, as
// the runner (harness/run) fills it and the results file, gate and JUnit (harness/report)
// read it. Plain data: no Vulkan.
#pragma once

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>

#include "harness/core/device_info.h"
#include "harness/judge/judge.h"
#include "harness/registry/registry.h"
#include "harness/registry/verdict.h"

namespace sc {

// Verdict, to_string and verdict_named: harness/registry/verdict.h.

// The derived reference (harness/derive, issue 27): the allowed sets derived from the code of
// the kernel the run dispatched, under precision.md, with no port. Two questions, kept apart:
//   - gpu: are the driver's values inside what the rules allow for THIS code? A failure is the
//     driver's (or the evaluator's: the derivation is the independent judge of the port's judge);
//   - port: does the port compute the code's maths? Its exact value rounded to float lies in
//     every derived set where it does; a value outside is a finding against the code or its
//     port (which one is the reader's to decide: the code says what a driver must do, the port
//     what was meant), not against the driver.
struct DerivedJudgement {
  // pass / fail; skipped: not derivable, or not asked for (note says which); none: the
  // function did not get as far as its kernel.
  std::optional<Verdict> verdict;
  std::string note;
  uint64_t samples = 0;     // samples derived: the run's samples floor(k * n / samples)
  uint64_t underived = 0;   // of them, those the evaluator could not derive (note: the first why)
  Judgement gpu;            // the GPU's values against the derived sets
  // pass: the port's exact value in every derived set; fail: outside at least one; skipped:
  // no port (the function is judged by derivation alone) or nothing derived.
  std::optional<Verdict> port;
  Judgement port_values;    // the port's exact values, rounded to float, against the same sets
  // The differential judge (`against`): at each of gpu.worst's values, the set the function's
  // current code allows there, beside the old code's set that the value left (allowed).
  std::vector<AllowedFloats> current_sets;
};

struct FunctionResult {
  std::string id, function, file;
  DeviceInfo device;
  uint64_t samples = 0;       // input points
  Judgement judgement;        // per value (components of vector results count separately)
  Judgement strict;           // the strict judge, where it ran
  // "pass", "fail", or "error" (did not compile, timed out, ...): fail when the spec judge or
  // (on lavapipe) the strict judge rejects a value. The spec judge alone says "conformant".
  Verdict verdict = Verdict::error;
  std::optional<Verdict> spec_verdict;    // pass / fail; none: the function did not run
  std::optional<Verdict> strict_verdict;  // pass / fail / skipped; none: did not run
  std::string strict_note;    // why skipped
  DerivedJudgement derived;
  // The differential judge (run --against REV, gate --since REV): the GPU's values of the
  // current code against the sets derived from REV's version of it. pass: within the rules of
  // the old code (a refactor some conformant driver could have produced from it); fail: the
  // change alters the maths (not a failure of the function: a change may mean to). note
  // names the revision; skipped where the old library has no such function or its kernel is
  // not derivable.
  DerivedJudgement against;
  std::string error;          // for "error"
  double wall_s = 0, compile_s = 0, setup_s = 0, dispatch_s = 0, judge_s = 0;

  bool passed() const { return verdict == Verdict::pass; }
  // Which references judged the GPU's values: "port and code", "port" (the code was not
  // derived), "code" (no port: judged by derivation alone), or "" (nothing judged).
  std::string judged_by() const;
  // Not judged in this run, and no failure: `missing` (the library has no such function) or
  // `skipped` (it uses a built-in of a stage the run's kernels do not have).
  bool not_judged() const { return verdict == Verdict::missing || verdict == Verdict::skipped; }
  // One line for a failed or erroneous result (a JUnit message, a comment's cell): what failed
  // and by whom, e.g. "the code and its port compute different maths on 3934 of 4096 values";
  // "" for a pass.
  std::string summary() const;
  // The failure message: function, worst inputs in hex, GPU value, reference, allowed set,
  // ULP distances, and how many other values failed.
  std::string report(const FunctionUnderTest& f) const;
};

}  // namespace sc
